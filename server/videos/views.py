"""Videos (``/api/v1/videos``) and video paintings (``/api/v1/video-paintings``): HTTP
only; the work is :mod:`server.videos.service` and the worker."""

from __future__ import annotations

import secrets

from flask import Blueprint, current_app, jsonify, request, url_for
from sqlalchemy import select

from ..db import get_db, read_blob
from ..http import ApiError, bad_value, blob_response, not_found, owned
from ..identity import current_owner_id, ensure_owner
from ..models import Video, VideoFrame, VideoPainting
from ..paintings.stored import LAYERED
from ..paintings.validation import check_stroke_budget
from ..validation import read_json_object
from . import service
from .resources import accepted, painting_resource, video_resource
from .validation import check_keyframes, painting_request, preview_request

__all__ = ["bp"]

bp = Blueprint("videos", __name__)


def _engine_error(exc):
    from painter.errors import UnsupportedVideoFormat

    if isinstance(exc, UnsupportedVideoFormat):
        return ApiError(415, "unsupported_media_type", f"{exc}", field="file")
    return ApiError(422, "invalid_video", str(exc), field="file")


@bp.post("/videos")
def post_video():
    from painter.errors import ImageError, VideoError

    owner_id = current_owner_id()
    if request.mimetype != "multipart/form-data":
        raise ApiError(415, "unsupported_media_type",
                       "Upload the clip as multipart/form-data in the field 'file'.")
    for key in list(request.form) + [k for k in request.files if k != "file"]:
        raise ApiError(400, "invalid_request",
                       f"Unknown field {key!r}: an upload takes only 'file'.", field=key)
    upload = request.files.get("file")
    if upload is None:
        raise ApiError(400, "invalid_request", "The clip is missing: send it in the "
                       "multipart field 'file'.", field="file")
    data = upload.read()
    ensure_owner(owner_id)
    try:
        video = service.store_video(owner_id, data)
    except (VideoError, ImageError) as exc:
        raise _engine_error(exc) from None
    response = jsonify(video_resource(video))
    response.status_code = 201
    response.headers["Location"] = url_for("api.videos.get_video", video_id=video.id)
    return response


@bp.get("/videos/<video_id>")
def get_video(video_id):
    return jsonify(video_resource(owned(Video, video_id, "video")))


@bp.get("/videos/<video_id>/content")
def get_video_content(video_id):
    video = owned(Video, video_id, "video")
    data, media_type, sha = read_blob(get_db(), video.blob_id)
    return blob_response(data, media_type, etag=sha, filename=f"video-{video.id}")


def _frame_index(index, count=None):
    """A frame number from the path: 404 unless a non-negative integer below ``count``."""
    if not (isinstance(index, str) and index.isdigit() and len(index) < 10):
        raise not_found("frame")
    index = int(index)
    if count is not None and not index < count:
        raise not_found("frame")
    return index


@bp.get("/videos/<video_id>/frames/<index>.png")
def get_video_frame(video_id, index):
    video = owned(Video, video_id, "video")
    index = _frame_index(index, video.frames)
    max_size = request.args.get("max_size")
    if max_size is not None and (not max_size.isdigit() or not 16 <= int(max_size) <= 4096):
        raise bad_value("'max_size' must be an integer in [16, 4096].", "max_size")
    png = service.source_frame_png(video, index,
                                   max_size=int(max_size) if max_size else None)
    return blob_response(png, "image/png", filename=f"video-{video.id}-{index}.png")


@bp.post("/videos/<video_id>/preview")
def post_video_preview(video_id):
    from painter.errors import PainterError

    video = owned(Video, video_id, "video")
    req = preview_request(read_json_object(), video)
    try:
        png = service.preview_png(video, req)
    except PainterError as exc:
        raise bad_value(str(exc), "keyframes") from None
    return blob_response(png, "image/png", cache_control="no-store")


