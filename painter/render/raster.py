"""Rasterise brush strokes onto a canvas and its height field.

This is Kagaya's explicit renderer (thesis §5.4, after Hertzmann's "Paint by
relaxation" and "Fast paint texture", NPAR 2002): each stroke's spline
(:mod:`painter.spline`) is thickened into a triangle strip of the brush's
width, textured with an opacity map and drawn in order with "over"
compositing; the same strokes with a height texture give the height field that
:mod:`painter.lighting` shades (§5.5).  The strip is scan-converted directly:
it is cut into one quad per chord of the sampled spline, bounded by the
joints' bisectors (in a bend much tighter than the brush, where the quad
would fold over, by the rectangle around the chord's capsule), and every pixel
takes its strip coordinates from the nearest chord whose quad holds it, which
gives exact signed-distance anti-aliasing and round joins; round caps close
both ends.

Conventions
-----------
* Pixel ``[row, col]`` has its centre at ``x = col, y = row``.
* Stroke ``i`` is drawn before stroke ``i + 1`` (the :class:`StrokeSet`'s
  order).  A pixel is composited at most once per stroke, so a stroke that
  crosses itself does not double its paint there.  Pixels are painted when
  their centre lies within ``radius + 0.5`` of the centre line.
* Strip coordinates: ``u`` is the arc length along the centre line in pixels
  (continued past the end points into the round caps), ``s`` the signed
  offset across it, ``d = |s|`` the distance to it and ``v = s / radius``.

Per pixel covered by stroke ``i`` (radius ``r``, colour ``c``, opacity
``alpha = color[i, 3]``)::

    coverage = clip(r + 0.5 - d, 0, 1)          (a 1 px anti-aliased edge)
    a        = alpha * coverage * opacity_map(u, s)
    canvas   = (1 - a) * canvas + a * c
    height   = (1 - a) * height + a * (stroke_height * sqrt(1 - (d / r)^2)
                                       + brush_height * texture(u, s))

``texture`` in [0, 1] is hashed value noise seeded by ``strokes.texture[i]``:
bristle streaks that run along the stroke (a coarse octave that also drifts
slowly along ``u``, plus a fine octave across), spaced
``texture_scale * (1 + r / 4)`` pixels apart.  The opacity map is
``(1 - bristle * (1 - texture)) * (1 - bristle * (1 - tips))``, where ``tips``
lets every bristle end at its own place inside the round caps; with
``bristle = 0`` the body is uniform and opaque (``a = alpha * coverage``).

How it is computed
------------------
The strokes are composited front to back, last stroke first, each one
*under* what is already there (``acc += T * a * c``, ``T *= 1 - a``, and in
the end ``canvas = acc + T * canvas``), which is the same "over" sum in
another order.  A pixel whose transmittance ``T`` falls below ``2**-10`` is
covered: earlier strokes skip it (and whole tiles of covered pixels), so the
heavy overdraw of a painting's first layers costs little.  The colour error
this leaves is below ``2**-10`` (a quarter of an 8-bit step).

The result is deterministic and does not depend on the number of threads:
the canvas is cut into interleaved bands of rows; each thread draws every
stroke, in order, but only into its own bands.

Per stroke, the pixels are first *claimed* (strip quads, then the caps'
discs): a pixel claimed twice keeps its nearest chord.  The claims live in
buffers sized by the largest stroke's bounding box, and ``stamp[p]`` holds
the slot of pixel ``p`` in them; the slot is trusted only if it is in use
and holds ``p`` (a sparse set), so ``stamp`` is one int32 per pixel that is
never initialised or cleared.  Then the claimed pixels are shaded and
composited in two short loops.  Besides the canvas-sized outputs the kernel
allocates ``trans`` (float32) and ``stamp`` (int32) per pixel, the tile
counters, per thread the claim buffers and texture tables, and ``shown``
(threads x strokes); ``alpha`` only when it is asked for.

Where the time goes (one thread, astronaut, layered presets at 384-1024
px): 1-2 us per dab, 5-8 us per small (r = 2) stroke, 30-55 us per large
(r = 8) base-layer stroke, i.e. 250-800 ns per canvas pixel per layer;
about 60 % of it claiming, 40 % shading.  Tried and measured slower
(0.75-0.9x side by side, same output to 0.005): drawing each stroke row by
row, every row's span from the chords' slabs between the joint bisectors,
nearest chord per pixel in a row buffer and shading fused in (no stamp, no
claim buffers); the per-row loops over short spans (5-20 px) cost more than
the claims they save.  Wider bands (16, 32 rows) were no faster with two
threads either.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from ..strokes.spline import sample_strokes

__all__ = ["render_strokes"]

_BAND_ROWS = 8          # rows per band of the parallel row interleaving
_TILE_SHIFT = 5         # coverage bookkeeping in tiles of _BAND_ROWS x 32 pixels
_COVERED = np.float32(2.0 ** -10)   # transmittance below which a pixel is covered
_NOISE_ALONG = 8.0      # along-stroke period of the coarse octave, in bristle spacings

# Per-stroke shading constants, packed in one array for the pixel loop.
(_P_RADIUS, _P_ALPHA, _P_R, _P_G, _P_B, _P_BRISTLE, _P_BRUSH_H, _P_STROKE_H,
 _P_INV_FINE, _P_INV_ALONG, _P_PHASE_Q, _P_PHASE_U, _P_LENGTH, _P_FADE,
 _P_INV_RADIUS, _P_DAB, _P_TEXTURED) = range(17)
_N_PAR = 17


# ----------------------------------------------------------------- noise
@numba.njit(cache=True, nogil=True, inline="always")
def _mix64(h):
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xFF51AFD7ED558CCD)
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xC4CEB9FE1A85EC53)
    h ^= h >> np.uint64(33)
    return h


@numba.njit(cache=True, nogil=True, inline="always")
def _lattice(seed, i, j):
    """Hash of lattice point (i, j) under ``seed``: a float in [0, 1)."""
    h = (seed * np.uint64(0x9E3779B97F4A7C15)
         + np.uint64(i & 0xFFFFFFFF) * np.uint64(0xD6E8FEB86659FD93)
         + np.uint64(j & 0xFFFFFFFF) * np.uint64(0xA0761D6478BD642F))
    return np.float32(_mix64(h) >> np.uint64(40)) * np.float32(1.0 / 16777216.0)


@numba.njit(cache=True, nogil=True)
def _build_texture(tab, tabf, tabj, seed, nqf, nw, want_jit):
    """Fill a stroke's texture image and its bristles' end jitter.

    ``tab[j * nqf + i]`` is the bristle texture at fine cell ``i`` across the
    stroke (half a bristle spacing each) and coarse cell ``j`` along it: a
    coarse octave of value noise (one value per bristle spacing and per
    ``_NOISE_ALONG`` spacings along, smoothly interpolated across) plus a
    fine octave across, with contrast, clipped to [0, 1].
    """
    s_fine = seed ^ np.uint64(0x5851F42D4C957F2D)
    s_jit = seed ^ np.uint64(0x2545F4914F6CDD1D)
    for i in range(nqf):
        tabf[i] = _lattice(s_fine, i, 0)
        if want_jit:
            tabj[i] = _lattice(s_jit, i, 0)
    half = np.float32(0.5)
    for j in range(nw):
        c_prev = _lattice(seed, 0, j)
        for i in range(nqf):
            if i % 2 == 0:
                c_prev = _lattice(seed, i // 2, j)
                c = c_prev
            else:
                c = half * (c_prev + _lattice(seed, i // 2 + 1, j))
            v = np.float32(1.04) * c + np.float32(0.56) * tabf[i] - np.float32(0.3)
            tab[j * nqf + i] = min(max(v, np.float32(0.0)), np.float32(1.0))


# ------------------------------------------------------------ geometry
@numba.njit(cache=True, nogil=True, inline="always")
def _edge(xa, ya, xb, yb):
    """An edge as (y_min, y_max, xa, ya, dx/dy); horizontal edges are empty.

    A horizontal edge can be skipped: its neighbours end at its end points.
    """
    if ya == yb:
        return 1e30, -1e30, 0.0, 0.0, 0.0
    return min(ya, yb), max(ya, yb), xa, ya, (xb - xa) / (yb - ya)


@numba.njit(cache=True, nogil=True, inline="always")
def _edge_span(e, y, lo, hi):
    """Widen [lo, hi] by where edge ``e`` crosses row y."""
    if e[0] <= y <= e[1]:
        x = e[2] + (y - e[3]) * e[4]
        lo = min(lo, x)
        hi = max(hi, x)
    return lo, hi


@numba.njit(cache=True, nogil=True, inline="always")
def _rows(y_lo, y_hi, item, n_items):
    """First band of ``item`` that can meet rows [y_lo, y_hi], and the last band."""
    b0 = y_lo // _BAND_ROWS
    return b0 + (item - b0) % n_items, y_hi // _BAND_ROWS


@numba.njit(cache=True, nogil=True, inline="always")
def _any_live(x_lo, x_hi, first, last, n_items, width, tiles, n_tcols):
    """Whether some tile of this item's bands between columns x_lo..x_hi
    still has an uncovered pixel (its counter is below zero)."""
    c0 = max(x_lo, 0) >> _TILE_SHIFT
    c1 = min(x_hi, width - 1) >> _TILE_SHIFT
    for band in range(first, last + 1, n_items):
        base = band * n_tcols
        for c in range(c0, c1 + 1):
            if tiles[base + c] < 0:
                return True
    return False


@numba.njit(cache=True, nogil=True, inline="always")
def _claim(p, d, s, u, stamp, t_pix, t_d, t_s, t_u, nt):
    """Record (distance, offset, arc length) of pixel ``p`` for the current
    stroke; a pixel seen again keeps its nearest piece of the stroke.

    ``stamp[p]`` is the pixel's slot in the claim buffers of the stroke that
    last claimed it, which is the current stroke exactly when that slot is in
    use and holds ``p`` (a sparse set: ``stamp`` needs no initial values and
    no clearing between strokes).
    """
    k = stamp[p]
    if 0 <= k < nt and t_pix[k] == p:
        # Branch-free update: a data-dependent branch here costs far more.
        old = t_d[k]
        w = np.float32(d < old)
        t_d[k] = min(d, old)
        t_s[k] = w * s + (np.float32(1.0) - w) * t_s[k]
        t_u[k] = w * u + (np.float32(1.0) - w) * t_u[k]
        return nt
    stamp[p] = nt
    t_pix[nt] = p
    t_d[nt] = d
    t_s[nt] = s
    t_u[nt] = u
    return nt + 1


@numba.njit(cache=True, nogil=True)
def _raster_quad(ax, ay, bx, by, dx, dy, ln, nax, nay, nbx, nby, ua, wh, item, n_items,
                 stroke, width, height, stamp, trans, tiles, n_tcols, t_pix, t_d, t_s, t_u, nt):
    """Claim the pixels of one strip quad: the chord a-b between its joint lines.

    ``(dx, dy)`` is the unit direction a -> b, ``ln`` the chord's length and
    ``na``, ``nb`` the strip's half-width vectors at a and b (along the
    joints' bisectors).  A pixel records its distance to the chord (so joins
    are round), its signed offset across and its arc length along.
    """
    x0 = ax + nax
    y0 = ay + nay
    x1 = bx + nbx
    y1 = by + nby
    x2 = bx - nbx
    y2 = by - nby
    x3 = ax - nax
    y3 = ay - nay
    if (x1 - x0) * dx + (y1 - y0) * dy <= -ln or (x2 - x3) * dx + (y2 - y3) * dy <= -ln:
        # In a bend much tighter than the brush the joint lines cross well
        # inside the strip and the quad folds over: take the rectangle around
        # the chord's capsule instead (shallow folds are covered by the
        # neighbouring quads; each pixel keeps its nearest chord).
        ex = dx * wh
        ey = dy * wh
        x0 = ax - ex - ey
        y0 = ay - ey + ex
        x1 = bx + ex - ey
        y1 = by + ey + ex
        x2 = bx + ex + ey
        y2 = by + ey - ex
        x3 = ax - ex + ey
        y3 = ay - ey - ex
    y_lo = max(0, int(np.ceil(min(min(y0, y1), min(y2, y3)))))
    y_hi = min(height - 1, int(np.floor(max(max(y0, y1), max(y2, y3)))))
    if y_lo > y_hi:
        return nt
    first, last = _rows(y_lo, y_hi, item, n_items)
    if first > last:
        return nt
    bx_lo = int(np.floor(min(min(x0, x1), min(x2, x3))))
    bx_hi = int(np.ceil(max(max(x0, x1), max(x2, x3))))
    if not _any_live(bx_lo, bx_hi, first, last, n_items, width, tiles, n_tcols):
        return nt           # everything here is already covered by later strokes
    wh2 = wh * wh
    e0 = _edge(x0, y0, x1, y1)
    e1 = _edge(x1, y1, x2, y2)
    e2 = _edge(x2, y2, x3, y3)
    e3 = _edge(x3, y3, x0, y0)
    for band in range(first, last + 1, n_items):
        for y in range(max(y_lo, band * _BAND_ROWS),
                       min(y_hi, band * _BAND_ROWS + _BAND_ROWS - 1) + 1):
            fy = np.float64(y)
            lo = 1e30
            hi = -1e30
            lo, hi = _edge_span(e0, fy, lo, hi)
            lo, hi = _edge_span(e1, fy, lo, hi)
            lo, hi = _edge_span(e2, fy, lo, hi)
            lo, hi = _edge_span(e3, fy, lo, hi)
            if lo > hi:
                continue
            xs = max(0, int(np.ceil(lo - 1e-4)))
            xe = min(width - 1, int(np.floor(hi + 1e-4)))
            py = fy - ay
            qy = fy - by
            row = y * width
            for x in range(xs, xe + 1):
                p = row + x
                if trans[p] < _COVERED:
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
                nt = _claim(p, np.float32(d), np.float32(s), np.float32(ua + t), stamp,
                            t_pix, t_d, t_s, t_u, nt)
    return nt


@numba.njit(cache=True, nogil=True)
def _raster_disc(cx, cy, dx, dy, u0, wh, item, n_items, stroke, width, height, stamp,
                 trans, tiles, n_tcols, t_pix, t_d, t_s, t_u, nt):
    """Claim the disc of radius ``wh`` at (cx, cy): a dab or a round cap.

    ``(dx, dy)`` is the texture's "along" axis and ``u = u0 + along offset``.
    """
    y_lo = max(0, int(np.ceil(cy - wh)))
    y_hi = min(height - 1, int(np.floor(cy + wh)))
    if y_lo > y_hi:
        return nt
    first, last = _rows(y_lo, y_hi, item, n_items)
    bx_lo = int(np.floor(cx - wh))
    bx_hi = int(np.ceil(cx + wh))
    if first > last or not _any_live(bx_lo, bx_hi, first, last, n_items, width, tiles,
                                     n_tcols):
        return nt
    wh2 = wh * wh
    for band in range(first, last + 1, n_items):
        for y in range(max(y_lo, band * _BAND_ROWS),
                       min(y_hi, band * _BAND_ROWS + _BAND_ROWS - 1) + 1):
            py = y - cy
            if py * py > wh2:
                continue
            e = np.sqrt(wh2 - py * py)
            xs = max(0, int(np.ceil(cx - e)))
            xe = min(width - 1, int(np.floor(cx + e)))
            row = y * width
            for x in range(xs, xe + 1):
                p = row + x
                if trans[p] < _COVERED:
                    continue
                px = x - cx
                d2 = px * px + py * py
                if d2 > wh2:
                    continue
                nt = _claim(p, np.float32(np.sqrt(d2)), np.float32(dx * py - dy * px),
                            np.float32(u0 + px * dx + py * dy), stamp,
                            t_pix, t_d, t_s, t_u, nt)
    return nt


@numba.njit(cache=True, nogil=True)
def _raster_stroke(samples, arclen, s0, s1, wh, item, n_items, stroke, width, height, stamp,
                   trans, tiles, n_tcols, dirs, t_pix, t_d, t_s, t_u):
    """Claim the pixels of a stroke of two or more samples: strip, then caps."""
    m = s1 - s0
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
    nt = 0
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
            nt = _raster_quad(np.float64(samples[s0 + k, 0]), np.float64(samples[s0 + k, 1]),
                              np.float64(samples[s0 + k + 1, 0]),
                              np.float64(samples[s0 + k + 1, 1]), dx, dy, dirs[k, 2],
                              nax, nay, nbx, nby, np.float64(arclen[s0 + k]), wh, item, n_items,
                              stroke, width, height, stamp, trans, tiles, n_tcols,
                              t_pix, t_d, t_s, t_u, nt)
        nax = nbx
        nay = nby
    # Round caps; the strip already owns the pixels in front of them.
    nt = _raster_disc(np.float64(samples[s0, 0]), np.float64(samples[s0, 1]), dirs[0, 0],
                      dirs[0, 1], 0.0, wh, item, n_items, stroke, width, height, stamp,
                      trans, tiles, n_tcols, t_pix, t_d, t_s, t_u, nt)
    nt = _raster_disc(np.float64(samples[s1 - 1, 0]), np.float64(samples[s1 - 1, 1]),
                      dirs[m - 2, 0], dirs[m - 2, 1], np.float64(arclen[s1 - 1]), wh, item,
                      n_items, stroke, width, height, stamp, trans, tiles, n_tcols,
                      t_pix, t_d, t_s, t_u, nt)
    return nt


# --------------------------------------------------------------- shading
@numba.njit(cache=True, nogil=True)
def _shade(nt, t_pix, t_d, t_s, t_u, par, nqf, nw, tab, tabj, acc, acc_h, trans, tiles,
           n_tcols, width, clip, region, shown, stroke):
    """Composite the current stroke under the later ones at its claimed pixels.

    Two passes: the opacity and height target of every pixel first (written
    over ``t_s`` and ``t_u``), then the front-to-back compositing; short
    independent loops keep the CPU busier than one long chain per pixel.
    """
    one = np.float32(1.0)
    zero = np.float32(0.0)
    rf = par[_P_RADIUS]
    edge = rf + np.float32(0.5)
    a0 = par[_P_ALPHA]
    b = par[_P_BRISTLE]
    bh = par[_P_BRUSH_H]
    sh = par[_P_STROKE_H]
    inv_r = par[_P_INV_RADIUS]
    if par[_P_TEXTURED] > zero:
        inv_f = par[_P_INV_FINE]
        inv_along = par[_P_INV_ALONG]
        phase_q = par[_P_PHASE_Q]
        phase_u = par[_P_PHASE_U]
        total = par[_P_LENGTH]
        fade = par[_P_FADE]
        dab = par[_P_DAB] > zero
        q_max = np.float32(nqf - 1) - np.float32(1e-3)
        w_max = np.float32(nw - 1) - np.float32(1e-3)
        # Farther than this from the ends every bristle is at full strength.
        tip_zone = np.float32(0.1) * rf + np.float32(0.5)
        unqf = np.uint64(nqf)
        u1 = np.uint64(1)
        for k in range(nt):
            d = t_d[k]
            uk = t_u[k]
            q = min(max(t_s[k] * inv_f + phase_q, zero), q_max)
            w = min(max(uk * inv_along + phase_u, zero), w_max)
            # Unsigned indices: no negative-index wraparound in the lookups.
            iq = np.uint64(q)
            iw = np.uint64(w)
            fq = q - np.float32(iq)
            fq = fq * fq * (np.float32(3.0) - np.float32(2.0) * fq)
            fw = w - np.float32(iw)
            j = iw * unqf + iq
            lo = tab[j] + (tab[j + u1] - tab[j]) * fq
            hi = tab[j + unqf] + (tab[j + unqf + u1] - tab[j + unqf]) * fq
            tex = lo + (hi - lo) * fw
            a = a0 * min(max(edge - d, zero), one)
            if b > zero:
                if dab:
                    end = np.float32(0.45) * rf - d
                else:
                    end = min(uk, total - uk)
                tip = one
                if end < tip_zone:
                    # Each bristle ends at its own place inside the round caps.
                    jit = tabj[iq] + (tabj[iq + u1] - tabj[iq]) * fq
                    tip = min(max((end + rf * (np.float32(0.9) - np.float32(0.6) * jit))
                                  * fade, zero), one)
                a *= (one - b * (one - tex)) * (one - b * (one - tip))
            vv = min(d * inv_r, one)
            t_s[k] = a
            t_u[k] = sh * np.sqrt(one - vv * vv) + bh * tex
    else:
        for k in range(nt):
            d = t_d[k]
            vv = min(d * inv_r, one)
            t_s[k] = a0 * min(max(edge - d, zero), one)
            t_u[k] = sh * np.sqrt(one - vv * vv)
    cr = par[_P_R]
    cg = par[_P_G]
    cb = par[_P_B]
    for k in range(nt):
        a = t_s[k]
        if a <= zero:
            continue
        p = t_pix[k]
        if region >= 0 and clip[p] != region and clip[p] >= 0:
            continue            # clipped at the boundary of the stroke's region (-1: open)
        t0 = trans[p]
        wgt = t0 * a
        shown[stroke] += wgt
        c = 3 * p
        acc[c] += wgt * cr
        acc[c + 1] += wgt * cg
        acc[c + 2] += wgt * cb
        acc_h[p] += wgt * t_u[k]
        t1 = t0 * (one - a)
        trans[p] = t1
        if t1 < _COVERED:
            y = p // width
            tiles[(y // _BAND_ROWS) * n_tcols + ((p - y * width) >> _TILE_SHIFT)] += 1


# --------------------------------------------------------------- kernel
@numba.njit(cache=True, nogil=True)
def _render_item(item, n_items, width, height, stamp, trans, tiles, n_tcols, acc, acc_h,
                 samples, sample_off, arclen, y_range, radius, color, seeds, bristle, tscale,
                 brush_h, stroke_h, max_samples, max_touched, clip, regions, shown):
    """Draw every stroke into the rows of the bands of ``item``, front to back;
    ``shown[i]`` sums how much of stroke i shows in the result.

    The strokes are visited last first and composited *under* what is
    already there: ``acc += trans * a * colour``, ``trans *= 1 - a``.  This
    equals drawing them first to last with "over", and pixels (and whole
    tiles) that later strokes already cover are skipped.
    """
    n = len(radius)
    dirs = np.empty((max(1, max_samples), 3), np.float64)
    t_pix = np.empty(max_touched, np.int64)
    t_d = np.empty(max_touched, np.float32)
    t_s = np.empty(max_touched, np.float32)
    t_u = np.empty(max_touched, np.float32)
    par = np.zeros(_N_PAR, np.float32)
    tab = np.zeros(256, np.float32)
    tabf = np.zeros(32, np.float32)
    tabj = np.zeros(32, np.float32)
    for i in range(n - 1, -1, -1):
        alpha0 = color[i, 3]
        if alpha0 <= 0.0:
            continue
        y_lo = y_range[i, 0]
        y_hi = y_range[i, 1]
        if y_lo > y_hi:
            continue
        first, last = _rows(y_lo, y_hi, item, n_items)
        if first > last:
            continue            # no row of this stroke belongs to this item
        r = np.float64(radius[i])
        wh = r + 0.5
        seed = np.uint64(seeds[i])
        s0 = sample_off[i]
        s1 = sample_off[i + 1]
        total = np.float64(arclen[s1 - 1])
        dab = s1 - s0 == 1 or total < 1e-3
        if dab:
            # A dab: the texture's direction comes from the seed.
            total = 0.0
            ang = 6.283185307179586 * _lattice(seed, 7, 11)
            nt = _raster_disc(np.float64(samples[s0, 0]), np.float64(samples[s0, 1]),
                              np.cos(ang), np.sin(ang), 0.0, wh, item, n_items, i, width,
                              height, stamp, trans, tiles, n_tcols, t_pix, t_d, t_s, t_u, 0)
        else:
            nt = _raster_stroke(samples, arclen, s0, s1, wh, item, n_items, i, width, height,
                                stamp, trans, tiles, n_tcols, dirs, t_pix, t_d, t_s, t_u)
        if nt == 0:
            continue
        b = bristle[i]
        textured = b > 0.0 or brush_h[i] > 0.0
        # Texture coordinates: fine cells (half a bristle spacing) across,
        # coarse cells along; random phases, shifted so both start at 0.
        inv_f = 2.0 / (tscale[i] * (1.0 + 0.25 * r))
        inv_along = 0.5 * inv_f / _NOISE_ALONG
        phase_q = wh * inv_f + _lattice(seed, 1, 3)
        phase_u = wh * inv_along + _lattice(seed, 2, 5)
        nqf = np.int64(2.0 * wh * inv_f + 1.0) + 2
        nw = np.int64((total + 2.0 * wh) * inv_along + 1.0) + 2
        par[_P_RADIUS] = r
        par[_P_ALPHA] = alpha0
        par[_P_R] = color[i, 0]
        par[_P_G] = color[i, 1]
        par[_P_B] = color[i, 2]
        par[_P_BRISTLE] = b
        par[_P_BRUSH_H] = brush_h[i]
        par[_P_STROKE_H] = stroke_h[i]
        par[_P_INV_FINE] = inv_f
        par[_P_INV_ALONG] = inv_along
        par[_P_PHASE_Q] = phase_q
        par[_P_PHASE_U] = phase_u
        par[_P_LENGTH] = total
        par[_P_FADE] = 1.0 / (0.4 * r + 0.5)
        par[_P_INV_RADIUS] = 1.0 / r
        par[_P_DAB] = 1.0 if dab else 0.0
        par[_P_TEXTURED] = 1.0 if textured else 0.0
        if textured:
            if nqf * nw > tab.size:
                tab = np.zeros(2 * nqf * nw, np.float32)
            if nqf > tabf.size:
                tabf = np.zeros(2 * nqf, np.float32)
                tabj = np.zeros(2 * nqf, np.float32)
            _build_texture(tab, tabf, tabj, seed, nqf, nw, b > 0.0)
        _shade(nt, t_pix, t_d, t_s, t_u, par, nqf, nw, tab, tabj, acc, acc_h, trans, tiles,
               n_tcols, width, clip, regions[i], shown, i)


@numba.njit(cache=True, nogil=True)
def _stroke_rows(samples, sample_off, radius, height, width):
    """Clipped row range of every stroke and the largest clipped bbox area."""
    n = len(radius)
    rows = np.empty((n, 2), np.int64)
    biggest = 1
    for i in range(n):
        wh = np.float64(radius[i]) + 0.5
        x_lo = 1e30
        x_hi = -1e30
        y_lo = 1e30
        y_hi = -1e30
        for k in range(sample_off[i], sample_off[i + 1]):
            x_lo = min(x_lo, samples[k, 0])
            x_hi = max(x_hi, samples[k, 0])
            y_lo = min(y_lo, samples[k, 1])
            y_hi = max(y_hi, samples[k, 1])
        r0 = max(0.0, np.ceil(y_lo - wh))
        r1 = min(height - 1.0, np.floor(y_hi + wh))
        c0 = max(0.0, np.ceil(x_lo - wh))
        c1 = min(width - 1.0, np.floor(x_hi + wh))
        if r0 > r1 or c0 > c1:
            rows[i, 0] = 0
            rows[i, 1] = -1
            continue
        rows[i, 0] = np.int64(r0)
        rows[i, 1] = np.int64(r1)
        biggest = max(biggest, np.int64((r1 - r0 + 1) * (c1 - c0 + 1)))
    return rows, biggest


@numba.njit(cache=True, nogil=True, parallel=True)
def _render_kernel(canvas, hfield, out, out_h, out_a, samples, sample_off, arclen, radius, color,
                   seeds, bristle, tscale, brush_h, stroke_h, n_items, max_samples, clip, regions,
                   shown, want_alpha):
    """Paint into ``out`` / ``out_h`` (zeros on entry) over ``canvas`` / ``hfield``;
    ``out_a`` receives the strokes' combined opacity ``1 - T`` if ``want_alpha``
    (else it may be any small array) and ``shown`` (items x strokes, zeros on
    entry) what of each stroke shows."""
    height, width = hfield.shape
    rows, max_touched = _stroke_rows(samples, sample_off, radius, height, width)
    npix = height * width
    stamp = np.empty(npix, np.int32)    # see _claim: any initial values will do
    trans = np.ones(npix, np.float32)
    acc = out.reshape(-1)
    acc_h = out_h.reshape(-1)
    # Coverage counters of tiles: minus the tile's pixel count, +1 for every
    # pixel that becomes covered; 0 means fully covered.
    n_trows = (height + _BAND_ROWS - 1) // _BAND_ROWS
    tile_w = 1 << _TILE_SHIFT
    n_tcols = (width + tile_w - 1) >> _TILE_SHIFT
    tiles = np.empty(n_trows * n_tcols, np.int32)
    for tr in range(n_trows):
        th = min(_BAND_ROWS, height - tr * _BAND_ROWS)
        for tc in range(n_tcols):
            tiles[tr * n_tcols + tc] = -th * min(tile_w, width - tc * tile_w)
    for item in prange(n_items):
        _render_item(item, n_items, width, height, stamp, trans, tiles, n_tcols, acc, acc_h,
                     samples, sample_off, arclen, rows, radius, color, seeds, bristle, tscale,
                     brush_h, stroke_h, max_samples, max_touched, clip, regions, shown[item])
    # What shows through the strokes: the canvas and height painted over.
    flat_canvas = canvas.reshape(-1)
    flat_height = hfield.reshape(-1)
    flat_a = out_a.reshape(-1)
    for y in prange(height):
        for p in range(y * width, (y + 1) * width):
            t = trans[p]
            acc[3 * p] += t * flat_canvas[3 * p]
            acc[3 * p + 1] += t * flat_canvas[3 * p + 1]
            acc[3 * p + 2] += t * flat_canvas[3 * p + 2]
            acc_h[p] += t * flat_height[p]
            if want_alpha:
                flat_a[p] = 1.0 - t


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


def _as_input(arr):
    """C-contiguous, writeable float32 view or copy (one compiled signature);
    the kernel only reads it."""
    arr = np.ascontiguousarray(arr, dtype=np.float32)
    return arr if arr.flags.writeable else arr.copy()


def render_strokes(strokes, *, canvas, height, bristle=0.6, texture_scale=1.0,
                   brush_height=0.5, stroke_height=0.5, clip=None, clip_open=None,
                   return_alpha=False,
                   return_shown=False):
    """Draw strokes over a canvas and its height field.

    Parameters
    ----------
    strokes : StrokeSet
        Strokes in drawing order (first drawn first), geometry in pixels of
        ``canvas``: pixel ``[row, col]`` is centred at ``x = col, y = row``.
    canvas : (H, W, 3) float32 ndarray
        Colour image in [0, 1] to paint over.  Not modified.
    height : (H, W) float32 ndarray
        Height field to paint over (zeros for a bare canvas).  Not modified.
    bristle : float or (N,) array_like, optional
        Strength in [0, 1] of the bristle streaks and ragged tips in each
        stroke's opacity map; 0 paints a uniform body of the stroke's opacity.
    texture_scale : float or (N,) array_like, optional
        Spacing of the bristle texture (pp2); larger is coarser.  Must be > 0.
    brush_height : float or (N,) array_like, optional
        Relief of the bristle texture in the height field (pp3).  >= 0.
    stroke_height : float or (N,) array_like, optional
        Relief of each stroke's rounded body (pp4), which makes height steps
        at stroke edges.  >= 0.
    clip : (H, W) int ndarray, optional
        Region labels: each stroke paints only pixels of the region that
        holds its first control point (its seed), so it is clipped at the
        region's boundary (Kagaya §5.4.1).
    clip_open : (H, W) bool ndarray, optional
        With ``clip``: pixels every stroke may paint whatever its region, the
        blend band of feathered borders (:func:`painter.regions.feather.feather_band`).
    return_alpha : bool, optional
        Also return the strokes' combined opacity.
    return_shown : bool, optional
        Also return how much of each stroke shows in the result.

    Returns
    -------
    canvas : (H, W, 3) float32 ndarray
        New painted image.
    height : (H, W) float32 ndarray
        New height field in pixel units, for
        :func:`painter.render.lighting.apply_lighting`.  With ``brush_height`` and
        ``stroke_height`` both 0 the strokes add no relief (a zero field
        stays zero, and a flat field means no shading).
    alpha : (H, W) float32 ndarray
        Only with ``return_alpha``: ``1 - Π (1 - a_i)`` over the strokes that
        cover each pixel (0 where none does), so that ``canvas = paint + (1 -
        alpha) * old canvas`` with ``paint`` the strokes' premultiplied colour.
    shown : (N,) float32 ndarray
        Only with ``return_shown`` (after ``alpha`` if both): the sum over
        pixels of what each stroke adds to the result, ``a_i · Π_{j > i} (1 -
        a_j)``, in pixels; 0 for a stroke that later strokes hide (to
        ``2**-10``, see above).

    Raises
    ------
    ValueError
        If an array has the wrong shape, a radius is not positive and finite
        or a parameter is out of range.

    Notes
    -----
    Runs in numba-compiled code on all of numba's threads; the output does
    not depend on the thread count.
    """
    canvas = np.asarray(canvas)
    height = np.asarray(height)
    if canvas.ndim != 3 or canvas.shape[2] != 3:
        raise ValueError(f"canvas must have shape (H, W, 3), got {canvas.shape}")
    if height.shape != canvas.shape[:2]:
        raise ValueError(f"height must have shape {canvas.shape[:2]}, got {height.shape}")
    n = len(strokes)
    bristle = _per_stroke(bristle, n, "bristle")
    if np.any(bristle > 1):
        raise ValueError(f"bristle must lie in [0, 1], got max {float(bristle.max())}")
    texture_scale = _per_stroke(texture_scale, n, "texture_scale", positive=True)
    brush_height = _per_stroke(brush_height, n, "brush_height")
    stroke_height = _per_stroke(stroke_height, n, "stroke_height")
    if n == 0 or canvas.size == 0:
        out = (np.array(canvas, dtype=np.float32, order="C", copy=True),
               np.array(height, dtype=np.float32, order="C", copy=True))
        out += (np.zeros(height.shape, np.float32),) if return_alpha else ()
        return out + (np.zeros(n, np.float32),) if return_shown else out
    radius = strokes.radius
    ok = np.isfinite(radius) & (radius > 0)
    if not ok.all():
        raise ValueError(f"stroke radii must be positive and finite, got {float(radius[~ok][0])}")
    color = strokes.color
    if not np.all(np.isfinite(color)):
        raise ValueError("stroke colours must be finite")
    color = np.clip(color, 0.0, 1.0).astype(np.float32)

    # Chords no longer than a radius (>= 1 px) and within 0.2 px of the curve:
    # the strip follows the spline to well under the anti-aliasing ramp.
    spacing = np.maximum(1.0, radius.astype(np.float64))
    samples, sample_off, arclen = sample_strokes(strokes.points, strokes.offsets,
                                                 spacing=spacing, tolerance=0.2)
    h, w = height.shape
    if clip is None:
        clip_flat = np.zeros(1, np.int32)
        regions = np.full(n, -1, np.int32)
    else:
        clip = np.asarray(clip)
        if clip.shape != (h, w):
            raise ValueError(f"clip must have shape {(h, w)}, got {clip.shape}")
        clip_flat = np.ascontiguousarray(clip, np.int32).reshape(-1)
        seed_xy = strokes.points[strokes.offsets[:-1]]
        cols = np.clip(np.rint(seed_xy[:, 0]), 0, w - 1).astype(np.int64)
        rows = np.clip(np.rint(seed_xy[:, 1]), 0, h - 1).astype(np.int64)
        regions = np.ascontiguousarray(clip_flat[rows * w + cols], np.int32)
        if regions.min(initial=0) < 0:
            raise ValueError("clip labels must be non-negative")
        if clip_open is not None:
            clip_open = np.asarray(clip_open, bool)
            if clip_open.shape != (h, w):
                raise ValueError(f"clip_open must have shape {(h, w)}, got {clip_open.shape}")
            if clip_open.any():
                clip_flat = np.where(clip_open.reshape(-1), np.int32(-1), clip_flat)
    n_items = max(1, min(numba.get_num_threads(), (h + _BAND_ROWS - 1) // _BAND_ROWS))
    out = np.zeros((h, w, 3), np.float32)
    out_h = np.zeros((h, w), np.float32)
    out_a = np.empty((h, w) if return_alpha else (1, 1), np.float32)
    shown = np.zeros((n_items, n), np.float32)
    _render_kernel(_as_input(canvas), _as_input(height), out, out_h, out_a, samples,
                   sample_off, arclen, radius, color, strokes.texture, bristle, texture_scale,
                   brush_height, stroke_height, n_items, int(np.diff(sample_off).max()),
                   clip_flat, regions, shown, bool(return_alpha))
    result = (out, out_h) + ((out_a,) if return_alpha else ())
    return result + (shown.sum(axis=0),) if return_shown else result
