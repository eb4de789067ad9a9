"""Uploads: ``POST /api/v1/images`` (re-encoded as PNG, EXIF orientation applied,
metadata stripped), the image's resource and its content."""

from __future__ import annotations

from flask import Blueprint, current_app, jsonify, request, url_for

from ..db import get_db, new_id, read_blob, store_blob
from ..http import ApiError, blob_response, iso, owned
from ..identity import current_owner_id, ensure_owner
from ..limits import decode_slot
from ..models import Image
from ..quotas import check_storage_quota
from ..storage import delete_image

__all__ = ["bp", "image_resource"]

bp = Blueprint("images", __name__)


def image_resource(image):
    return {"id": image.id, "width": image.width, "height": image.height,
            "url": url_for("api.images.get_image", image_id=image.id),
            "content_url": url_for("api.images.get_image_content", image_id=image.id),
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
    if len(request.files.getlist("file")) > 1:
        raise ApiError(400, "invalid_request", "More than one 'file' part: an upload takes "
                       "one image.", field="file")
    upload = request.files.get("file")
    if upload is None:
        raise ApiError(400, "invalid_request", "The image file is missing: send it in the "
                       "multipart field 'file'.", field="file")
    try:
        with decode_slot():
            data = upload.read()       # in the slot: a waiting upload stays in its temp file
            png, width, height = normalize_upload(
                data, max_pixels=current_app.config["MAX_IMAGE_PIXELS"],
                max_frames=current_app.config["MAX_IMAGE_FRAMES"])
    except UnsupportedImageFormat as exc:
        raise ApiError(415, "unsupported_media_type", f"{exc} Upload a PNG, JPEG, WebP, BMP, "
                       "TIFF or GIF image.", field="file") from None
    except ImageTooLarge as exc:
        raise ApiError(422, "invalid_image", str(exc), field="file") from None
    except ImageDecodeError as exc:
        raise ApiError(422, "invalid_image", str(exc), field="file") from None
    check_storage_quota(owner_id, len(png))
    ensure_owner(owner_id)
    db = get_db()
    blob = store_blob(db, png, kind="upload", media_type="image/png")
    image = Image(id=new_id(), owner_id=owner_id, blob_id=blob.id, width=width, height=height)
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


@bp.get("/images/<image_id>/content")
def get_image_content(image_id):
    image = owned(Image, image_id, "image")
    data, media_type, sha = read_blob(get_db(), image.blob_id)
    return blob_response(data, media_type, etag=sha, filename=f"image-{image.id}.png")
