"""The HTTP API v1 blueprint (``/api/v1``), documented in :mod:`server.openapi`.

Views are thin: parse and check the request (:mod:`server.validation`), find
the owner's rows (another owner's resource is simply not found), call
:mod:`server.jobs`, answer JSON.
"""

from __future__ import annotations

import logging
import secrets

from flask import Blueprint, current_app, jsonify, request, url_for
from sqlalchemy import select

from . import jobs
from .db import get_db, new_id, read_blob, store_blob
from .http import ApiError, blob_response, iso, not_found, owned, queue_unavailable
from .identity import create_token, current_owner_id, ensure_owner
from .models import Image, Job
from .regions_api import painting_design, public_design
from .validation import painting_parameters, read_json_object

__all__ = ["bp", "painting_resource", "image_resource"]

log = logging.getLogger(__name__)

bp = Blueprint("api", __name__, url_prefix="/api/v1")


@bp.after_request
def _no_store(response):
    if response.mimetype == "application/json" and "Cache-Control" not in response.headers:
        response.headers["Cache-Control"] = "no-store"
    return response


# ----------------------------------------------------------------- tokens
@bp.post("/tokens")
def post_token():
    body = read_json_object(allow_empty=True)
    if body:
        field = next(iter(body))
        raise ApiError(400, "invalid_request", f"Unknown field {field!r}: a token "
                       "request takes no fields.", field=field)
    owner_id = current_owner_id()
    token = create_token(owner_id)
    return jsonify({"token": token, "owner_id": owner_id}), 201


# ----------------------------------------------------------------- images
def image_resource(image):
    return {"id": image.id, "width": image.width, "height": image.height,
            "url": url_for("api.get_image", image_id=image.id),
            "content_url": url_for("api.get_image_content", image_id=image.id),
            "created_at": iso(image.created_at)}


@bp.post("/images")
def post_image():
    from painter.errors import ImageDecodeError, ImageTooLarge, UnsupportedImageFormat
    from painter.imageio import normalize_upload

    owner_id = current_owner_id()
    if request.mimetype != "multipart/form-data":
        raise ApiError(415, "unsupported_media_type",
                       "Upload the image as multipart/form-data in the field 'file'.")
    for key in list(request.form) + [k for k in request.files if k != "file"]:
        raise ApiError(400, "invalid_request",
                       f"Unknown field {key!r}: an upload takes only 'file'.", field=key)
    upload = request.files.get("file")
    if upload is None:
        raise ApiError(400, "invalid_request", "The image file is missing: send it in the "
                       "multipart field 'file'.", field="file")
    data = upload.read()
    try:
        png, width, height = normalize_upload(data,
                                              max_pixels=current_app.config["MAX_IMAGE_PIXELS"])
    except UnsupportedImageFormat as exc:
        raise ApiError(415, "unsupported_media_type", f"{exc} Upload a PNG, JPEG, WebP, BMP, "
                       "TIFF or GIF image.", field="file") from None
    except ImageTooLarge as exc:
        raise ApiError(422, "invalid_image", str(exc), field="file") from None
    except ImageDecodeError as exc:
        raise ApiError(422, "invalid_image", str(exc), field="file") from None
    ensure_owner(owner_id)
    db = get_db()
    blob = store_blob(db, png, kind="upload", media_type="image/png")
    image = Image(id=new_id(), owner_id=owner_id, blob_id=blob.id, width=width, height=height)
    db.add(image)
    db.commit()
    response = jsonify(image_resource(image))
    response.status_code = 201
    response.headers["Location"] = url_for("api.get_image", image_id=image.id)
    return response


@bp.get("/images/<image_id>")
def get_image(image_id):
    return jsonify(image_resource(owned(Image, image_id, "image")))


@bp.get("/images/<image_id>/content")
def get_image_content(image_id):
    image = owned(Image, image_id, "image")
    data, media_type, sha = read_blob(get_db(), image.blob_id)
    return blob_response(data, media_type, etag=sha, filename=f"image-{image.id}.png")


# ---------------------------------------------------------------- presets
@bp.get("/presets")
def get_presets():
    from painter.style import PRESETS, Style

    presets = [{**p.to_dict(),
                "thumbnail_url": url_for("api.get_preset_thumbnail", name=p.name)}
               for p in PRESETS.values()]
    response = jsonify({"presets": presets, "parameters": Style.parameter_info()})
    response.headers["Cache-Control"] = "public, max-age=300"
    return response


@bp.get("/presets/<name>/thumbnail.png")
def get_preset_thumbnail(name):
    from painter.style import PRESETS

    from .thumbnails import thumbnail_png

    preset = PRESETS.get(name)
    if preset is None:
        raise not_found("preset")
    data, sha = thumbnail_png(preset)
    return blob_response(data, "image/png", etag=sha, cache_control="public, max-age=86400")


