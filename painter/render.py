"""Rasterise brush strokes onto a canvas and its height field.

This is Kagaya's explicit renderer (thesis §5.4, after Hertzmann's "Paint by
relaxation" and "Fast paint texture", NPAR 2002): every stroke is its spline
(:mod:`painter.spline`) thickened to the brush width and textured with an
opacity map, drawn in order with "over" compositing; the same strokes with a
height texture give the height field that :mod:`painter.lighting` shades
(§5.5).  Instead of tessellating triangle strips, the strip is rasterised
directly from the signed distance to the stroke's centre line, which gives the
same picture (strip coordinates ``u`` along and ``v`` across the stroke) with
exact anti-aliasing and round caps.

Conventions
-----------
* Pixel ``[row, col]`` has its centre at ``x = col, y = row``.
* Stroke ``i`` is drawn before stroke ``i + 1`` (the :class:`StrokeSet`'s
  order); every pixel is composited at most once per stroke, so a stroke that
  crosses itself does not darken where it overlaps.
* Strip coordinates: ``u`` is the arc length along the centre line in pixels
  (extended past the end points inside the round caps), ``s`` the signed
  across-stroke offset in pixels and ``v = s / radius`` in ``[-1, 1]``.

Per pixel covered by stroke ``i`` (radius ``r``, colour ``c``, opacity
``alpha``)::

    coverage = clip(r + 0.5 - d, 0, 1)            d = distance to centre line
    a        = alpha * coverage * opacity_map(u, v)
    canvas   = (1 - a) * canvas + a * c
    height   = (1 - a) * height + a * (stroke_height * sqrt(1 - (d/r)^2)
                                       + brush_height * texture(u, v))

``texture`` is hashed value noise seeded by ``strokes.texture[i]``: streaks
running along the stroke (frequency across the stroke, slow variation along
it), with a spacing of ``texture_scale * (1 + r / 4)`` pixels.  The opacity map
is ``(1 - bristle * (1 - texture)) * (1 - bristle * (1 - tips))`` where
``tips`` fades each bristle out at a slightly different place inside the round
caps; ``bristle = 0`` gives a uniform, opaque body.

Everything is deterministic and independent of the number of threads: the
canvas is cut into interleaved bands of rows, each band draws every stroke in
order but only into its own rows.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from .spline import sample_strokes

__all__ = ["render_strokes"]

_BAND_ROWS = 8          # rows per band of the parallel row interleaving
_NOISE_ALONG = 8.0      # along-stroke texture period, in bristle spacings


# ----------------------------------------------------------------- noise
@numba.njit(cache=True, inline="always")
def _mix64(h):
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xFF51AFD7ED558CCD)
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xC4CEB9FE1A85EC53)
    h ^= h >> np.uint64(33)
    return h


@numba.njit(cache=True, inline="always")
def _lattice(seed, i, j):
    """Hash of lattice point (i, j) under ``seed``: a float in [0, 1)."""
    h = (seed * np.uint64(0x9E3779B97F4A7C15)
         + np.uint64(i & 0xFFFFFFFF) * np.uint64(0xD6E8FEB86659FD93)
         + np.uint64(j & 0xFFFFFFFF) * np.uint64(0xA0761D6478BD642F))
    return np.float32(_mix64(h) >> np.uint64(40)) * np.float32(1.0 / 16777216.0)


# ------------------------------------------------------------ textures
# Per-stroke shading constants, packed so the pixel loops take few arguments.
_P_RADIUS, _P_ALPHA, _P_R, _P_G, _P_B, _P_BRISTLE, _P_BRUSH_H, _P_STROKE_H, \
    _P_INV_PERIOD, _P_INV_ALONG, _P_PHASE_Q, _P_PHASE_U, _P_LENGTH, _P_FADE, \
    _P_INV_RADIUS, _P_DAB, _P_TEXTURED = range(17)
_N_PAR = 17


@numba.njit(cache=True)
def _fill_table(tab, seed, q0, nq, w0, nw):
    """Lattice values of a stroke's noise on cells [q0, q0+nq) x [w0, w0+nw)."""
    for j in range(nw):
        for i in range(nq):
            tab[j * nq + i] = _lattice(seed, q0 + i, w0 + j)


@numba.njit(cache=True, inline="always")
def _smooth(t):
    return t * t * (np.float32(3.0) - np.float32(2.0) * t)


