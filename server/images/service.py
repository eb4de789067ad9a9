"""Stored photos: their pixels for the engine, and the thumbnail and display copy
made once for an image that lacks them."""

from __future__ import annotations

from flask import current_app
from sqlalchemy import update

from ..db import get_db, read_blob, store_blob
from ..models import Image

__all__ = ["image_pixels", "make_thumbnail", "display_blob_id"]


def image_pixels(image, *, max_size=None):
    """The photo of an ``images`` row as an engine image.

    Parameters
    ----------
    image : server.models.Image
    max_size : int, optional
        Reduce it so its longest side is at most this
        (:func:`painter.imageio.resize_to_max`).

    Returns
    -------
    (H, W, 3) float32 ndarray
        RGB in [0, 1], EXIF orientation applied (the stored bytes are the
        original upload).
    """
    from painter.imageio import load_image, resize_to_max

    data, _, _ = read_blob(get_db(), image.blob_id)
    pixels = load_image(data, max_pixels=current_app.config["MAX_IMAGE_PIXELS"],
                        max_frames=current_app.config["MAX_IMAGE_FRAMES"])
    return pixels if max_size is None else resize_to_max(pixels, max_size)


def _check(image):
    from painter.imageio import check_upload

    cfg = current_app.config
    data, _, _ = read_blob(get_db(), image.blob_id)
    return check_upload(data, max_pixels=cfg["MAX_IMAGE_PIXELS"],
                        max_frames=cfg["MAX_IMAGE_FRAMES"],
                        thumbnail_size=cfg["IMAGE_THUMBNAIL_SIZE"])


def _keep(image, column, blob_id):
    """Record ``blob_id`` in ``column`` of the image unless another request did
    first; returns the id that stays."""
    db = get_db()
    done = db.execute(update(Image).where(Image.id == image.id, column.is_(None))
                      .values({column.key: blob_id}))
    db.commit()
    db.refresh(image)
    return blob_id if done.rowcount == 1 else getattr(image, column.key)


def make_thumbnail(image):
    """Make, store and return the blob id of the thumbnail of an image stored
    before uploads kept one (the caller holds a decode slot)."""
    checked = _check(image)
    db = get_db()
    blob = store_blob(db, checked.thumbnail, kind="upload.thumbnail", media_type="image/jpeg")
    db.flush()
    return _keep(image, Image.thumbnail_blob_id, blob.id)


def display_blob_id(image):
    """The blob a browser shows as the engine sees the photo, made once: the
    original when browsers show it so, else an RGB PNG with the orientation
    applied (the caller holds a decode slot)."""
    from painter.imageio import normalize_upload

    checked = _check(image)
    if checked.browser_ready:
        return _keep(image, Image.display_blob_id, image.blob_id)
    data, _, _ = read_blob(get_db(), image.blob_id)
    cfg = current_app.config
    png, _, _ = normalize_upload(data, max_pixels=cfg["MAX_IMAGE_PIXELS"],
                                 max_frames=cfg["MAX_IMAGE_FRAMES"])
    db = get_db()
    blob = store_blob(db, png, kind="upload.display", media_type="image/png")
    db.flush()
    return _keep(image, Image.display_blob_id, blob.id)
