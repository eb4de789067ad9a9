"""Salience on the web side: the owners' models (train, list, delete), overlays of
an image, and salience paintings (their model and, for a search, its settings)."""

from __future__ import annotations

import io
import time

from flask import current_app, url_for
from sqlalchemy import func, select
from sqlalchemy.exc import IntegrityError

from ..db import get_db, new_id, read_blob, store_blob
from ..http import ApiError, bad_value, conflict, iso, not_found, owned
from ..identity import ensure_owner
from ..images.service import image_pixels
from ..limits import decode_slot
from ..models import Blob, Image, SalienceJob, SalienceModelRow, utcnow
from .stored import engine_model, model_key
from .validation import decode_mask
from .worker import SALIENCE as PAINTER

__all__ = ["PAINTER", "create_model", "model_resource", "builtin_resources", "list_models",
           "find_model", "resolve_model", "attach", "overlay", "overlay_png", "salience_resource", "best_png"]

#: Colour of the salience overlay (RGB); its alpha is the salience.
MAP_COLOUR = (255, 48, 0)


def _working_pixels(image):
    """The photo at the size overlays and training use (``SALIENCE_MAX_SIZE``)."""
    return image_pixels(image, max_size=current_app.config["SALIENCE_MAX_SIZE"])


def create_model(owner_id, request):
    """Train a model from the owner's images and label masks and store it (committed).

    ``request`` is :func:`.validation.model_request`'s result.  The images and
    masks are reduced to ``SALIENCE_MAX_SIZE`` (masks by nearest neighbour)
    before training.

    Raises
    ------
    ApiError
        404 for an image the owner has not, 422 for a bad mask or a class
        with no example, 409 ``name_taken``, 429 past ``SALIENCE_MAX_MODELS``.
    """
    import cv2
    import numpy as np

    from painter.salience import SalienceError, train_model

    ensure_owner(owner_id)
    db = get_db()
    if db.scalar(select(SalienceModelRow.id).where(SalienceModelRow.owner_id == owner_id,
                                                   SalienceModelRow.name == request["name"])):
        raise conflict("name_taken", f"A salience model named {request['name']!r} exists; "
                                     "delete it first or pick another name.")
    count = db.scalar(select(func.count()).select_from(SalienceModelRow)
                      .where(SalienceModelRow.owner_id == owner_id))
    limit = current_app.config["SALIENCE_MAX_MODELS"]
    if count >= limit:
        raise ApiError(429, "quota_exceeded", f"You have {count} salience models, the limit; "
                                              "delete one first.",
                       headers={"Retry-After": str(current_app.config["QUOTA_RETRY_AFTER"])})
    images, masks, examples = [], [], []
    for i, ex in enumerate(request["examples"]):
        image = owned(Image, ex["image_id"], "image", field=f"examples[{i}].image_id")
        with decode_slot():
            mask = decode_mask(ex["mask"], (image.height, image.width), request["classes"],
                               f"examples[{i}].mask",
                               max_pixels=current_app.config["MAX_IMAGE_PIXELS"])
            pixels = _working_pixels(image)
        if mask.shape != pixels.shape[:2]:
            mask = cv2.resize(mask, (pixels.shape[1], pixels.shape[0]),
                              interpolation=cv2.INTER_NEAREST)
        values, counts = np.unique(mask, return_counts=True)
        examples.append({"image_id": image.id,
                         "counts": {str(int(v)): int(c) for v, c in zip(values, counts) if v}})
        images.append(pixels)
        masks.append(mask)
    try:
        model = train_model(images, masks, classes=request["classes"], name=request["name"])
    except SalienceError as exc:
        raise bad_value(f"Training on 'examples' failed: {exc}", "examples") from None
    row = SalienceModelRow(id=new_id(), owner_id=owner_id, name=request["name"],
                           classes=list(model.classes), examples=examples,
                           data=model.to_bytes(), created_at=utcnow())
    db.add(row)
    db.commit()
    return row


def model_resource(row):
    """The JSON form of a stored model."""
    from painter.salience import CLASS_COLOURS

    return {"id": row.id, "name": row.name, "builtin": False,
            "classes": _classes(row.classes, CLASS_COLOURS),
            "examples": row.examples, "created_at": iso(row.created_at),
            "url": url_for("api.salience.get_model", model_id=row.id)}


