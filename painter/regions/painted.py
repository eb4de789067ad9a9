"""Per-pixel maps painted by hand: a detail weight image, a stipple density.

Some painters take an ``(H, W)`` map in [0, 1] as an option: the relaxation
painter's ``weights`` (w_app, how much detail each pixel asks for) and the
stippling painter's ``density`` (what the dots crowd toward).  The studio lets
a user paint one with a soft round brush over the photo; the strokes travel as
small JSON, in the photo's own pixels, and are rasterised here at the size the
painting is painted at::

    {"base": 1.0,
     "strokes": [{"points": [[x, y], ...], "radius": 12, "value": 0.0}, ...]}

Every pixel starts at ``base``; the strokes are painted in order, later ones
on top, each blending its ``value`` in by its coverage: 1 within
``radius - f/2`` of its centre line, 0 beyond ``radius + f/2`` and a smooth
step between, with the soft edge ``f = max(1, radius / 2)`` working pixels
wide (so ``radius`` is where a stroke covers half).  A stroke's coverage is
the largest over its segments, so a stroke does not darken where it crosses
itself.

>>> import numpy as np
>>> m = paint_weight_map((20, 30), [{"points": [[5, 5], [25, 5]], "radius": 3,
...                                  "value": 0.0}], base=1.0)
>>> float(m[5, 15]), float(m[15, 15])
(0.0, 1.0)
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numba
import numpy as np

from ..errors import PainterError
from ..imageio import check_shape

__all__ = ["paint_weight_map", "check_painted_strokes", "PaintedMapError", "STROKE_KEYS"]

#: The keys of one painted stroke.
STROKE_KEYS = ("points", "radius", "value")


class PaintedMapError(PainterError, ValueError):
    """A painted map that cannot be drawn.

    Attributes
    ----------
    field : str
        The offending part, relative to the map (``"base"``,
        ``"strokes[2].value"``).
    """

    def __init__(self, message, *, field):
        super().__init__(message)
        self.field = field


def _unit(value, field):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or \
            not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise PaintedMapError(f"{field} must be a number in [0, 1], got {value!r}", field=field)
    return float(value)


def check_painted_strokes(strokes, shape, *, base=1.0):
    """Validate painted strokes on an image of ``shape``.

    Parameters
    ----------
    strokes : sequence of dict
        ``{"points": [[x, y], ...], "radius": r, "value": v}``: at least one
        point, each inside the image (x in [-0.5, W - 0.5], y likewise), a
        radius in (0, max(H, W)] image pixels and a value in [0, 1].
    shape : (int, int)
        ``(H, W)`` of the image the points are in.
    base : float, optional
        The value of unpainted pixels, in [0, 1].

    Returns
    -------
    list of (ndarray, float, float)
        Per stroke its ``(N, 2)`` float64 points, radius and value.

    Raises
    ------
    PaintedMapError
        Naming the stroke and key (``strokes[3].value``).
    """
    height, width = check_shape(shape)
    _unit(base, "base")
    if isinstance(strokes, (str, bytes, Mapping)) or not hasattr(strokes, "__iter__"):
        raise PaintedMapError(f"strokes must be a list of stroke objects, got "
                              f"{type(strokes).__name__}", field="strokes")
    out = []
    for i, item in enumerate(strokes):
        where = f"strokes[{i}]"
        if not isinstance(item, Mapping):
            raise PaintedMapError(f"{where} must be an object, got {type(item).__name__}",
                                  field=where)
        unknown = sorted(set(item) - set(STROKE_KEYS), key=str)
        if unknown:
            raise PaintedMapError(f"{where}.{unknown[0]}: unknown key (a stroke has "
                                  f"{', '.join(STROKE_KEYS)})", field=f"{where}.{unknown[0]}")
        for key in STROKE_KEYS:
            if key not in item:
                raise PaintedMapError(f"{where}.{key} is required", field=f"{where}.{key}")
        try:
            points = np.asarray(item["points"], dtype=np.float64)
        except (TypeError, ValueError):
            points = np.zeros((0, 3))
        if points.ndim != 2 or points.shape[1:] != (2,) or len(points) == 0:
            raise PaintedMapError(f"{where}.points must be a non-empty list of [x, y] numbers",
                                  field=f"{where}.points")
        inside = (np.isfinite(points).all(axis=1)
                  & (points[:, 0] >= -0.5) & (points[:, 0] <= width - 0.5)
                  & (points[:, 1] >= -0.5) & (points[:, 1] <= height - 0.5))
        if not inside.all():
            j = int(np.flatnonzero(~inside)[0])
            raise PaintedMapError(f"{where}.points[{j}] {item['points'][j]!r} lies outside the "
                                  f"{width}x{height} image", field=f"{where}.points")
        radius = item["radius"]
        if isinstance(radius, bool) or not isinstance(radius, numbers.Real) or \
                not math.isfinite(radius) or not 0 < radius <= max(height, width):
            raise PaintedMapError(f"{where}.radius must be a number in (0, {max(height, width)}] "
                                  f"(image pixels), got {radius!r}", field=f"{where}.radius")
        out.append((points, float(radius), _unit(item["value"], f"{where}.value")))
    return out


def paint_weight_map(shape, strokes, *, base=1.0, source_shape=None):
    """Rasterise painted strokes into an ``(H, W)`` map in [0, 1].

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the map: the size the painting is painted at.
    strokes : sequence of dict
        See the module docstring and :func:`check_painted_strokes`; in the
        pixels of an image of ``source_shape``.
    base : float or (H, W) array_like of float, optional, keyword-only
        Value of the pixels no stroke covers, in [0, 1]: one number, or a map
        at ``shape`` (e.g. an uploaded grey image, resized) that the strokes
        are painted over.  Not modified.
    source_shape : (int, int), optional, keyword-only
        ``(H, W)`` of the image the strokes were painted on (default
        ``shape``).  Points map pixel centres as the resize does
        (``x' = (x + 0.5) W'/W - 0.5``); radii scale by the geometric mean of
        the two factors.

    Returns
    -------
    (H, W) float32 ndarray
        In [0, 1]: ``base`` where nothing is painted, a stroke's ``value``
        where it covers fully, blended across its soft edge.

    Raises
    ------
    PaintedMapError
        For a stroke or base that is not valid, naming it.
    """
    height, width = check_shape(shape)
    src_h, src_w = check_shape(source_shape if source_shape is not None else shape)
    if np.ndim(base) == 0:
        checked = check_painted_strokes(strokes, (src_h, src_w), base=base)
        out = np.full((height, width), float(base), dtype=np.float64)
    else:
        checked = check_painted_strokes(strokes, (src_h, src_w))
        out = _base_map(base, (height, width))
    fx, fy = width / src_w, height / src_h
    scale = math.sqrt(fx * fy)
    cover = np.zeros((height, width), dtype=np.float64)
    for points, radius, value in checked:
        pts = np.empty_like(points)
        pts[:, 0] = (points[:, 0] + 0.5) * fx - 0.5
        pts[:, 1] = (points[:, 1] + 0.5) * fy - 0.5
        r = radius * scale
        _paint_stroke(out, cover, pts, r, max(1.0, 0.5 * r), value)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def _base_map(base, shape):
    """A base map as float64 (a copy), or a PaintedMapError naming ``base``."""
    try:
        arr = np.array(base, dtype=np.float64)
    except (TypeError, ValueError):
        raise PaintedMapError("base must be a number or an array of numbers in [0, 1]",
                              field="base") from None
    if arr.shape != shape:
        raise PaintedMapError(f"base must be a number or a map of shape {shape}, got shape "
                              f"{arr.shape}", field="base")
    if not np.isfinite(arr).all() or arr.min() < 0 or arr.max() > 1:
        raise PaintedMapError("base must lie in [0, 1] everywhere", field="base")
    return arr


@numba.njit(cache=True, nogil=True)
def _paint_stroke(out, cover, points, radius, feather, value):
    """Blend ``value`` into ``out`` by one stroke's soft coverage (``cover`` is scratch,
    zero on entry and on return)."""
    height, width = out.shape
    n = points.shape[0]
    reach = radius + 0.5 * feather
    x0 = max(int(math.floor(points[:, 0].min() - reach)), 0)
    x1 = min(int(math.ceil(points[:, 0].max() + reach)), width - 1)
    y0 = max(int(math.floor(points[:, 1].min() - reach)), 0)
    y1 = min(int(math.ceil(points[:, 1].max() + reach)), height - 1)
    if x0 > x1 or y0 > y1:
        return
    for s in range(max(n - 1, 1)):
        ax, ay = points[s, 0], points[s, 1]
        bx, by = (points[s + 1, 0], points[s + 1, 1]) if n > 1 else (ax, ay)
        sx0 = max(int(math.floor(min(ax, bx) - reach)), x0)
        sx1 = min(int(math.ceil(max(ax, bx) + reach)), x1)
        sy0 = max(int(math.floor(min(ay, by) - reach)), y0)
        sy1 = min(int(math.ceil(max(ay, by) + reach)), y1)
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        for y in range(sy0, sy1 + 1):
            for x in range(sx0, sx1 + 1):
                px, py = x - ax, y - ay
                t = 0.0
                if length2 > 0.0:
                    t = min(max((px * dx + py * dy) / length2, 0.0), 1.0)
                ex, ey = px - t * dx, py - t * dy
                d = math.sqrt(ex * ex + ey * ey)
                c = min(max((reach - d) / feather, 0.0), 1.0)
                c = c * c * (3.0 - 2.0 * c)          # smoothstep
                if c > cover[y, x]:
                    cover[y, x] = c
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            c = cover[y, x]
            if c > 0.0:
                out[y, x] += c * (value - out[y, x])
                cover[y, x] = 0.0
