"""Stored photos: their pixels, for the engine."""

from __future__ import annotations

from flask import current_app

from ..db import get_db, read_blob

__all__ = ["image_pixels"]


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
        RGB in [0, 1].
    """
    from painter.imageio import load_image, resize_to_max

    data, _, _ = read_blob(get_db(), image.blob_id)
    pixels = load_image(data, max_pixels=current_app.config["MAX_IMAGE_PIXELS"],
                        max_frames=current_app.config["MAX_IMAGE_FRAMES"])
    return pixels if max_size is None else resize_to_max(pixels, max_size)
