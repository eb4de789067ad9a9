"""Random brush strokes stamped and mixed, in one numba kernel (seed 004 §5).

Each stroke is a ``w`` x ``h`` mask built at random from its own seed
(``texture``), then rotated to its angle and stamped at its centre:

1. ``round(w h (0.1 N(0, 1) + density))`` dots at uniformly random pixels of
   the rectangle, and ``round(w h density / 2)`` more drawn from a normal
   distribution around the centre (standard deviations ``w / 4`` and
   ``h / 4``, clipped to the rectangle): more paint toward the middle;
2. the paint at a pixel is the number of dots on it and its four
   neighbours; the mask is where there is any;
3. minus ``max(1, round(w / 4))`` random vertical lines (one pixel wide,
   each from a random row in the first half to a random row at least half
   the stroke further down): the bristle grooves;
4. rotated: the mask's columns run along the stroke, which points along
   ``(sin t, -cos t)`` for angle ``t`` (0 is vertical), sampled at the
   nearest mask pixel of every canvas pixel;
5. shaded for thickness: the paint, divided by its maximum, is a height
   whose slope toward a light in the upper left brightens the colour by
   ``1 + shading * slope`` (and darkens it on the far side).

Mixing.  A canvas pixel keeps, per stroke kind (background, edge), the sum
and the count of the shaded colours stamped on it; a stroke only adds to a
pixel that has fewer than ``max_colours`` of its kind, so at most that many
colours are ever averaged in a pixel.  The painting shows the edge strokes'
mean where there is one (edge strokes overlay the background, and only they
are averaged among themselves), else the background strokes' mean, else the
hole-filling colour.  Strokes are stamped in the given order, one after the
other (the cap makes the order matter); each stroke draws from a SplitMix64
generator seeded by its ``texture``, so the same strokes give the same
bytes.  The canvas is cut into bands of rows stamped in parallel, each band
taking every stroke that reaches it in the same order (a stroke across two
bands builds its mask in both), so a pixel sees exactly the same strokes
whatever the number of bands; a stroke whose footprint in a band has only
pixels that hold all their colours already is skipped there before its mask
is built.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

__all__ = ["stamp_strokes", "compose"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
#: Light from the upper left: the unit (x, y) direction toward it.
_LIGHT = (-0.7071067811865476, -0.7071067811865476)


@njit(cache=True)
def _next(state):
    state[0] += _GOLDEN
    z = state[0]
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@njit(cache=True)
def _uniform(state):
    return (_next(state) >> _S11) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def _normal(state):
    u1 = _uniform(state)
    u2 = _uniform(state)
    return np.sqrt(-2.0 * np.log(1.0 - u1)) * np.cos(2.0 * np.pi * u2)


@njit(cache=True)
def _build_mask(w, h, density, state, dots, paint):
    """Fill ``paint[:h, :w]`` with the stroke's paint (0 off its mask)."""
    for r in range(h):
        for c in range(w):
            dots[r, c] = 0
    n = int(round(w * h * (_normal(state) * 0.1 + density)))
    for _ in range(max(n, 0)):
        r = min(int(_uniform(state) * h), h - 1)
        c = min(int(_uniform(state) * w), w - 1)
        dots[r, c] += 1
    n_centre = int(round(w * h * density * 0.5))
    for _ in range(n_centre):
        r = int(np.floor(h / 2.0 + _normal(state) * h / 4.0))
        c = int(np.floor(w / 2.0 + _normal(state) * w / 4.0))
        dots[min(max(r, 0), h - 1), min(max(c, 0), w - 1)] += 1
    peak = 0.0
    for r in range(h):
        for c in range(w):
            v = dots[r, c]
            if r > 0:
                v += dots[r - 1, c]
            if r < h - 1:
                v += dots[r + 1, c]
            if c > 0:
                v += dots[r, c - 1]
            if c < w - 1:
                v += dots[r, c + 1]
            paint[r, c] = v
            if v > peak:
                peak = v
    n_lines = max(1, int(round(w / 4.0)))
    for _ in range(n_lines):
        c = min(int(_uniform(state) * w), w - 1)
        r0 = int(_uniform(state) * h * 0.5)
        r1 = min(h, r0 + int(h * (0.5 + 0.5 * _uniform(state))) + 1)
        for r in range(r0, r1):
            paint[r, c] = 0.0
    if peak > 0:
        for r in range(h):
            for c in range(w):
                paint[r, c] /= peak