@numba.njit(cache=True, inline="always")
def _cell(x, c0, n):
    """Lattice cell of x in a table of n cells from c0, and the offset in it."""
    f = np.floor(x)
    i = np.int64(f) - c0
    t = x - f
    if i < 0:
        return 0, np.float32(0.0)
    if i > n - 2:
        return n - 2, np.float32(1.0)
    return i, t


@numba.njit(cache=True, inline="always")
def _cells(lo, hi):
    """First lattice cell and cell count (>= 2) covering [lo, hi] with margin."""
    c0 = np.int64(np.floor(lo)) - 1
    return c0, np.int64(np.floor(hi)) - c0 + 3


@numba.njit(cache=True, inline="always")
def _shade(canvas, height, y, x, d, s, u, par, ipar, tab, tab2, tabj):
    """Composite the current stroke over pixel (y, x).

    ``d`` is the distance to the centre line, ``s`` the signed offset across
    and ``u`` the arc length along the stroke, all in pixels.
    """
    one = np.float32(1.0)
    zero = np.float32(0.0)
    rf = par[_P_RADIUS]
    cov = rf + np.float32(0.5) - d
    if cov <= zero:
        return
    if cov > one:
        cov = one
    a = par[_P_ALPHA] * cov
    tex = one
    if par[_P_TEXTURED] > zero:
        q = s * par[_P_INV_PERIOD] + par[_P_PHASE_Q]
        w = u * par[_P_INV_ALONG] + par[_P_PHASE_U]
        iq, tq = _cell(q, ipar[0], ipar[1])
        iw, tw = _cell(w, ipar[2], ipar[3])
        sq = _smooth(tq)
        sw = _smooth(tw)
        nq = ipar[1]
        k = iw * nq + iq
        lo = tab[k] + (tab[k + 1] - tab[k]) * sq
        hi = tab[k + nq] + (tab[k + nq + 1] - tab[k + nq]) * sq
        coarse = lo + (hi - lo) * sw
        # A finer octave across the stroke only: thin bristle lines.
        i2, t2 = _cell(np.float32(2.0) * q, ipar[4], ipar[5])
        fine = tab2[i2] + (tab2[i2 + 1] - tab2[i2]) * _smooth(t2)
        # Contrast: bristle ridges with darker gaps between them.
        tex = np.float32(1.6) * (np.float32(0.65) * coarse + np.float32(0.35) * fine) \
            - np.float32(0.3)
        if tex < zero:
            tex = zero
        elif tex > one:
            tex = one
        b = par[_P_BRISTLE]
        if b > zero:
            # Each bristle ends at its own place inside the round caps.
            jit = tabj[iq] + (tabj[iq + 1] - tabj[iq]) * sq
            if par[_P_DAB] > zero:
                end = np.float32(0.45) * rf - d
            else:
                end = min(u, par[_P_LENGTH] - u)
            tip = (end + rf * (np.float32(0.9) - np.float32(0.6) * jit)) * par[_P_FADE]
            if tip < zero:
                tip = zero
            elif tip > one:
                tip = one
            a *= (one - b * (one - tex)) * (one - b * (one - tip))
    if a <= zero:
        return
    ia = one - a
    canvas[y, x, 0] = ia * canvas[y, x, 0] + a * par[_P_R]
    canvas[y, x, 1] = ia * canvas[y, x, 1] + a * par[_P_G]
    canvas[y, x, 2] = ia * canvas[y, x, 2] + a * par[_P_B]
    vv = d * par[_P_INV_RADIUS]
    body = zero
    if vv < one:
        body = np.sqrt(one - vv * vv)
    height[y, x] = ia * height[y, x] + a * (par[_P_STROKE_H] * body + par[_P_BRUSH_H] * tex)


# ------------------------------------------------------------ geometry
@numba.njit(cache=True, inline="always")
def _edge_span(xa, ya, xb, yb, y, lo, hi):
    """Widen [lo, hi] by where edge a-b crosses row y."""
    if ya == yb:
        if y == ya:
            lo = min(lo, xa, xb)
            hi = max(hi, xa, xb)
        return lo, hi
    if (y - ya) * (y - yb) <= 0.0:
        x = xa + (y - ya) * (xb - xa) / (yb - ya)
        lo = min(lo, x)
        hi = max(hi, x)
    return lo, hi


