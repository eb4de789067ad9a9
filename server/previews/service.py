"""Previews: a painting request painted small, now, on the request thread; and the
presets of a painter painted from the user's own photo, cached.

A preview is painted by the painting path itself
(:func:`server.paintings.painting.paint_inputs`), on the photo reduced to the
preview size and kept per process (:func:`server.evolutions.cache.preview_pixels`,
shared with the evolution candidates), with every size in pixels scaled by
the ratio of the preview to the painting it previews
(:meth:`painter.parameters.ParameterSet.scaled`), so strokes keep their size
relative to the picture.  Work is admitted by :mod:`.gate`.  The same
request gives the same bytes (a preview without a seed uses
``PREVIEW_SEED``).
"""

from __future__ import annotations

import hashlib
import json

from flask import current_app
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from ..db import get_db, read_blob, store_blob
from ..errors import ApiError
from ..evolutions.cache import preview_pixels
from ..limits import decode_slot
from ..models import Blob
from ..paintings.painting import PaintingInputs, paint_inputs
from ..paintings.stored import LAYERED
from .gate import Stopped, preview_gate

__all__ = ["scaled_inputs", "render_preview", "thumbnail_png", "thumbnail_key",
           "THUMBNAIL_PREFIX"]

#: Blob cache keys of the per-photo preset thumbnails: ``<prefix><image id>:...``
#: (deleted with the image, :func:`server.storage.delete_image`).
THUMBNAIL_PREFIX = "preset-thumb:"


def scaled_inputs(inputs, image_shape, size):
    """``inputs`` (a :class:`PaintingInputs` at its ``max_size``) as a preview of
    ``size`` px paints them: ``max_size`` the preview's, sizes in pixels of the
    painter's parameters and of region styles scaled by preview / painting."""
    from dataclasses import replace

    from painter.imageio import resized_shape
    from painter.painters.registry import get_painter
    from painter.style import Style

    full = max(resized_shape(image_shape, inputs.max_size))
    small = max(resized_shape(image_shape, min(size, inputs.max_size)))
    factor = small / full
    spec = get_painter(inputs.painter)
    params = spec.params.from_dict(inputs.params).scaled(factor).to_dict()
    design = inputs.design
    regions = (design or {}).get("regions")
    if inputs.painter == LAYERED and regions:
        styles = {rid: {**entry, "style": Style.from_dict(entry["style"]).scaled(factor)
                        .to_dict()} for rid, entry in regions["styles"].items()}
        design = {**design, "regions": {**regions, "styles": styles}}
    return replace(inputs, params=params, design=design, max_size=small)


def _progress(gate, ticket):
    def progress(fraction, stage):
        gate.check(ticket)
    return progress


def _stop_reason(exc):
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, Stopped):
            return exc.reason
        exc = exc.__cause__ or exc.__context__
    return None


def _paint_admitted(owner_id, stream, image, inputs, size):
    """PNG bytes of ``inputs`` painted at ``size`` through the gate (see :mod:`.gate`)."""
    from painter.errors import PainterError

    cfg = current_app.config
    inputs = scaled_inputs(inputs, (image.height, image.width), size)
    with decode_slot():
        pixels = preview_pixels(image, inputs.max_size)
    gate = preview_gate()
    ticket = gate.enter(owner_id, stream, wait=cfg["PREVIEW_WAIT"],
                        time_limit=cfg["PREVIEW_TIME_LIMIT"])
    try:
        try:
            painting = paint_inputs(get_db(), image, inputs, pixels=pixels,
                                    progress=_progress(gate, ticket))
        except (PainterError, ValueError) as exc:
            reason = _stop_reason(exc)
            if reason == "superseded":
                raise ApiError(409, "superseded", "A newer preview of the same settings "
                               "stream was asked for; this one was dropped.") from None
            if reason == "timeout":
                raise ApiError(422, "too_slow", f"This preview would take longer than "
                               f"{cfg['PREVIEW_TIME_LIMIT']} s; paint it instead.") from None
            raise ApiError(422, "invalid_value", f"The preview cannot be painted: {exc}") \
                from None
    finally:
        gate.leave(ticket)
    from painter.imageio import encode_png

    return encode_png(painting.canvas, compress_level=1)


def render_preview(owner_id, session, image, inputs, size):
    """PNG bytes of the preview of ``inputs`` (a painting request of ``image``) at
    ``size`` px, for the stream ``(owner_id, session)``.

    Raises
    ------
    ApiError
        409 ``superseded``, 429 ``too_many_previews``, 503 ``busy`` (the gate),
        422 ``too_slow`` or ``invalid_value``.
    """
    return _paint_admitted(owner_id, f"preview:{session}", image, inputs, size)


def thumbnail_key(image, inputs, size):
    """The blob cache key of a preset thumbnail of ``image``."""
    spec = json.dumps({"painter": inputs.painter, "params": inputs.params, "seed": inputs.seed,
                       "max_size": inputs.max_size, "size": size}, sort_keys=True)
    digest = hashlib.sha256(spec.encode("utf-8")).hexdigest()[:24]
    return f"{THUMBNAIL_PREFIX}{image.id}:{inputs.painter}:{digest}"


def _cached(db, key):
    blob_id = db.scalar(select(Blob.id).where(Blob.cache_key == key))
    return None if blob_id is None else read_blob(db, blob_id)


def thumbnail_png(owner_id, image, painter, preset, *, max_size):
    """``(png, sha256)`` of ``preset`` of ``painter`` painted from ``image`` at
    ``PREVIEW_THUMBNAIL_SIZE`` px as a painting of ``max_size`` would look,
    painted once and kept as a blob keyed by the image, painter, parameters
    and sizes."""
    from painter.painters.registry import get_painter

    cfg = current_app.config
    spec = get_painter(painter)
    size = int(cfg["PREVIEW_THUMBNAIL_SIZE"])
    inputs = PaintingInputs(painter=spec.name, params=spec.make_params(preset=preset).to_dict(),
                            seed=int(cfg["THUMBNAIL_SEED"]), max_size=max_size)
    db = get_db()
    key = thumbnail_key(image, inputs, size)
    hit = _cached(db, key)
    if hit is None:
        png = _paint_admitted(owner_id, f"thumbnail:{painter}:{preset}", image, inputs, size)
        blob = store_blob(db, png, kind="thumbnail", media_type="image/png", cache_key=key)
        try:
            db.commit()
            return png, blob.sha256
        except IntegrityError:      # painted twice at once: keep the first
            db.rollback()
            hit = _cached(db, key)
    data, _, sha = hit
    return data, sha