def _classes(names, colours):
    return [{"name": name, "label": 2 + k,
             "color": [round(float(c), 4) for c in colours[k % len(colours)]]}
            for k, name in enumerate(names)]


def builtin_resources():
    """The built-in models, in :func:`model_resource`'s form (no id, no url)."""
    from painter.salience import BUILTIN_MODELS, CLASS_COLOURS, load_model

    out = []
    for name in BUILTIN_MODELS:
        model = load_model(name)
        out.append({"id": None, "name": name, "builtin": True,
                    "classes": _classes(model.classes, CLASS_COLOURS), "examples": [],
                    "created_at": None, "url": None})
    return out


def list_models(owner_id):
    """The owner's models, newest first."""
    return get_db().scalars(select(SalienceModelRow)
                            .where(SalienceModelRow.owner_id == owner_id)
                            .order_by(SalienceModelRow.created_at.desc())).all()


def find_model(owner_id, value):
    """The owner's model called ``value`` (or of that id), or None."""
    db = get_db()
    row = db.scalar(select(SalienceModelRow).where(SalienceModelRow.owner_id == owner_id,
                                                   SalienceModelRow.name == value))
    if row is None and len(value) == 32:
        row = db.get(SalienceModelRow, value)
        if row is not None and row.owner_id != owner_id:
            row = None
    return row


def resolve_model(owner_id, value, field="salience_model"):
    """``(model_id, name)`` of a model reference: a built-in name (id None) or one of
    the owner's models by name or id.

    Raises
    ------
    ApiError
        422 naming ``field`` for a name that is no trained model of this owner.
    """
    from painter.salience import BUILTIN_MODELS

    row = find_model(owner_id, value)
    if row is not None:
        return row.id, row.name
    if value in BUILTIN_MODELS:
        return None, value
    raise bad_value(f"'{field}': no trained salience model {value[:64]!r}: train one from masks "
                    f"(POST /api/v1/salience/models) or use a built-in model "
                    f"({', '.join(BUILTIN_MODELS)}).", field)


def attach(job, model_id, model_name, ga=None):
    """Record a salience painting's model and, for a search, its settings (committed)."""
    db = get_db()
    row = SalienceJob(job_id=job.id, model_id=model_id, model_name=model_name, history=[],
                      updated_at=utcnow())
    if ga is not None:
        row.generations, row.population = ga["generations"], ga["population"]
        row.window, row.tolerance = ga["window"], ga["tolerance"]
    db.add(row)
    db.commit()
    return row


# ------------------------------------------------------------------ overlays
def _overlay_key(image, key, kind):
    return f"salience:{image.id}:{key}:{current_app.config['SALIENCE_MAX_SIZE']}:{kind}"


def _rgba_png(rgba):
    from PIL import Image as PILImage

    buf = io.BytesIO()
    PILImage.fromarray(rgba, "RGBA").save(buf, format="PNG", compress_level=3)
    return buf.getvalue()


def _probability_kind(name):
    return f"probability:{name}"