@numba.njit(cache=True)
def _raster_quad(ax, ay, bx, by, dx, dy, ln, nax, nay, nbx, nby, ua, item, n_items, stroke,
                 stamp, canvas, height, par, ipar, tab, tab2, tabj):
    """One piece of the triangle strip: the quad between the joint lines at a and b.

    ``(dx, dy)`` is the unit direction a -> b and ``na``, ``nb`` the strip's
    half-width vectors at a and b (along the joints' bisectors).  A pixel gets
    its distance to the chord (so joins are round), its signed offset across
    and its arc length along the stroke.
    """
    h, w = stamp.shape
    wh = np.float64(par[_P_RADIUS]) + 0.5
    x0 = ax + nax
    y0 = ay + nay
    x1 = bx + nbx
    y1 = by + nby
    x2 = bx - nbx
    y2 = by - nby
    x3 = ax - nax
    y3 = ay - nay
    y_lo = max(0, int(np.ceil(min(min(y0, y1), min(y2, y3)))))
    y_hi = min(h - 1, int(np.floor(max(max(y0, y1), max(y2, y3)))))
    if y_lo > y_hi:
        return
    b0 = y_lo // _BAND_ROWS
    b1 = y_hi // _BAND_ROWS
    wh2 = wh * wh
    for band in range(b0 + (item - b0) % n_items, b1 + 1, n_items):
        for y in range(max(y_lo, band * _BAND_ROWS),
                       min(y_hi, band * _BAND_ROWS + _BAND_ROWS - 1) + 1):
            fy = np.float64(y)
            lo = 1e30
            hi = -1e30
            lo, hi = _edge_span(x0, y0, x1, y1, fy, lo, hi)
            lo, hi = _edge_span(x1, y1, x2, y2, fy, lo, hi)
            lo, hi = _edge_span(x2, y2, x3, y3, fy, lo, hi)
            lo, hi = _edge_span(x3, y3, x0, y0, fy, lo, hi)
            if lo > hi:
                continue
            xs = max(0, int(np.ceil(lo - 1e-4)))
            xe = min(w - 1, int(np.floor(hi + 1e-4)))
            py = fy - ay
            qy = fy - by
            for x in range(xs, xe + 1):
                if stamp[y, x] == stroke:
                    continue
                px = x - ax
                t = px * dx + py * dy
                cr = dx * py - dy * px
                if t < 0.0:
                    d2 = px * px + py * py
                    if d2 > wh2:
                        continue
                    d = np.sqrt(d2)
                    s = d if cr >= 0.0 else -d
                elif t > ln:
                    qx = x - bx
                    d2 = qx * qx + qy * qy
                    if d2 > wh2:
                        continue
                    d = np.sqrt(d2)
                    s = d if cr >= 0.0 else -d
                else:
                    d = abs(cr)
                    if d > wh:
                        continue
                    s = cr
                stamp[y, x] = stroke
                _shade(canvas, height, y, x, np.float32(d), np.float32(s), np.float32(ua + t),
                       par, ipar, tab, tab2, tabj)


@numba.njit(cache=True)
def _raster_disc(cx, cy, dx, dy, u0, item, n_items, stroke, stamp, canvas, height, par, ipar,
                 tab, tab2, tabj):
    """The disc of radius ``r + 0.5`` at (cx, cy): a dab or a stroke's round cap.

    ``(dx, dy)`` is the texture's "along" axis; ``u = u0 + along offset``.
    """
    h, w = stamp.shape
    wh = np.float64(par[_P_RADIUS]) + 0.5
    y_lo = max(0, int(np.ceil(cy - wh)))
    y_hi = min(h - 1, int(np.floor(cy + wh)))
    if y_lo > y_hi:
        return
    b0 = y_lo // _BAND_ROWS
    b1 = y_hi // _BAND_ROWS
    wh2 = wh * wh
    for band in range(b0 + (item - b0) % n_items, b1 + 1, n_items):
        for y in range(max(y_lo, band * _BAND_ROWS),
                       min(y_hi, band * _BAND_ROWS + _BAND_ROWS - 1) + 1):
            py = y - cy
            if py * py > wh2:
                continue
            e = np.sqrt(wh2 - py * py)
            xs = max(0, int(np.ceil(cx - e)))
            xe = min(w - 1, int(np.floor(cx + e)))
            for x in range(xs, xe + 1):
                if stamp[y, x] == stroke:
                    continue
                px = x - cx
                d2 = px * px + py * py
                if d2 > wh2:
                    continue
                stamp[y, x] = stroke
                _shade(canvas, height, y, x, np.float32(np.sqrt(d2)),
                       np.float32(dx * py - dy * px), np.float32(u0 + px * dx + py * dy),
                       par, ipar, tab, tab2, tabj)