@bp.post("/video-paintings")
def post_painting():
    from painter.imageio import resized_shape

    owner_id = current_owner_id()
    req = painting_request(read_json_object())
    video = owned(Video, req["video_id"], "video", field="video_id")
    check_keyframes(req["keyframes"], req["style"],
                    resized_shape((video.height, video.width), req["max_size"]))
    # A frame keeps at most ``capacity`` strokes in each cell of a layer's grid and
    # adds at most one where the cell is uncovered.
    check_stroke_budget(LAYERED, req["style"], None, (video.height, video.width),
                        req["max_size"], per="video frame",
                        factor=req["options"]["capacity"] + 1)
    seed = req["seed"] if req["seed"] is not None else secrets.randbits(32)
    job = service.create_painting(owner_id, video, req, seed)
    service.submit(job)
    return accepted(job)


@bp.get("/video-paintings")
def list_paintings():
    rows = get_db().scalars(select(VideoPainting)
                            .where(VideoPainting.owner_id == current_owner_id())
                            .order_by(VideoPainting.created_at.desc())
                            .limit(current_app.config["LIST_LIMIT"])).all()
    return jsonify({"video_paintings": [painting_resource(j) for j in rows]})


@bp.get("/video-paintings/<painting_id>")
def get_painting(painting_id):
    return jsonify(painting_resource(owned(VideoPainting, painting_id, "video painting")))


@bp.delete("/video-paintings/<painting_id>")
def delete_painting(painting_id):
    job = owned(VideoPainting, painting_id, "video painting")
    if service.cancel_painting(job.id):
        get_db().refresh(job)
        return jsonify(painting_resource(job)), 202
    service.delete_painting(job.id)
    return "", 204


def _frame_row(painting_id, index):
    job = owned(VideoPainting, painting_id, "video painting")
    index = _frame_index(index)
    # The frame of the earliest chunk that painted it (the cross-faded one once done).
    row = get_db().scalars(select(VideoFrame).where(VideoFrame.painting_id == job.id,
                                                    VideoFrame.index == index)
                           .order_by(VideoFrame.chunk).limit(1)).first()
    if row is None:
        if job.frames is not None and not 0 <= index < job.frames:
            raise not_found("frame")
        raise ApiError(409, "not_ready", f"Frame {index} is not painted yet.")
    return job, row


@bp.get("/video-paintings/<painting_id>/frames/<index>.png")
def get_painting_frame(painting_id, index):
    job, row = _frame_row(painting_id, index)
    data, media_type, sha = read_blob(get_db(), row.blob_id)
    return blob_response(data, media_type, etag=sha, filename=f"{job.id}-{row.index:06d}.png")


@bp.get("/video-paintings/<painting_id>/frames/<index>/strokes.json")
def get_painting_strokes(painting_id, index):
    job, row = _frame_row(painting_id, index)
    if row.strokes_blob_id is None:
        raise not_found("stroke list (ask for 'strokes': true)")
    data, media_type, sha = read_blob(get_db(), row.strokes_blob_id)
    return blob_response(data, media_type, etag=sha, filename=f"{job.id}-{row.index:06d}.json")


def _result(painting_id, column, name):
    job = owned(VideoPainting, painting_id, "video painting")
    if job.status != "done":
        raise ApiError(409, "not_ready", f"The video painting is {job.status}, not done; its "
                       "files exist once its status is 'done'.")
    data, media_type, sha = read_blob(get_db(), getattr(job, column))
    return blob_response(data, media_type, etag=sha, filename=f"{job.id}-{name}")


@bp.get("/video-paintings/<painting_id>/video.mp4")
def get_painting_mp4(painting_id):
    return _result(painting_id, "mp4_blob_id", "video.mp4")


@bp.get("/video-paintings/<painting_id>/video.webm")
def get_painting_webm(painting_id):
    job = owned(VideoPainting, painting_id, "video painting")
    if job.status == "done" and job.webm_blob_id is None:
        raise not_found("WebM of this video painting (it was painted before WebMs were "
                        "written; download the MP4 or the PNG frames)")
    return _result(painting_id, "webm_blob_id", "video.webm")


@bp.get("/video-paintings/<painting_id>/frames.zip")
def get_painting_zip(painting_id):
    return _result(painting_id, "zip_blob_id", "frames.zip")
