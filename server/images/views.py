"""Uploads: ``POST /api/v1/images`` (the original bytes stored as uploaded, after one
guarded decode that checks them and makes the thumbnail), the image's resource, its
content (the original), a thumbnail and a browser-ready display copy."""

from __future__ import annotations

from flask import Blueprint, current_app, jsonify, request, url_for

from ..db import get_db, new_id, read_blob, store_blob
from ..http import ApiError, blob_response, iso, owned
from ..identity import current_owner_id, ensure_owner
from ..limits import decode_slot
from ..models import Image
from ..quotas import check_storage_quota
from ..storage import delete_image
from . import service

__all__ = ["bp", "image_resource"]

bp = Blueprint("images", __name__)

_EXTENSIONS = {"image/png": "png", "image/jpeg": "jpg", "image/webp": "webp",
               "image/bmp": "bmp", "image/tiff": "tif", "image/gif": "gif"}


def image_resource(image):
    def link(endpoint):
        return url_for(endpoint, image_id=image.id)

    return {"id": image.id, "width": image.width, "height": image.height,
            "url": link("api.images.get_image"),
            "content_url": link("api.images.get_image_content"),
            "display_url": link("api.images.get_image_display"),
            "thumbnail_url": link("api.images.get_image_thumbnail"),
            "created_at": iso(image.created_at)}


def _decode_errors(call):
    """Run ``call`` (a guarded decode) in a decode slot, its refusals as 415 / 422."""
    from painter.errors import ImageDecodeError, ImageTooLarge, UnsupportedImageFormat

    try:
        with decode_slot():
            return call()
    except UnsupportedImageFormat as exc:
        raise ApiError(415, "unsupported_media_type", f"{exc} Upload a PNG, JPEG, WebP, BMP, "
                       "TIFF or GIF image.", field="file") from None
    except (ImageTooLarge, ImageDecodeError) as exc:
        raise ApiError(422, "invalid_image", str(exc), field="file") from None


@bp.post("/images")
def post_image():
    from painter.imageio import check_upload

    owner_id = current_owner_id()
    if request.mimetype != "multipart/form-data":
        raise ApiError(415, "unsupported_media_type",
                       "Upload the image as multipart/form-data in the field 'file'.")
    for key in list(request.form) + [k for k in request.files if k != "file"]:
        raise ApiError(400, "invalid_request",
                       f"Unknown field {key!r}: an upload takes only 'file'.", field=key)
    if len(request.files.getlist("file")) > 1:
        raise ApiError(400, "invalid_request", "More than one 'file' part: an upload takes "
                       "one image.", field="file")
    upload = request.files.get("file")
    if upload is None:
        raise ApiError(400, "invalid_request", "The image file is missing: send it in the "
                       "multipart field 'file'.", field="file")
    cfg = current_app.config
    holder = {}

    def check():
        holder["data"] = upload.read()   # in the slot: a waiting upload stays in its temp file
        return check_upload(holder["data"], max_pixels=cfg["MAX_IMAGE_PIXELS"],
                            max_frames=cfg["MAX_IMAGE_FRAMES"],
                            thumbnail_size=cfg["IMAGE_THUMBNAIL_SIZE"])

    checked = _decode_errors(check)
    data = holder.pop("data")
    check_storage_quota(owner_id, len(data) + len(checked.thumbnail))
    ensure_owner(owner_id)
    db = get_db()
    blob = store_blob(db, data, kind="upload", media_type=checked.media_type)
    del data
    thumbnail = store_blob(db, checked.thumbnail, kind="upload.thumbnail",
                           media_type="image/jpeg")
    db.flush()
    image = Image(id=new_id(), owner_id=owner_id, blob_id=blob.id, width=checked.width,
                  height=checked.height, thumbnail_blob_id=thumbnail.id,
                  display_blob_id=blob.id if checked.browser_ready else None)
    db.add(image)
    db.commit()
    response = jsonify(image_resource(image))
    response.status_code = 201
    response.headers["Location"] = url_for("api.images.get_image", image_id=image.id)
    return response


@bp.get("/images/<image_id>")
def get_image(image_id):
    return jsonify(image_resource(owned(Image, image_id, "image")))


@bp.delete("/images/<image_id>")
def delete_image_view(image_id):
    """Delete the image with its paintings, segmentations, evolutions and their files."""
    delete_image(get_db(), owned(Image, image_id, "image"))
    return "", 204


def _send(image, data, media_type, sha, stem):
    ext = _EXTENSIONS.get(media_type, "bin")
    return blob_response(data, media_type, etag=sha, filename=f"{stem}-{image.id}.{ext}")


@bp.get("/images/<image_id>/content")
def get_image_content(image_id):
    """The original bytes, as uploaded."""
    image = owned(Image, image_id, "image")
    return _send(image, *read_blob(get_db(), image.blob_id), "image")


@bp.get("/images/<image_id>/thumbnail")
def get_image_thumbnail(image_id):
    """The JPEG thumbnail (made on the first request for an image stored before
    thumbnails existed)."""
    image = owned(Image, image_id, "image")
    blob_id = image.thumbnail_blob_id
    if blob_id is None:
        blob_id = _decode_errors(lambda: service.make_thumbnail(image))
    return _send(image, *read_blob(get_db(), blob_id), "thumbnail")


@bp.get("/images/<image_id>/display")
def get_image_display(image_id):
    """What a browser shows as the engine sees the photo: the original when a
    browser shows it so (JPEG, PNG, WebP, GIF, BMP without a rotating EXIF tag
    outside JPEG), else a PNG made once."""
    image = owned(Image, image_id, "image")
    blob_id = image.display_blob_id
    if blob_id is None:
        blob_id = _decode_errors(lambda: service.display_blob_id(image))
    return _send(image, *read_blob(get_db(), blob_id), "image")