@numba.njit(cache=True)
def _raster_stroke(samples, arclen, s0, s1, item, n_items, stroke, stamp, dirs, canvas, height,
                   par, ipar, tab, tab2, tabj):
    """Draw one stroke of two or more samples: its strip, then its round caps."""
    m = s1 - s0
    wh = np.float64(par[_P_RADIUS]) + 0.5
    # Unit directions of the chords; degenerate chords borrow a neighbour's.
    valid = -1
    for k in range(m - 1):
        dx = np.float64(samples[s0 + k + 1, 0]) - samples[s0 + k, 0]
        dy = np.float64(samples[s0 + k + 1, 1]) - samples[s0 + k, 1]
        ln = np.sqrt(dx * dx + dy * dy)
        dirs[k, 2] = ln
        if ln > 1e-6:
            dirs[k, 0] = dx / ln
            dirs[k, 1] = dy / ln
            if valid < 0:
                valid = k
        elif valid >= 0:
            dirs[k, 0] = dirs[k - 1, 0]
            dirs[k, 1] = dirs[k - 1, 1]
    for k in range(valid):
        dirs[k, 0] = dirs[valid, 0]
        dirs[k, 1] = dirs[valid, 1]
    # Half-width vector at the first sample: perpendicular to the first chord.
    nax = -dirs[0, 1] * wh
    nay = dirs[0, 0] * wh
    for k in range(m - 1):
        dx = dirs[k, 0]
        dy = dirs[k, 1]
        if k + 1 < m - 1:
            # Joint: along the bisector, mitred so the strip keeps its width.
            sx = dx + dirs[k + 1, 0]
            sy = dy + dirs[k + 1, 1]
            sl = np.sqrt(sx * sx + sy * sy)
            if sl < 1e-6:
                sx = dx
                sy = dy
                sl = 1.0
            sx /= sl
            sy /= sl
            scale = wh / max(sx * dx + sy * dy, 0.5)
            nbx = -sy * scale
            nby = sx * scale
        else:
            nbx = -dy * wh
            nby = dx * wh
        if dirs[k, 2] > 1e-6:
            _raster_quad(np.float64(samples[s0 + k, 0]), np.float64(samples[s0 + k, 1]),
                         np.float64(samples[s0 + k + 1, 0]), np.float64(samples[s0 + k + 1, 1]),
                         dx, dy, dirs[k, 2], nax, nay, nbx, nby, np.float64(arclen[s0 + k]),
                         item, n_items, stroke, stamp, canvas, height, par, ipar, tab, tab2, tabj)
        nax = nbx
        nay = nby
    # Round caps; the strip already owns the pixels in front of them.
    _raster_disc(np.float64(samples[s0, 0]), np.float64(samples[s0, 1]), dirs[0, 0], dirs[0, 1],
                 0.0, item, n_items, stroke, stamp, canvas, height, par, ipar, tab, tab2, tabj)
    _raster_disc(np.float64(samples[s1 - 1, 0]), np.float64(samples[s1 - 1, 1]),
                 dirs[m - 2, 0], dirs[m - 2, 1], np.float64(arclen[s1 - 1]), item, n_items,
                 stroke, stamp, canvas, height, par, ipar, tab, tab2, tabj)


# --------------------------------------------------------------- kernel
@numba.njit(cache=True, parallel=True)
def _render_kernel(canvas, height, samples, sample_off, arclen, y_range, radius, color, seeds,
                   bristle, tscale, brush_h, stroke_h, n_items, max_samples):
    h, w = height.shape
    stamp = np.full((h, w), -1, np.int32)
    for item in prange(n_items):
        _render_item(item, n_items, stamp, canvas, height, samples, sample_off, arclen, y_range,
                     radius, color, seeds, bristle, tscale, brush_h, stroke_h, max_samples)