@njit(cache=True)
def _interval(p, q, lo, hi):
    """The ``t`` with ``lo <= p t + q <= hi``, as ``(t0, t1)`` (empty: t0 > t1)."""
    if abs(p) < 1e-12:
        if lo <= q <= hi:
            return -1e18, 1e18
        return 1.0, -1.0
    t0 = (lo - q) / p
    t1 = (hi - q) / p
    return (t0, t1) if t0 <= t1 else (t1, t0)


@njit(cache=True)
def _span(dy, ax, ay, h, bx, by, w):
    """The ``dx`` of a canvas row ``dy`` off the centre inside the rectangle
    ``|a| <= h / 2``, ``|b| <= w / 2`` (widened by a pixel by the caller)."""
    a0, a1 = _interval(ax, dy * ay, -h / 2.0, h / 2.0)
    b0, b1 = _interval(bx, dy * by, -w / 2.0, w / 2.0)
    lo = max(a0, b0)
    hi = min(a1, b1)
    if lo > hi:
        return 1.0, -1.0
    return lo, hi


def stamp_strokes(shape, cx, cy, angle, width, height, colour, density, kind, seed,
                  max_colours, shading, *, bands=None):
    """Stamp strokes in order; return the per-kind colour sums and counts.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the canvas.
    cx, cy : (N,) float64 ndarray
        Stroke centres, pixels (``x`` = column, ``y`` = row).
    angle : (N,) float64 ndarray
        Radians, clockwise from vertical.
    width, height : (N,) int64 ndarray
        Mask size across and along the stroke, >= 1.
    colour : (N, 3) float32 ndarray
    density : (N,) float64 ndarray
    kind : (N,) int64 ndarray
        0 background, 1 edge.
    seed : (N,) uint64 ndarray
    max_colours : int
    shading : float
    bands : int, optional
        The canvas is cut into this many bands of rows, balanced by the
        strokes' area, stamped in parallel (each band takes every stroke
        that reaches it, in order, so the result does not depend on the
        number of bands); default the number of numba threads.

    Returns
    -------
    sums : (2, H, W, 3) float32 ndarray
    counts : (2, H, W) uint8 ndarray
    """
    hh, ww = int(shape[0]), int(shape[1])
    if bands is None:
        bands = numba.get_num_threads()
    bands = max(1, min(int(bands), hh))
    reach = 0.5 * np.sqrt(width.astype(np.float64) ** 2 + height.astype(np.float64) ** 2) + 1
    top = np.clip(np.floor(cy - reach).astype(np.int64), 0, hh - 1)
    bottom = np.clip(np.ceil(cy + reach).astype(np.int64), 0, hh - 1)
    # Work per row: each stroke's mask area spread over the rows it spans.
    per_row = (width * height).astype(np.float64) / (bottom - top + 1)
    work = np.zeros(hh + 1)
    np.add.at(work, top, per_row)
    np.add.at(work, bottom + 1, -per_row)
    cumulative = np.cumsum(np.cumsum(work)[:hh] + 1e-9 * ww)
    edges = np.searchsorted(cumulative, cumulative[-1] * np.arange(1, bands) / bands)
    edges = np.unique(np.concatenate([[0], np.clip(edges, 1, hh - 1), [hh]])).astype(np.int64)
    return _stamp(hh, ww, edges, cx, cy, angle, width, height, colour, density, kind, seed,
                  max_colours, shading)


@njit(cache=True, nogil=True, parallel=True)
def _stamp(hh, ww, band_edges, cx, cy, angle, width, height, colour, density, kind, seed,
           max_colours, shading):
    sums = np.zeros((2, hh, ww, 3), np.float32)
    counts = np.zeros((2, hh, ww), np.uint8)
    n = len(cx)
    if n == 0:
        return sums, counts
    mh = max(1, height.max())
    mw = max(1, width.max())
    for band in prange(len(band_edges) - 1):
        _stamp_band(band_edges[band], band_edges[band + 1] - 1, ww, cx, cy, angle, width,
                    height, colour, density, kind, seed, max_colours, shading, mh, mw,
                    sums, counts)
    return sums, counts


