"""Stroke growth and shaping of the salience painter, over all strokes at once (numba).

:func:`grow_strokes` grows every stroke of a genome from its seed in both
directions (seed 000 §2.2.2, see :mod:`.painter` for the rule); its noise
comes from a counter-based hash of each stroke's key, so a stroke grows the
same wherever it sits in a genome and on any number of threads.
:func:`catmull_rom` samples the knots' Catmull-Rom curves as control points
for the renderer, :func:`footprint_colours` gives each stroke the mean photo
colour under its footprint from an integral image.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

__all__ = ["grow_strokes", "catmull_rom", "footprint_colours"]


@numba.njit(cache=True, nogil=True, inline="always")
def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True, nogil=True, inline="always")
def _uniform(key, counter):
    z = _mix(np.uint64(key) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(counter)
             + np.uint64(0x632BE59BD9B4E019))
    return ((z >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740994.0)


@numba.njit(cache=True, nogil=True, inline="always")
def _normal(key, counter):
    u1 = _uniform(key, 2 * counter)
    u2 = _uniform(key, 2 * counter + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@numba.njit(cache=True, nogil=True)
def _grow_one(i, seeds, keys, tangent, smooth, sal, min_hop, max_hop, max_hops, noise,
              cos_turn, colour2, knots, counts):
    h, w = sal.shape
    key = keys[i]
    sx, sy = seeds[i, 0], seeds[i, 1]
    col0 = min(max(int(sx + 0.5), 0), w - 1)
    row0 = min(max(int(sy + 0.5), 0), h - 1)
    s0 = sal[row0, col0]
    hop = max_hop / (1.0 + (max_hop / min_hop - 1.0) * s0)
    mean0 = smooth[row0, col0, 0]
    mean1 = smooth[row0, col0, 1]
    mean2 = smooth[row0, col0, 2]
    visited = 1
    first_angle = 2.0 * math.pi * _uniform(key, 0)
    counter = 1
    m = max_hops
    # knots[i, m] is the seed; the backward end fills m-1 .. 0, the forward m+1 ..
    knots[i, m, 0] = sx
    knots[i, m, 1] = sy
    n_back = 0
    n_fwd = 0
    for end in range(2):
        sign = 1.0 if end == 0 else -1.0
        x, y = sx, sy
        px, py = 0.0, 0.0
        have_prev = False
        for step in range(max_hops):
            col = min(max(int(x + 0.5), 0), w - 1)
            row = min(max(int(y + 0.5), 0), h - 1)
            tx = tangent[row, col, 0]
            ty = tangent[row, col, 1]
            if tx == 0.0 and ty == 0.0:
                if have_prev:
                    tx, ty = px, py
                else:
                    tx, ty = math.cos(first_angle), math.sin(first_angle)
            if have_prev:
                if tx * px + ty * py < 0.0:
                    tx, ty = -tx, -ty
            else:
                tx, ty = sign * tx, sign * ty
            a = noise * _normal(key, counter)
            counter += 1
            ca, sa = math.cos(a), math.sin(a)
            dx = tx * ca - ty * sa
            dy = tx * sa + ty * ca
            length = hop * (1.0 + 0.25 * _normal(key, counter))
            counter += 1
            length = min(max(length, 0.25 * hop), 2.0 * hop)
            if have_prev and dx * px + dy * py < cos_turn:
                break
            nx = x + dx * length
            ny = y + dy * length
            if nx < 0.0 or ny < 0.0 or nx > w - 1.0 or ny > h - 1.0:
                break
            c = min(max(int(nx + 0.5), 0), w - 1)
            r = min(max(int(ny + 0.5), 0), h - 1)
            d0 = smooth[r, c, 0] - mean0 / visited
            d1 = smooth[r, c, 1] - mean1 / visited
            d2 = smooth[r, c, 2] - mean2 / visited
            if d0 * d0 + d1 * d1 + d2 * d2 > colour2:
                break
            mean0 += smooth[r, c, 0]
            mean1 += smooth[r, c, 1]
            mean2 += smooth[r, c, 2]
            visited += 1
            if end == 0:
                n_fwd += 1
                knots[i, m + n_fwd, 0] = nx
                knots[i, m + n_fwd, 1] = ny
            else:
                n_back += 1
                knots[i, m - n_back, 0] = nx
                knots[i, m - n_back, 1] = ny
            x, y = nx, ny
            px, py = dx, dy
            have_prev = True
        # the second end starts in the opposite direction of the first hop
    counts[i, 0] = n_back
    counts[i, 1] = n_fwd


@numba.njit(cache=True, nogil=True, parallel=True)
def _grow(seeds, keys, tangent, smooth, sal, min_hop, max_hop, max_hops, noise, cos_turn,
          colour2, knots, counts):
    for i in prange(seeds.shape[0]):
        _grow_one(i, seeds, keys, tangent, smooth, sal, min_hop, max_hop, max_hops, noise,
                  cos_turn, colour2, knots, counts)


def grow_strokes(analysis, params, genome):
    """Grow every stroke of a genome; its knots (the pixels its hops visited).

    Parameters
    ----------
    analysis : SalienceAnalysis
    params : SalienceParams
    genome : Genome

    Returns
    -------
    knots : (K, 2) float32 ndarray
        Knots ``(x, y)`` of all strokes, each stroke from one end to the other.
    offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``knots[offsets[i]:offsets[i + 1]]`` (at least the seed).
    """
    n = len(genome)
    m = int(params.max_hops)
    buf = np.zeros((n, 2 * m + 1, 2), np.float32)
    counts = np.zeros((n, 2), np.int64)
    s = analysis.scale
    if n:
        _grow(genome.seeds, genome.keys, analysis.tangent, analysis.smooth,
              analysis.salience.salience, float(min(params.min_hop, params.max_hop) * s),
              float(max(params.min_hop, params.max_hop) * s),
              m, math.radians(params.direction_noise), math.cos(math.radians(params.max_turn)),
              float(params.colour_threshold) ** 2, buf, counts)
    lengths = counts.sum(axis=1) + 1
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=offsets[1:])
    cols = np.arange(2 * m + 1)[None, :]
    keep = (cols >= m - counts[:, :1]) & (cols <= m + counts[:, 1:])
    return np.ascontiguousarray(buf[keep]), offsets


@numba.njit(cache=True, nogil=True)
def _catmull_rom(knots, offsets, sub, out_off, out):
    for i in range(len(offsets) - 1):
        a, b = offsets[i], offsets[i + 1]
        o = out_off[i]
        k = b - a
        if k == 1:
            out[o, 0] = knots[a, 0]
            out[o, 1] = knots[a, 1]
            continue
        for j in range(k - 1):
            for c in range(2):
                p1 = knots[a + j, c]
                p2 = knots[a + j + 1, c]
                p0 = knots[a + j - 1, c] if j > 0 else 2.0 * p1 - p2
                p3 = knots[a + j + 2, c] if j + 2 < k else 2.0 * p2 - p1
                for t_i in range(sub):
                    t = t_i / sub
                    out[o + j * sub + t_i, c] = 0.5 * (
                        2.0 * p1 + (p2 - p0) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t
                        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t * t * t)
        out[o + (k - 1) * sub, 0] = knots[b - 1, 0]
        out[o + (k - 1) * sub, 1] = knots[b - 1, 1]


@numba.njit(cache=True, nogil=True)
def _footprint(knots, offsets, radius, integral, h, w, out):
    for i in range(len(offsets) - 1):
        r = int(radius[i] + 0.5)
        acc0 = 0.0
        acc1 = 0.0
        acc2 = 0.0
        for p in range(offsets[i], offsets[i + 1]):
            col = min(max(int(knots[p, 0] + 0.5), 0), w - 1)
            row = min(max(int(knots[p, 1] + 0.5), 0), h - 1)
            r0, r1 = max(row - r, 0), min(row + r + 1, h)
            c0, c1 = max(col - r, 0), min(col + r + 1, w)
            area = (r1 - r0) * (c1 - c0)
            for c in range(3):
                v = (integral[r1, c1, c] - integral[r0, c1, c] - integral[r1, c0, c]
                     + integral[r0, c0, c]) / area
                if c == 0:
                    acc0 += v
                elif c == 1:
                    acc1 += v
                else:
                    acc2 += v
        k = offsets[i + 1] - offsets[i]
        out[i, 0] = acc0 / k
        out[i, 1] = acc1 / k
        out[i, 2] = acc2 / k


def catmull_rom(knots, offsets, subdivisions):
    """Sample each stroke's uniform Catmull-Rom curve through its knots.

    End knots are mirrored; every span gives ``subdivisions`` points and the
    last knot closes the stroke; a one-knot stroke stays one point (a dab).

    Parameters
    ----------
    knots : (K, 2) float32 ndarray
    offsets : (N + 1,) int64 ndarray
    subdivisions : int

    Returns
    -------
    points : (P, 2) float32 ndarray
    offsets : (N + 1,) int64 ndarray
    """
    lengths = np.diff(offsets)
    dense_len = np.where(lengths > 1, (lengths - 1) * subdivisions + 1, 1)
    dense_off = np.zeros(len(lengths) + 1, np.int64)
    np.cumsum(dense_len, out=dense_off[1:])
    dense = np.zeros((int(dense_off[-1]), 2), np.float32)
    if len(lengths):
        _catmull_rom(knots, offsets, int(subdivisions), dense_off, dense)
    return dense, dense_off


def footprint_colours(knots, offsets, radius, integral, shape):
    """Mean colour under each stroke: box means of side ``2 r + 1`` at its knots.

    Parameters
    ----------
    knots : (K, 2) float32 ndarray
    offsets : (N + 1,) int64 ndarray
    radius : (N,) float32 ndarray
    integral : (H + 1, W + 1, 3) float64 ndarray
        ``cv2.integral`` of the photo.
    shape : (int, int)

    Returns
    -------
    (N, 3) float64 ndarray
    """
    out = np.zeros((len(offsets) - 1, 3), np.float64)
    if len(out):
        _footprint(knots, offsets, radius, integral, int(shape[0]), int(shape[1]), out)
    return out