def overlay(owner_id, image, value):
    """The salience map, classes and per-class probabilities of ``image`` under a
    model, computed once and kept as blobs (``cache_key`` per image, model, size and
    overlay).

    Returns
    -------
    dict
        ``model``, ``classes`` (each with its ``probability_url``), ``width``,
        ``height`` (of the overlays, at most ``SALIENCE_MAX_SIZE``), ``map_url``,
        ``classes_url``, ``seconds``.
    """
    import numpy as np

    from painter.salience import CLASS_COLOURS, measure_salience

    model_id, name = resolve_model(owner_id, value, field="model")
    key = model_key(model_id, name)
    db = get_db()

    def find(kind):
        return db.scalar(select(Blob.id).where(Blob.cache_key == _overlay_key(image, key,
                                                                               kind)))

    meta_id = find("meta")
    names = read_blob(db, meta_id)[0].decode().split(",") if meta_id else None
    kinds = ["map", "classes"] + [_probability_kind(n) for n in names or ()]
    seconds = None
    if names is None or any(find(kind) is None for kind in kinds):
        started = time.perf_counter()
        with decode_slot():
            pixels = _working_pixels(image)
            model = engine_model(model_id, name)
            result = measure_salience(pixels, model=model)
        sal = result.salience
        alpha = np.clip(sal / max(float(sal.max()), 1e-6) * 255.0, 0, 255).astype(np.uint8)
        heat = np.empty(sal.shape + (4,), np.uint8)
        heat[..., :3] = MAP_COLOUR
        heat[..., 3] = alpha
        colours = (np.asarray(CLASS_COLOURS) * 255).astype(np.uint8)
        classes = np.zeros(sal.shape + (4,), np.uint8)
        salient = result.classes >= 0
        classes[..., :3][salient] = colours[result.classes[salient] % len(colours)]
        classes[..., 3][salient] = np.maximum(alpha[salient], 96)
        names = list(result.class_names)
        overlays = {"map": heat, "classes": classes}
        for k, class_name in enumerate(names):
            # The class's colour, alpha its probability (absolute, not stretched).
            prob = np.empty(sal.shape + (4,), np.uint8)
            prob[..., :3] = colours[k % len(colours)]
            prob[..., 3] = np.clip(np.rint(result.probabilities[..., k] * 255.0), 0, 255)
            overlays[_probability_kind(class_name)] = prob
        for kind, rgba in overlays.items():
            if find(kind) is None:
                store_blob(db, _rgba_png(rgba), kind="salience.overlay",
                           media_type="image/png", cache_key=_overlay_key(image, key, kind))
        if meta_id is None:
            store_blob(db, ",".join(names).encode(), kind="salience.overlay",
                       media_type="text/plain", cache_key=_overlay_key(image, key, "meta"))
        try:
            db.commit()
        except IntegrityError:      # another request stored them first (same cache keys)
            db.rollback()
        seconds = round(time.perf_counter() - started, 4)
    size = current_app.config["SALIENCE_MAX_SIZE"]
    scale = min(1.0, size / max(image.width, image.height))
    args = {"image_id": image.id, "model": value}
    listed = _classes(names, CLASS_COLOURS)
    for entry in listed:
        entry["probability_url"] = url_for("api.salience.get_probability_png",
                                           class_name=entry["name"], **args)
    return {"image_id": image.id, "model": name, "model_id": model_id,
            "classes": listed,
            "width": max(1, round(image.width * scale)),
            "height": max(1, round(image.height * scale)),
            "map_url": url_for("api.salience.get_map_png", **args),
            "classes_url": url_for("api.salience.get_classes_png", **args),
            "seconds": seconds}


def overlay_png(owner_id, image, value, kind, class_name=None):
    """``(bytes, sha256)`` of one overlay PNG (computed first if needed).

    ``kind`` is ``"map"``, ``"classes"`` or ``"probability"`` (of ``class_name``;
    404 when the model has no such class).
    """
    model_id, name = resolve_model(owner_id, value, field="model")
    db = get_db()
    if kind == "probability":
        listed = overlay(owner_id, image, value)["classes"]
        if class_name not in {c["name"] for c in listed}:
            raise not_found(f"class {class_name[:40]!r} in model {name!r} (it has: "
                            f"{', '.join(c['name'] for c in listed)})", "class_name")
        kind = _probability_kind(class_name)
    cache_key = _overlay_key(image, model_key(model_id, name), kind)
    blob_id = db.scalar(select(Blob.id).where(Blob.cache_key == cache_key))
    if blob_id is None:
        overlay(owner_id, image, value)
        blob_id = db.scalar(select(Blob.id).where(Blob.cache_key == cache_key))
    data, _, sha = read_blob(db, blob_id)
    return data, sha


# ------------------------------------------------------------------ paintings
def salience_resource(job, row):
    """The salience part of a painting's JSON: model, and for a search its settings,
    the generation stored last, ``fitness_history`` and the best painting's URL."""
    out = {"model": row.model_name, "model_id": row.model_id,
           "generations": row.generations}
    if row.generations is not None:
        out.update({"population": row.population, "window": row.window,
                    "tolerance": row.tolerance, "generation": row.generation,
                    "stopped": row.stopped, "best_fitness": row.best_fitness,
                    "fitness_history": list(row.history or []),
                    "best_url": url_for("api.salience.get_best_png", painting_id=job.id),
                    "updated_at": iso(row.updated_at)})
    return out


def best_png(job):
    """The best painting so far of a search, as PNG bytes, or None before the first
    generation was stored."""
    row = get_db().get(SalienceJob, job.id)
    if row is None or row.generations is None:
        return None
    return row.best_png
