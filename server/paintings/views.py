"""Painting jobs: start (``POST /api/v1/paintings``), list, poll, cancel or delete,
and download the finished painting as PNG, SVG or stroke JSON."""

from __future__ import annotations

import secrets

from flask import Blueprint, current_app, jsonify, request
from sqlalchemy import select

from ..db import blob_path, get_db
from ..http import ApiError, blob_response, file_response, not_found, owned
from ..identity import current_owner_id
from ..models import Blob, Image, Job
from ..salience import service as salience
from ..validation import read_json_object
from . import exports, renders, service
from .design import painting_design
from .resources import accepted, painting_resource
from .results import result_blob, result_blob_id
from .validation import check_fit, check_stroke_budget, painting_parameters

__all__ = ["bp"]

bp = Blueprint("paintings", __name__)


@bp.post("/paintings")
def post_painting():
    owner_id = current_owner_id()
    params = painting_parameters(read_json_object())
    image = owned(Image, params["image_id"], "image", field="image_id")
    check_fit(params, image)
    seed = params["seed"] if params["seed"] is not None else secrets.randbits(32)
    design = painting_design(params, image)
    check_stroke_budget(params["painter"], params["params"], design,
                        (image.height, image.width), params["max_size"])
    model = (salience.resolve_model(owner_id, params["salience_model"] or "default")
             if params["painter"] == salience.PAINTER else None)
    job = service.create_job(owner_id, image.id, painter=params["painter"],
                             params=params["params"], preset=params["preset"], seed=seed,
                             max_size=params["max_size"], ordering=params["ordering"],
                             lighting=params["lighting"], design=design)
    if model is not None:
        salience.attach(job, *model)
    service.submit(job)
    return accepted(job)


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
    if service.cancel_job(job.id):
        db = get_db()
        db.refresh(job)
        return jsonify(painting_resource(job)), 202
    service.delete_job(job.id)
    return "", 204


def _result(painting_id, kind):
    job = owned(Job, painting_id, "painting")
    if job.status != "done":
        raise ApiError(409, "not_ready", f"The painting is {job.status}, not done; its files "
                       "exist once its status is 'done'.")
    name = renders.file_name(job, kind)
    db = get_db()
    blob_id = result_blob_id(db, job.id, kind)
    if blob_id is None and exports.built_by_worker(job, kind):
        body = exports.request_export(job, kind)
        return jsonify(body), 202, {"Retry-After": str(body["retry_after"])}
    path = None if blob_id is None else blob_path(db, blob_id)
    if path is not None:
        blob = db.get(Blob, blob_id)
        return file_response(path, blob.media_type, etag=blob.sha256, filename=name)
    found = result_blob(job, kind)
    if found is None:
        raise not_found("result")
    data, media_type, sha = found
    return blob_response(data, media_type, etag=sha, filename=name)


@bp.get("/paintings/<painting_id>/painting.png")
def get_painting_png(painting_id):
    return _result(painting_id, "png")


@bp.get("/paintings/<painting_id>/painting.svg")
def get_painting_svg(painting_id):
    return _result(painting_id, "svg")


@bp.get("/paintings/<painting_id>/strokes.json")
def get_painting_strokes(painting_id):
    return _result(painting_id, "strokes")


def _render(job, kind):
    """A re-encoded or re-rendered export (:mod:`.renders`): made inline, or 202
    ``building`` while an export task makes it."""
    renders.check_export(job, kind)
    db = get_db()
    blob_id = result_blob_id(db, job.id, kind)
    if blob_id is None and kind in renders.WORKER_KINDS:
        body = exports.request_export(job, kind)
        return jsonify(body), 202, {"Retry-After": str(body["retry_after"])}
    if blob_id is None:
        blob_id = renders.convert_inline(job, kind)
    blob = db.get(Blob, blob_id)
    name = renders.file_name(job, kind)
    path = blob_path(db, blob_id)
    if path is not None:
        return file_response(path, blob.media_type, etag=blob.sha256, filename=name)
    return blob_response(db.get(Blob, blob_id).data, blob.media_type, etag=blob.sha256,
                         filename=name)


def _choice(name, choices, default):
    value = request.args.get(name, default)
    if value not in choices:
        raise ApiError(400, "invalid_request", f"'{name}' must be one of "
                       f"{', '.join(map(str, choices))}, got {value!r}.", field=name)
    return value


@bp.get("/paintings/<painting_id>/export")
def get_painting_export(painting_id):
    """The painting as PNG, JPEG or WebP at 1x, 2x or 4x (``format``, ``scale``)."""
    fmt = _choice("format", tuple(renders.FORMATS), "png")
    scale = int(_choice("scale", tuple(str(s) for s in renders.SCALES), "1"))
    kind = renders.export_kind(fmt, scale)
    if kind == "png":
        return _result(painting_id, "png")
    return _render(owned(Job, painting_id, "painting"), kind)


@bp.get("/paintings/<painting_id>/timelapse.<fmt>")
def get_painting_timelapse(painting_id, fmt):
    """The painting stroke by stroke, as an animated WebP or an MP4."""
    if fmt not in renders.TIMELAPSE_FORMATS:
        raise not_found("time-lapse format")
    return _render(owned(Job, painting_id, "painting"), renders.timelapse_kind(fmt))
