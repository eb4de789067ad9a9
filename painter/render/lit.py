"""One textured-stroke pass on a bare canvas, then lighting: what a single-layer
painter (Litwinowicz, streamlines) does after it has its strokes."""

from __future__ import annotations

import time

import numpy as np

from .lighting import apply_lighting
from .raster import render_strokes

__all__ = ["render_lit"]


def render_lit(strokes, shape, *, background, bristle, texture_scale, brush_height,
               stroke_height, light_azimuth, lighting=True):
    """Draw ``strokes`` on a canvas of ``background`` and light its height map.

    Parameters
    ----------
    strokes : StrokeSet
        In drawing order.
    shape : (int, int)
        ``(H, W)`` of the canvas.
    background : (3,) sequence of float
        RGB of the bare canvas, in [0, 1].
    bristle, texture_scale, brush_height, stroke_height : float
        The raster renderer's texture and relief (:func:`render_strokes`).
    light_azimuth : float
        Direction of the light in degrees (:func:`apply_lighting`).
    lighting : bool, optional
        Light the relief; skipped (the canvas is the unlit one) when there is
        no relief at all.

    Returns
    -------
    canvas, unlit : (H, W, 3) float32 ndarray
        Lit (or a copy of the unlit) and unlit painting.
    height : (H, W) float32 ndarray
    timings : dict
        Seconds of ``render`` and ``lighting``.
    """
    h, w = shape
    t0 = time.perf_counter()
    canvas = np.empty((h, w, 3), np.float32)
    canvas[:] = background
    unlit, height = render_strokes(strokes, canvas=canvas, height=np.zeros((h, w), np.float32),
                                   bristle=bristle, texture_scale=texture_scale,
                                   brush_height=brush_height, stroke_height=stroke_height)
    t1 = time.perf_counter()
    if lighting and (brush_height > 0 or stroke_height > 0):
        lit = apply_lighting(unlit, height, azimuth=light_azimuth)
    else:
        lit = unlit.copy()
    return lit, unlit, height, {"render": t1 - t0, "lighting": time.perf_counter() - t1}