# -------------------------------------------------------------- paintings
def painting_resource(job):
    def link(endpoint):
        return url_for(endpoint, painting_id=job.id)

    error = None
    if job.error_code:
        error = {"code": job.error_code, "message": job.error_message or ""}
    return {
        "id": job.id,
        "status": job.status,
        "progress": round(float(job.progress), 4),
        "stage": job.stage,
        "error": error,
        "created_at": iso(job.created_at),
        "started_at": iso(job.started_at),
        "finished_at": iso(job.finished_at),
        "timings": job.timings,
        "parameters": {"image_id": job.image_id, "preset": job.preset, "style": job.style,
                       "seed": job.seed, "max_size": job.max_size, "ordering": job.ordering,
                       "lighting": job.lighting, **public_design(job.design)},
        "stroke_count": job.stroke_count,
        "width": job.width,
        "height": job.height,
        "attempts": job.attempts,
        "links": {"self": link("api.get_painting"),
                  "image": url_for("api.get_image", image_id=job.image_id),
                  "png": link("api.get_painting_png"),
                  "svg": link("api.get_painting_svg"),
                  "strokes": link("api.get_painting_strokes")},
    }


@bp.post("/paintings")
def post_painting():
    owner_id = current_owner_id()
    params = painting_parameters(read_json_object())
    image = owned(Image, params["image_id"], "image", field="image_id")
    seed = params["seed"] if params["seed"] is not None else secrets.randbits(32)
    design = painting_design(params, image)
    job = jobs.create_job(owner_id, image.id, preset=params["preset"], style=params["style"],
                          seed=seed, max_size=params["max_size"], ordering=params["ordering"],
                          lighting=params["lighting"], design=design)
    return painting_accepted(job)


def painting_accepted(job):
    """Hand a new job to the workers and answer 202 with its resource.

    A broker that cannot take the job fails it at once and answers 503, so
    no job waits forever in ``queued``.
    """
    try:
        jobs.enqueue(job.id)
    except Exception as exc:
        log.error("could not publish job %s: %s", job.id, exc)
        jobs.fail_unqueued(job.id, "The job could not be handed to a worker: the broker is "
                                   "unavailable.")
        raise queue_unavailable() from None
    response = jsonify(painting_resource(job))
    response.status_code = 202
    response.headers["Location"] = url_for("api.get_painting", painting_id=job.id)
    return response


@bp.get("/paintings")
def list_paintings():
    limit_text = request.args.get("limit")
    limit = current_app.config["LIST_LIMIT"]
    if limit_text is not None:
        if not limit_text.isdigit() or not 1 <= int(limit_text) <= 1000:
            raise ApiError(400, "invalid_request", "'limit' must be an integer in [1, 1000].",
                           field="limit")
        limit = int(limit_text)
    rows = get_db().scalars(select(Job).where(Job.owner_id == current_owner_id())
                            .order_by(Job.created_at.desc(), Job.id.desc()).limit(limit)).all()
    return jsonify({"paintings": [painting_resource(job) for job in rows]})


@bp.get("/paintings/<painting_id>")
def get_painting(painting_id):
    return jsonify(painting_resource(owned(Job, painting_id, "painting")))


@bp.delete("/paintings/<painting_id>")
def delete_painting(painting_id):
    job = owned(Job, painting_id, "painting")
    if jobs.cancel_job(job.id):
        db = get_db()
        db.refresh(job)
        return jsonify(painting_resource(job)), 202
    jobs.delete_job(job.id)
    return "", 204


def _result(painting_id, kind):
    from .results import RESULT_KINDS, result_blob

    job = owned(Job, painting_id, "painting")
    if job.status != "done":
        raise ApiError(409, "not_ready", f"The painting is {job.status}, not done; its files "
                       "exist once its status is 'done'.")
    found = result_blob(job, kind)
    if found is None:
        raise not_found("result")
    data, media_type, sha = found
    name = RESULT_KINDS[kind][1]
    return blob_response(data, media_type, etag=sha, filename=f"{job.id}-{name}")


@bp.get("/paintings/<painting_id>/painting.png")
def get_painting_png(painting_id):
    return _result(painting_id, "png")


@bp.get("/paintings/<painting_id>/painting.svg")
def get_painting_svg(painting_id):
    return _result(painting_id, "svg")


@bp.get("/paintings/<painting_id>/strokes.json")
def get_painting_strokes(painting_id):
    return _result(painting_id, "strokes")


# ---------------------------------------------------------------- openapi
@bp.get("/openapi.json")
def get_openapi():
    from .openapi import openapi_document

    response = jsonify(openapi_document())
    response.headers["Cache-Control"] = "public, max-age=300"
    return response
