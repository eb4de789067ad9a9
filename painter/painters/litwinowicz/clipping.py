"""Edge clipping of Litwinowicz's strokes: :func:`clip_strokes`.

Litwinowicz (1997) grows each stroke's centre line from its centre in both
directions and stops it at an edge: the line stops where the Sobel magnitude
of the blurred image, sampled along the direction of growth, starts to
*fall*, i.e. once the line has reached the top of an edge's ridge, which it
would cross next.  Only ridges whose top is at least ``threshold`` count, so
that noise in flat areas does not cut strokes.

Along each half-line the magnitude is sampled (bilinearly) every ``step``
pixels.  When it falls after a top at or above ``threshold``, the ridge's
crest lies somewhere after the last sample *before* the top began (a top is a
run of equal samples, as the symmetric profile of a step edge between two
pixels gives), so the half-line ends at that sample, less a margin of half a pixel (the
crest of a sampled ridge may lie that far from a diagonal or curved edge):
the stroke stays on its own side of the edge.  A line that reaches its full length (or the canvas
border) on the flat top of an edge backs off the same way, since the crest
may lie behind it.  A centre that lies on a crest stays a dab.

All strokes are clipped at once in numba, in parallel; each stroke writes
only its own row, so the result does not depend on the thread count.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["clip_strokes", "CLIP_STEP"]

#: Distance between the magnitude samples along a stroke, in pixels.
CLIP_STEP = 0.5
# How much further a clipped line backs off, in pixels: the crest of a sampled
# ridge may lie up to about half a pixel from the edge itself (a diagonal or
# curved edge on the pixel grid).
_MARGIN = 0.5


@numba.njit(cache=True, nogil=True, inline="always")
def _bilinear(img, x, y):
    h, w = img.shape
    x = min(max(x, 0.0), w - 1.0)
    y = min(max(y, 0.0), h - 1.0)
    c0 = min(int(x), w - 2) if w > 1 else 0
    r0 = min(int(y), h - 2) if h > 1 else 0
    fx = x - c0 if w > 1 else 0.0
    fy = y - r0 if h > 1 else 0.0
    c1 = min(c0 + 1, w - 1)
    r1 = min(r0 + 1, h - 1)
    top = img[r0, c0] * (1.0 - fx) + img[r0, c1] * fx
    bottom = img[r1, c0] * (1.0 - fx) + img[r1, c1] * fx
    return top * (1.0 - fy) + bottom * fy


@numba.njit(cache=True, nogil=True)
def _grow(cx, cy, dx, dy, half, magnitude, threshold, clip, step):
    """How far the half-line from (cx, cy) along (dx, dy) grows, in pixels."""
    h, w = magnitude.shape
    n = int(np.ceil(half / step - 1e-9)) if half > 0 else 0
    prev = _bilinear(magnitude, cx, cy)
    top_start = 0          # first sample of the current run of equal samples
    reached = 0.0
    last = 0
    for k in range(1, n + 1):
        t = min(k * step, half)
        x = cx + t * dx
        y = cy + t * dy
        if x < 0.0 or y < 0.0 or x > w - 1.0 or y > h - 1.0:
            break
        m = _bilinear(magnitude, x, y)
        tol = 1e-6 + 1e-4 * prev
        if clip and m < prev - tol:
            if prev >= threshold:
                # Past the crest of an edge: back off to before its top.
                return max(0.0, (top_start - 1) * step - _MARGIN)
            top_start = k
        elif m > prev + tol:
            top_start = k
        reached = t
        prev = m
        last = k
    if clip and top_start < last and prev >= threshold:
        # The line ends on the flat top of an edge, whose crest may lie behind.
        return max(0.0, (top_start - 1) * step - _MARGIN)
    return reached


@numba.njit(cache=True, nogil=True, parallel=True)
def _clip_all(centres, directions, half, magnitude, threshold, clip, step, out):
    for i in numba.prange(centres.shape[0]):
        cx = np.float64(centres[i, 0])
        cy = np.float64(centres[i, 1])
        dx = np.float64(directions[i, 0])
        dy = np.float64(directions[i, 1])
        fwd = _grow(cx, cy, dx, dy, half[i], magnitude, threshold, clip, step)
        back = _grow(cx, cy, -dx, -dy, half[i], magnitude, threshold, clip, step)
        out[i, 0] = cx - back * dx
        out[i, 1] = cy - back * dy
        out[i, 2] = cx + fwd * dx
        out[i, 3] = cy + fwd * dy


def clip_strokes(centres, directions, half_lengths, magnitude, *, threshold, clip=True,
                 step=CLIP_STEP):
    """End points of straight strokes grown from their centres and clipped at edges.

    Parameters
    ----------
    centres : (N, 2) float32 ndarray
        Stroke centres ``(x, y)`` in pixels, inside the canvas.
    directions : (N, 2) float32 ndarray
        Unit directions ``(dx, dy)`` of the strokes.
    half_lengths : (N,) float32 ndarray
        Most growth on each side of the centre, in pixels (>= 0).
    magnitude : (H, W) float32 ndarray
        Sobel gradient magnitude of the blurred image.
    threshold : float
        Smallest crest magnitude that counts as an edge.
    clip : bool, optional
        False grows every stroke to its full length (only the canvas border
        stops it).
    step : float, optional
        Spacing of the magnitude samples along a stroke, in pixels.

    Returns
    -------
    (N, 2, 2) float32 ndarray
        ``[i, 0]`` and ``[i, 1]``: the two end points ``(x, y)`` of stroke ``i``
        (equal for a stroke that stayed a dab).
    """
    centres = np.ascontiguousarray(centres, np.float32).reshape(-1, 2)
    n = len(centres)
    directions = np.ascontiguousarray(directions, np.float32).reshape(-1, 2)
    half = np.ascontiguousarray(np.broadcast_to(np.asarray(half_lengths, np.float64), (n,)))
    magnitude = np.ascontiguousarray(magnitude, np.float32)
    if directions.shape != (n, 2) or magnitude.ndim != 2:
        raise ValueError(f"directions must have shape {(n, 2)} and magnitude be 2-D, got "
                         f"{directions.shape} and {magnitude.shape}")
    if not step > 0:
        raise ValueError(f"step must be positive, got {step!r}")
    out = np.empty((n, 4), np.float32)
    if n:
        _clip_all(centres, directions, half, magnitude, float(threshold), bool(clip),
                  float(step), out)
    return out.reshape(n, 2, 2)