@numba.njit(cache=True)
def _render_item(item, n_items, stamp, canvas, height, samples, sample_off, arclen, y_range,
                 radius, color, seeds, bristle, tscale, brush_h, stroke_h, max_samples):
    """Draw every stroke, in order, into the rows that belong to ``item``."""
    n = len(radius)
    dirs = np.empty((max(1, max_samples), 3), np.float64)
    par = np.zeros(_N_PAR, np.float32)
    ipar = np.zeros(6, np.int64)
    tab = np.zeros(64, np.float32)
    tab2 = np.zeros(16, np.float32)
    tabj = np.zeros(16, np.float32)
    for i in range(n):
        alpha0 = color[i, 3]
        if alpha0 <= 0.0:
            continue
        y_lo = y_range[i, 0]
        y_hi = y_range[i, 1]
        if y_lo > y_hi:
            continue
        b0 = y_lo // _BAND_ROWS
        b1 = y_hi // _BAND_ROWS
        if b1 - b0 + 1 < n_items and b0 + (item - b0) % n_items > b1:
            continue            # no row of this stroke belongs to this item
        r = np.float64(radius[i])
        wh = r + 0.5
        seed = np.uint64(seeds[i])
        s0 = sample_off[i]
        s1 = sample_off[i + 1]
        total = np.float64(arclen[s1 - 1])
        dab = s1 - s0 == 1 or total < 1e-3
        if dab:
            total = 0.0
        b = bristle[i]
        textured = b > 0.0 or brush_h[i] > 0.0
        inv_p = 1.0 / (tscale[i] * (1.0 + 0.25 * r))
        inv_along = inv_p / _NOISE_ALONG
        phase_q = 64.0 * _lattice(seed, 1, 3)
        phase_u = 64.0 * _lattice(seed, 2, 5)
        par[_P_RADIUS] = r
        par[_P_ALPHA] = alpha0
        par[_P_R] = color[i, 0]
        par[_P_G] = color[i, 1]
        par[_P_B] = color[i, 2]
        par[_P_BRISTLE] = b
        par[_P_BRUSH_H] = brush_h[i]
        par[_P_STROKE_H] = stroke_h[i]
        par[_P_INV_PERIOD] = inv_p
        par[_P_INV_ALONG] = inv_along
        par[_P_PHASE_Q] = phase_q
        par[_P_PHASE_U] = phase_u
        par[_P_LENGTH] = total
        par[_P_FADE] = 1.0 / (0.4 * r + 0.5)
        par[_P_INV_RADIUS] = 1.0 / r
        par[_P_DAB] = 1.0 if dab else 0.0
        par[_P_TEXTURED] = 1.0 if textured else 0.0
        if textured:
            # Lattice tables of the stroke's texture noise, over the
            # (q, w) range its pixels can reach.
            q_lo = phase_q - wh * inv_p
            q_hi = phase_q + wh * inv_p
            q0, nq = _cells(q_lo, q_hi)
            w0, nw = _cells(phase_u - wh * inv_along, phase_u + (total + wh) * inv_along)
            q20, nq2 = _cells(2.0 * q_lo, 2.0 * q_hi)
            ipar[0] = q0
            ipar[1] = nq
            ipar[2] = w0
            ipar[3] = nw
            ipar[4] = q20
            ipar[5] = nq2
            if nq * nw > tab.size:
                tab = np.zeros(2 * nq * nw, np.float32)
            if nq2 > tab2.size:
                tab2 = np.zeros(2 * nq2, np.float32)
            if nq > tabj.size:
                tabj = np.zeros(2 * nq, np.float32)
            _fill_table(tab, seed, q0, nq, w0, nw)
            _fill_table(tab2, seed ^ np.uint64(0x5851F42D4C957F2D), q20, nq2, 0, 1)
            if b > 0.0:
                _fill_table(tabj, seed ^ np.uint64(0x2545F4914F6CDD1D), q0, nq, 0, 1)
        if dab:
            # A dab: the texture's direction comes from the seed.
            ang = 6.283185307179586 * _lattice(seed, 7, 11)
            _raster_disc(np.float64(samples[s0, 0]), np.float64(samples[s0, 1]),
                         np.cos(ang), np.sin(ang), 0.0, item, n_items, i, stamp,
                         canvas, height, par, ipar, tab, tab2, tabj)
        else:
            _raster_stroke(samples, arclen, s0, s1, item, n_items, i, stamp, dirs,
                           canvas, height, par, ipar, tab, tab2, tabj)


# ------------------------------------------------------------------ API
def _per_stroke(value, n, name, *, positive=False):
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape != (n,)):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r:.80}")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0, got {value!r:.80}")
    if not positive and np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0, got {value!r:.80}")
    return np.ascontiguousarray(np.broadcast_to(arr, (n,)), dtype=np.float32)


