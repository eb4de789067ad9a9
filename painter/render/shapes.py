"""Drawing a :class:`~painter.strokes.shapeset.ShapeSet`: raster and SVG.

:func:`render_shapes` fills every circle and polygon, in drawing order, over
the set's background colour, anti-aliased: a pixel's coverage is
``clip(0.5 + s, 0, 1)`` with ``s`` the signed distance from the pixel centre
to the shape's outline (positive inside; for a polygon the distance to its
nearest edge, inside by the even-odd rule), and a circle of radius below one
pixel lays down exactly its area ``pi r^2`` of ink, spread by the same
profile.  The fill is composited with ``alpha * coverage`` over what is
there.  One numba kernel draws every shape; the work is the shapes' bounding
boxes, never the whole canvas per shape.

:func:`shapes_to_svg` writes the same marks as SVG 1.1: the background as a
``<rect>``, then one ``<circle>`` or ``<polygon>`` per shape in drawing order,
in a group translated by half a pixel (pixel ``[row, col]`` has its centre at
``x = col, y = row`` and covers ``[col, col + 1]`` in SVG), coordinates with
2 decimals, colours as ``#rrggbb``, ``fill-opacity`` only where it is below 1.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..strokes.shapeset import CIRCLE, ShapeSet
from .svg import _clean, _hex_colours

__all__ = ["render_shapes", "shapes_to_svg", "shape_coverage"]


@numba.njit(cache=True, nogil=True)
def _polygon_distance(px, py, xs, ys):
    """Signed distance from (px, py) to the polygon (positive inside, even-odd)."""
    n = len(xs)
    best = 1e30
    inside = False
    j = n - 1
    for i in range(n):
        x0, y0, x1, y1 = xs[j], ys[j], xs[i], ys[i]
        if (y1 > py) != (y0 > py):
            if px < (x0 - x1) * (py - y1) / (y0 - y1) + x1:
                inside = not inside
        dx, dy = x1 - x0, y1 - y0
        length2 = dx * dx + dy * dy
        t = 0.0
        if length2 > 0:
            t = min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / length2))
        ex, ey = x0 + t * dx - px, y0 + t * dy - py
        d = ex * ex + ey * ey
        if d < best:
            best = d
        j = i
    d = math.sqrt(best)
    return d if inside else -d


@numba.njit(cache=True, nogil=True)
def _bbox(points, start, stop, pad, h, w):
    x0, x1 = points[start, 0], points[start, 0]
    y0, y1 = points[start, 1], points[start, 1]
    for k in range(start + 1, stop):
        x0 = min(x0, points[k, 0])
        x1 = max(x1, points[k, 0])
        y0 = min(y0, points[k, 1])
        y1 = max(y1, points[k, 1])
    c0 = max(0, int(math.floor(x0 - pad)))
    c1 = min(w - 1, int(math.ceil(x1 + pad)))
    r0 = max(0, int(math.floor(y0 - pad)))
    r1 = min(h - 1, int(math.ceil(y1 + pad)))
    return r0, r1, c0, c1


@numba.njit(cache=True, nogil=True)
def _coverage(kind, points, start, stop, radius, r, c):
    """Coverage in [0, 1] of pixel (r, c) by one shape (circles: before the
    small-circle area correction)."""
    if kind == 0:
        d = math.hypot(c - points[start, 0], r - points[start, 1])
        s = radius - d
    else:
        s = _polygon_distance(float(c), float(r), points[start:stop, 0], points[start:stop, 1])
    return min(1.0, max(0.0, 0.5 + s))


@numba.njit(cache=True, nogil=True)
def _render(canvas, kind, points, offsets, radius, fill):
    h, w = canvas.shape[:2]
    for i in range(len(kind)):
        start, stop = offsets[i], offsets[i + 1]
        alpha = fill[i, 3]
        if alpha <= 0:
            continue
        pad = radius[i] + 1.0 if kind[i] == 0 else 1.0
        r0, r1, c0, c1 = _bbox(points, start, stop, pad, h, w)
        scale = 1.0
        if kind[i] == 0 and radius[i] < 1.0:
            total = 0.0
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    total += _coverage(0, points, start, stop, radius[i], r, c)
            if total > 0:
                scale = min(1.0, math.pi * radius[i] * radius[i] / total)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                cov = _coverage(kind[i], points, start, stop, radius[i], r, c)
                if cov <= 0:
                    continue
                a = alpha * cov * scale
                for ch in range(3):
                    canvas[r, c, ch] = canvas[r, c, ch] * (1.0 - a) + fill[i, ch] * a


@numba.njit(cache=True, nogil=True)
def _coverage_map(h, w, kind, points, offsets, radius):
    """Per pixel, the index of the shape covering its centre last (-1: none)."""
    out = np.full((h, w), -1, np.int32)
    for i in range(len(kind)):
        start, stop = offsets[i], offsets[i + 1]
        pad = radius[i] + 1.0 if kind[i] == 0 else 1.0
        r0, r1, c0, c1 = _bbox(points, start, stop, pad, h, w)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                if _coverage(kind[i], points, start, stop, radius[i], r, c) > 0.5:
                    out[r, c] = i
    return out


def render_shapes(shapes, *, canvas=None):
    """Rasterise a shape set, anti-aliased, in drawing order.

    Parameters
    ----------
    shapes : ShapeSet
    canvas : (H, W, 3) float32 ndarray, optional
        What to draw on (not modified); default the set's background colour.
        ``H, W`` must be ``shapes.height, shapes.width``.

    Returns
    -------
    (H, W, 3) float32 ndarray
        RGB in [0, 1].
    """
    if not isinstance(shapes, ShapeSet):
        raise TypeError(f"shapes must be a ShapeSet, got {type(shapes).__name__}")
    h, w = shapes.height, shapes.width
    if canvas is None:
        out = np.empty((h, w, 3), np.float32)
        out[:] = np.asarray(shapes.background, np.float32)
    else:
        if canvas.shape != (h, w, 3):
            raise ValueError(f"canvas must have shape {(h, w, 3)}, got {canvas.shape}")
        out = np.array(canvas, dtype=np.float32)
    _render(out, shapes.kind, shapes.points, shapes.offsets, shapes.radius, shapes.fill)
    return out


def shape_coverage(shapes):
    """Which shape covers each pixel centre (the last drawn one), or -1.

    A pixel counts as covered when more than half of it is (the coverage of
    :func:`render_shapes` above 0.5).

    Returns
    -------
    (H, W) int32 ndarray
    """
    return _coverage_map(shapes.height, shapes.width, shapes.kind, shapes.points,
                         shapes.offsets, shapes.radius)


def shapes_to_svg(shapes):
    """Write a shape set as an SVG 1.1 document.

    Parameters
    ----------
    shapes : ShapeSet

    Returns
    -------
    str
        ``width``, ``height`` and ``viewBox="0 0 W H"`` of the canvas, a
        background ``<rect>``, then one ``<circle>`` (``cx``, ``cy``, ``r``)
        or ``<polygon>`` (``points``) per shape, each with its ``fill``.
    """
    if not isinstance(shapes, ShapeSet):
        raise TypeError(f"shapes must be a ShapeSet, got {type(shapes).__name__}")
    w, h = shapes.width, shapes.height
    bg = _hex_colours(np.asarray(shapes.background, np.float64)[None])[0]
    head = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" '
            f'viewBox="0 0 {w} {h}">\n'
            f'<rect x="0" y="0" width="{w}" height="{h}" fill="#{bg}"/>\n'
            f'<g transform="translate(0.5 0.5)">\n')
    foot = "</g>\n</svg>\n"
    n = len(shapes)
    if n == 0:
        return head + foot
    circle = shapes.kind == CIRCLE
    counts = shapes.counts
    # Numbers per shape: cx, cy, r for a circle; x, y per vertex for a polygon.
    nnum = np.where(circle, 3, 2 * counts)
    num_off = np.zeros(n + 1, np.int64)
    np.cumsum(nnum, out=num_off[1:])
    nums = np.empty(num_off[-1], np.float64)
    xy = shapes.points.astype(np.float64)
    point_shape = np.repeat(np.arange(n), counts)
    local = np.arange(len(xy)) - shapes.offsets[:-1][point_shape]
    pos = num_off[:-1][point_shape] + 2 * local
    nums[pos] = xy[:, 0]
    nums[pos + 1] = xy[:, 1]
    nums[num_off[:-1][circle] + 2] = shapes.radius[circle].astype(np.float64)
    nums = _clean(nums, 2)
    alpha = _clean(np.clip(shapes.fill[:, 3].astype(np.float64), 0, 1), 3)
    opacity = np.where(alpha < 1, np.char.mod(' fill-opacity="%.3f"', alpha), "").astype(object)
    # One printf template per shape (it depends only on the kind and the
    # vertex count), filled by a single %-formatting of all values.
    key = np.where(circle, 0, counts)
    keys, inverse = np.unique(key, return_inverse=True)
    templates = np.array(
        ['<circle cx="%.2f" cy="%.2f" r="%.2f" fill="#%s"%s/>\n' if k == 0 else
         '<polygon points="' + " ".join(["%.2f,%.2f"] * int(k)) + '" fill="#%s"%s/>\n'
         for k in keys.tolist()], dtype=object)[inverse.ravel()]
    per = nnum + 2
    val_off = np.zeros(n + 1, np.int64)
    np.cumsum(per, out=val_off[1:])
    values = np.empty(val_off[-1], dtype=object)
    num_shape = np.repeat(np.arange(n), nnum)
    values[np.arange(num_off[-1]) + (val_off[:-1] - num_off[:-1])[num_shape]] = nums
    tail = val_off[1:] - 2
    values[tail] = _hex_colours(shapes.fill[:, :3].astype(np.float64))
    values[tail + 1] = opacity
    body = "".join(templates.tolist()) % tuple(values.tolist())
    return head + body + foot
