"""Bounds on the work a request thread does.

Request threads are few (``painterly serve --threads``, 8): a request that
decodes a 25 Mpx photo or rasterises thousands of shapes holds one, and with
it memory.  So:

* **Decodes** (an upload, and every synchronous endpoint that decodes a
  stored photo or label map: segmentation, field preview, overlay, style
  maps) take one of
  ``DECODE_CONCURRENCY`` slots per process (default 2), waiting at most
  ``DECODE_WAIT`` seconds (3: a waiting request holds one of the few request
  threads), else 503 ``busy`` with ``Retry-After``.  An upload's bytes are
  read only inside its slot (until then they stay in the multipart temp
  file).  A decode of the largest accepted image (``MAX_IMAGE_PIXELS``,
  25 Mpx) peaks at about ``DECODE_BYTES_PER_PIXEL`` (11) bytes per pixel
  (measured: 262 MiB for a 5000 x 5000 PNG upload when uploads were still
  re-encoded: Pillow's image, the uint8 array, the PNG; an upload now keeps its
  original bytes and encodes only a thumbnail, so it peaks lower), so the decodes of one process stay under
  ``DECODE_CONCURRENCY x 275 MB`` (550 MB) whatever the number of clients.
* **Drawn shapes** (a segmentation's, and the brush strokes of a painting's
  painted ``weights`` / ``density`` map) are bounded before any is drawn
  (:func:`check_shape_work`):
  at most ``MAX_SHAPES`` shapes, ``MAX_SHAPE_POINTS`` points in all, and an
  estimated painted area (what OpenCV fills: a brush's capsules, a polygon's
  bounding box) of ``MAX_SHAPE_AREA`` times the image's pixels.
"""

from __future__ import annotations

import contextlib
import math
import threading

import numpy as np
from flask import current_app

from .errors import ApiError

__all__ = ["decode_slot", "check_shape_work", "shape_area", "DECODE_BYTES_PER_PIXEL"]

#: Peak bytes per pixel of one decode (see the module docstring).
DECODE_BYTES_PER_PIXEL = 11

_SLOTS = "painterly.decode_slots"


def _slots(app):
    slots = app.extensions.get(_SLOTS)
    if slots is None:
        slots = app.extensions.setdefault(
            _SLOTS, threading.BoundedSemaphore(int(app.config["DECODE_CONCURRENCY"])))
    return slots


@contextlib.contextmanager
def decode_slot():
    """Hold one of the app's decode slots for the block (503 ``busy`` if none frees
    within ``DECODE_WAIT`` seconds)."""
    app = current_app._get_current_object()
    slots = _slots(app)
    if not slots.acquire(timeout=float(app.config["DECODE_WAIT"])):
        raise ApiError(503, "busy", "The server is decoding other images; try again in a few "
                                    "seconds.", headers={"Retry-After": "5"})
    try:
        yield
    finally:
        slots.release()


def _points(item):
    try:
        points = np.asarray(item.get("points"), dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError):
        return None
    return points if np.isfinite(points).all() else None


def shape_area(item, image_pixels, *, brush=False):
    """Estimated pixels OpenCV fills for one shape dict (0 for one it will refuse);
    ``brush``: the item is a brush stroke whatever its type (a painted map's)."""
    points = _points(item)
    if points is None or len(points) == 0:
        return 0.0
    if brush or item.get("type") in ("brush", "eraser"):
        radius = item.get("radius")
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) or \
                not math.isfinite(radius) or radius <= 0:
            return 0.0
        lengths = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(1)
        capsules = np.minimum((lengths + 2 * radius) * 2 * radius, image_pixels)
        return float(capsules.sum())
    span = points.max(axis=0) - points.min(axis=0) + 1
    return float(min(span[0] * span[1], image_pixels))


def check_shape_work(shapes, shape, *, field="shapes", brushes=False):
    """422 naming ``field`` when drawing ``shapes`` on an image of ``shape`` would be
    more work than the limits allow (see the module docstring); ``brushes``: every
    shape is a brush stroke (the strokes of a painted weight or density map)."""
    cfg = current_app.config
    if len(shapes) > cfg["MAX_SHAPES"]:
        raise ApiError(422, "invalid_value", f"{field}: {len(shapes):,} shapes, more than the "
                       f"limit of {cfg['MAX_SHAPES']:,}.", field=field)
    points = sum(len(item.get("points") or ()) if isinstance(item.get("points"), list) else 0
                 for item in shapes)
    if points > cfg["MAX_SHAPE_POINTS"]:
        raise ApiError(422, "invalid_value", f"{field}: {points:,} points in all, more than the "
                       f"limit of {cfg['MAX_SHAPE_POINTS']:,}.", field=field)
    pixels = shape[0] * shape[1]
    area = sum(shape_area(item, pixels, brush=brushes) for item in shapes)
    limit = cfg["MAX_SHAPE_AREA"] * pixels
    if area > limit:
        raise ApiError(422, "invalid_value", f"{field}: they would paint about {area:,.0f} "
                       f"pixels, more than the limit of {limit:,.0f} ({cfg['MAX_SHAPE_AREA']} "
                       "times the image's pixels); use fewer or thinner brush strokes.",
                       field=field)