def render_strokes(strokes, *, canvas, height, bristle=0.6, texture_scale=1.0,
                   brush_height=0.5, stroke_height=0.5):
    """Draw strokes over a canvas and its height field.

    Parameters
    ----------
    strokes : StrokeSet
        Strokes in drawing order (first drawn first); geometry in pixels of
        ``canvas`` (pixel ``[row, col]`` is centred at ``x = col, y = row``).
    canvas : (H, W, 3) float32 ndarray
        Colour image in [0, 1] to paint over.  Not modified.
    height : (H, W) float32 ndarray
        Height field to paint over (0 for bare canvas).  Not modified.
    bristle : float or (N,) array_like, optional
        Strength in [0, 1] of the bristle streaks and ragged tips in each
        stroke's opacity map; 0 paints a uniform, opaque body.
    texture_scale : float or (N,) array_like, optional
        Spacing of the bristle texture (pp2); larger is coarser.  > 0.
    brush_height : float or (N,) array_like, optional
        Relief of the bristle texture in the height field (pp3).  >= 0.
    stroke_height : float or (N,) array_like, optional
        Relief of each stroke's rounded body (pp4), which makes height steps
        at stroke edges.  >= 0.

    Returns
    -------
    canvas : (H, W, 3) float32 ndarray
        New painted image.
    height : (H, W) float32 ndarray
        New height field, in pixel units, for :func:`painter.lighting.apply_lighting`.

    Raises
    ------
    ValueError
        If the arrays have the wrong shape, a radius is not positive and
        finite, or a parameter is out of range.
    """
    canvas = np.asarray(canvas)
    height = np.asarray(height)
    if canvas.ndim != 3 or canvas.shape[2] != 3:
        raise ValueError(f"canvas must have shape (H, W, 3), got {canvas.shape}")
    if height.shape != canvas.shape[:2]:
        raise ValueError(f"height must have shape {canvas.shape[:2]}, got {height.shape}")
    out = np.array(canvas, dtype=np.float32, order="C", copy=True)
    out_h = np.array(height, dtype=np.float32, order="C", copy=True)
    n = len(strokes)
    bristle = _per_stroke(bristle, n, "bristle")
    if np.any(bristle > 1):
        raise ValueError(f"bristle must lie in [0, 1], got max {float(bristle.max())}")
    texture_scale = _per_stroke(texture_scale, n, "texture_scale", positive=True)
    brush_height = _per_stroke(brush_height, n, "brush_height")
    stroke_height = _per_stroke(stroke_height, n, "stroke_height")
    if n == 0 or out.size == 0:
        return out, out_h
    radius = strokes.radius
    if not np.all(np.isfinite(radius)) or np.any(radius <= 0):
        bad = radius[~(np.isfinite(radius) & (radius > 0))][0]
        raise ValueError(f"stroke radii must be positive and finite, got {float(bad)}")
    color = np.clip(np.nan_to_num(strokes.color, nan=0.0), 0.0, 1.0).astype(np.float32)

    # Chords no longer than a radius (>= 1 px) and within 0.1 px of the curve:
    # the strip follows the spline to well under the anti-aliasing ramp.
    spacing = np.maximum(1.0, radius.astype(np.float64))
    samples, sample_off, arclen = sample_strokes(strokes.points, strokes.offsets,
                                                 spacing=spacing, tolerance=0.1)
    starts = sample_off[:-1]
    big_r = radius.astype(np.float64) + 0.5
    ys = samples[:, 1].astype(np.float64)
    xs = samples[:, 0].astype(np.float64)
    h, w = out_h.shape
    y_lo = np.clip(np.ceil(np.minimum.reduceat(ys, starts) - big_r), 0, h)
    y_hi = np.clip(np.floor(np.maximum.reduceat(ys, starts) + big_r), -1, h - 1)
    x_lo = np.clip(np.ceil(np.minimum.reduceat(xs, starts) - big_r), 0, w)
    x_hi = np.clip(np.floor(np.maximum.reduceat(xs, starts) + big_r), -1, w - 1)
    visible = (y_lo <= y_hi) & (x_lo <= x_hi)
    y_range = np.stack([y_lo, np.where(visible, y_hi, -1)], axis=1).astype(np.int64)
    n_items = max(1, min(numba.get_num_threads(), (h + _BAND_ROWS - 1) // _BAND_ROWS))
    _render_kernel(out, out_h, samples, sample_off, arclen, y_range, radius, color,
                   strokes.texture, bristle, texture_scale, brush_height, stroke_height,
                   n_items, int(np.diff(sample_off).max()))
    return out, out_h