@njit(cache=True, nogil=True)
def _stamp_band(band_top, band_bottom, ww, cx, cy, angle, width, height, colour, density,
                kind, seed, max_colours, shading, mh, mw, sums, counts):
    """Stamp every stroke, in order, on the rows ``band_top..band_bottom``."""
    dots = np.zeros((mh, mw), np.int32)
    paint = np.zeros((mh, mw), np.float64)
    state = np.zeros(1, np.uint64)
    spans = np.zeros((2 * (mh + mw) + 8, 2), np.int64)
    lx, ly = _LIGHT
    for i in range(len(cx)):
        w = width[i]
        h = height[i]
        g = kind[i]
        reach = 0.5 * np.sqrt(w * w + h * h) + 1.0
        y0 = max(band_top, int(np.floor(cy[i] - reach)))
        y1 = min(band_bottom, int(np.ceil(cy[i] + reach)))
        if y0 > y1:
            continue
        st = np.sin(angle[i])
        ct = np.cos(angle[i])
        ax, ay = st, -ct            # along the stroke: the mask's rows
        bx, by = ct, st             # across: its columns
        # Each canvas row's span of the rotated rectangle.
        for y in range(y0, y1 + 1):
            lo, hi = _span(y - cy[i], ax, ay, h, bx, by, w)
            spans[y - y0, 0] = max(0, int(np.floor(cx[i] + lo)) - 1)
            spans[y - y0, 1] = min(ww - 1, int(np.ceil(cx[i] + hi)) + 1)
        # A stroke landing only on pixels that have all their colours
        # would change nothing: skip it before building its mask.
        open_pixel = False
        for y in range(y0, y1 + 1):
            for x in range(spans[y - y0, 0], spans[y - y0, 1] + 1):
                if counts[g, y, x] < max_colours:
                    open_pixel = True
                    break
            if open_pixel:
                break
        if not open_pixel:
            continue
        state[0] = seed[i]
        _build_mask(w, h, density[i], state, dots, paint)
        r0, g0, b0 = colour[i, 0], colour[i, 1], colour[i, 2]
        for y in range(y0, y1 + 1):
            dy = y - cy[i]
            for x in range(spans[y - y0, 0], spans[y - y0, 1] + 1):
                if counts[g, y, x] >= max_colours:
                    continue
                dx = x - cx[i]
                r = int(np.floor(dx * ax + dy * ay + h / 2.0))
                if r < 0 or r >= h:
                    continue
                c = int(np.floor(dx * bx + dy * by + w / 2.0))
                if c < 0 or c >= w:
                    continue
                p = paint[r, c]
                if p <= 0.0:
                    continue
                # Slope of the paint height in canvas coordinates.
                pa = (paint[min(r + 1, h - 1), c] - paint[max(r - 1, 0), c]) * 0.5
                pb = (paint[r, min(c + 1, w - 1)] - paint[r, max(c - 1, 0)]) * 0.5
                gx = pa * ax + pb * bx
                gy = pa * ay + pb * by
                shade = 1.0 + shading * (-gx * lx - gy * ly)
                sums[g, y, x, 0] += r0 * shade
                sums[g, y, x, 1] += g0 * shade
                sums[g, y, x, 2] += b0 * shade
                counts[g, y, x] += 1


def compose(sums, counts, fill):
    """The painting: edge mean, else background mean, else ``fill``.

    Parameters
    ----------
    sums : (2, H, W, 3) float32 ndarray
    counts : (2, H, W) uint8 ndarray
    fill : (H, W, 3) float32 ndarray
        The hole-filling colours.

    Returns
    -------
    (H, W, 3) float32 ndarray in [0, 1]
    """
    out = fill.astype(np.float32, copy=True)
    for g in (0, 1):
        hit = counts[g] > 0
        out[hit] = sums[g][hit] / counts[g][hit][:, None]
    return np.clip(out, 0.0, 1.0)
