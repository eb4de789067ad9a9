"""Hausner's centroidal Voronoi tiling with square tiles, and the tiles' shapes.

The survey's TILEMOSAIC (seed 001): centroids ``C_i`` with orientations
``phi_i = phi(C_i)`` from the orientation field; each pixel ``p`` is labelled
with the centroid minimising ``|R_phi_i (p - C_i)|`` in the Manhattan metric
of the tile's own frame, then each centroid moves to the mean of its pixels,
and again.  Here the metric is the L-infinity norm of the rotated offset,
``max(|u|, |v|)``: that is the L1 norm of the frame turned by 45 degrees,
so its balls are squares whose sides run along the tile's axes.  Feature
pixels are left out of both steps, as Hausner does to keep cells from
straddling edges, and a pixel is only given to a centroid of the same
connected part of the image between features (4-connected), which stops
cells from reaching across closed contours.  The labelling is a numba splat:
each centroid visits the pixels of a window of twice the tile pitch around
it and takes those it is nearer to than their current centroid.

The tiles (:func:`tile_polygons`): a square of side ``tile`` centred on each
centroid, turned by ``phi_i``;

1. cut by every feature pixel it would cover: taken in order of their
   distance from the centre, a feature pixel inside (by 0.5 px) moves the side
   of the square it lies towards to half a pixel short of it, so the tile
   becomes the rectangle that keeps all features outside;
2. clipped against each neighbour whose tile comes within the grout width
   of it: both lose what lies beyond the half-plane ``grout / 2`` short of
   the line midway between their centres, across the axis of their mean
   frame nearest to the line joining them, so the grout between them is at
   least ``grout`` wide and tiles of one orientation stay rectangles;
3. clipped to the canvas; tiles left with less than :data:`MIN_TILE_AREA`
   of a full tile are dropped.
"""

from __future__ import annotations

import math

import cv2
import numba
import numpy as np
from scipy.spatial import cKDTree

__all__ = ["relax_tiles", "tile_polygons", "initial_centres", "MIN_TILE_AREA", "MAX_VERTICES"]

#: Tiles smaller than this fraction of a full tile are dropped.
MIN_TILE_AREA = 0.15
#: Most vertices a tile polygon may have.
MAX_VERTICES = 32


def initial_centres(shape, pitch, blocked, rng):
    """A jittered grid of spacing ``pitch`` (±25 %), without blocked pixels.

    Returns
    -------
    (N, 2) float64 ndarray of ``x, y``
    """
    h, w = shape
    nx, ny = max(1, round(w / pitch)), max(1, round(h / pitch))
    gx, gy = w / nx, h / ny
    yy, xx = np.mgrid[0:ny, 0:nx]
    xy = np.column_stack([(xx.ravel() + 0.5) * gx - 0.5, (yy.ravel() + 0.5) * gy - 0.5])
    xy += (rng.random(xy.shape) - 0.5) * 0.5 * np.array([gx, gy])
    c = np.clip(np.rint(xy[:, 0]).astype(np.int64), 0, w - 1)
    r = np.clip(np.rint(xy[:, 1]).astype(np.int64), 0, h - 1)
    return xy[~blocked[r, c]]


@numba.njit(cache=True, nogil=True)
def _assign(cx, cy, cos_, sin_, comp_of, comp, reach, labels, best):
    h, w = comp.shape
    labels[:] = -1
    best[:] = np.inf
    span = reach * 1.4143
    for i in range(len(cx)):
        r0 = max(0, int(math.floor(cy[i] - span)))
        r1 = min(h - 1, int(math.ceil(cy[i] + span)))
        c0 = max(0, int(math.floor(cx[i] - span)))
        c1 = min(w - 1, int(math.ceil(cx[i] + span)))
        k = comp_of[i]
        for r in range(r0, r1 + 1):
            dy = r - cy[i]
            for c in range(c0, c1 + 1):
                if comp[r, c] != k:
                    continue
                dx = c - cx[i]
                u = abs(cos_[i] * dx + sin_[i] * dy)
                v = abs(-sin_[i] * dx + cos_[i] * dy)
                d = u if u > v else v
                if d <= reach and d < best[r, c]:
                    best[r, c] = d
                    labels[r, c] = i


def _sample(field, xy):
    h, w = field.shape
    c = np.clip(np.rint(xy[:, 0]).astype(np.int64), 0, w - 1)
    r = np.clip(np.rint(xy[:, 1]).astype(np.int64), 0, h - 1)
    return field[r, c]


def relax_tiles(centres, angle_field, features, *, pitch, iterations, progress=None):
    """Hausner's iterations: labelling under the rotated metric, centroid update.

    Parameters
    ----------
    centres : (N, 2) float ndarray
        Start ``x, y`` (not on features).
    angle_field : (H, W) float ndarray
        Orientation (radians) at each pixel.
    features : (H, W) bool ndarray
        Pixels left out.
    pitch : float
        Tile spacing (px): the labelling reaches ``pitch`` from a centre.
    iterations : int
    progress : callable, optional
        ``progress(i)`` after each iteration.

    Returns
    -------
    centres : (M, 2) float64 ndarray
        The centroids that kept pixels.
    angles : (M,) float64 ndarray
        Their orientations.
    labels : (H, W) int32 ndarray
        The last labelling (-1: no tile), indices into the returned centres.
    displacement : (iterations,) float64 ndarray
        Mean distance the centroids moved at each iteration.
    """
    h, w = features.shape
    _, comp = cv2.connectedComponents((~features).astype(np.uint8), connectivity=4)
    comp = comp.astype(np.int32)
    comp[features] = -1
    xy = np.asarray(centres, np.float64).reshape(-1, 2)
    comp_of = _sample(comp, xy).astype(np.int32)
    xy = xy[comp_of >= 0]
    comp_of = comp_of[comp_of >= 0]
    labels = np.empty((h, w), np.int32)
    best = np.empty((h, w), np.float64)
    yy, xx = np.divmod(np.arange(h * w, dtype=np.float64), w)
    moves = []
    reach = float(pitch)
    for it in range(int(iterations) + 1):
        angles = _sample(angle_field, xy).astype(np.float64)
        _assign(xy[:, 0].copy(), xy[:, 1].copy(), np.cos(angles), np.sin(angles), comp_of,
                comp, reach, labels, best)
        flat = labels.ravel()
        inside = flat >= 0
        lab = flat[inside]
        n = len(xy)
        count = np.bincount(lab, minlength=n)
        keep = count > 0
        remap = np.cumsum(keep) - 1
        if it == int(iterations):
            labels = np.where(labels >= 0, remap[np.maximum(labels, 0)], -1).astype(np.int32)
            return xy[keep], angles[keep], labels, np.array(moves)
        mx = np.bincount(lab, xx[inside], minlength=n)
        my = np.bincount(lab, yy[inside], minlength=n)
        new = np.column_stack([mx[keep] / count[keep], my[keep] / count[keep]])
        moves.append(float(np.hypot(*(new - xy[keep]).T).mean()) if keep.any() else 0.0)
        xy, comp_of = new, comp_of[keep]
        if progress is not None:
            progress(it)


@numba.njit(cache=True, nogil=True)
def _cut_by_features(cx, cy, cos_, sin_, half, features, rects):
    """Shrink each tile's square [-half, half]^2 (its own frame) to keep every
    feature pixel at least half a pixel outside; rects[i] = u0, u1, v0, v1."""
    h, w = features.shape
    margin = 0.5
    span = half * 1.4143 + 1.0
    for i in range(len(cx)):
        u0, u1, v0, v1 = -half, half, -half, half
        r0 = max(0, int(math.floor(cy[i] - span)))
        r1 = min(h - 1, int(math.ceil(cy[i] + span)))
        c0 = max(0, int(math.floor(cx[i] - span)))
        c1 = min(w - 1, int(math.ceil(cx[i] + span)))
        n = 0
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                if features[r, c]:
                    n += 1
        if n > 0:
            us = np.empty(n)
            vs = np.empty(n)
            ds = np.empty(n)
            k = 0
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    if features[r, c]:
                        dx, dy = c - cx[i], r - cy[i]
                        us[k] = cos_[i] * dx + sin_[i] * dy
                        vs[k] = -sin_[i] * dx + cos_[i] * dy
                        ds[k] = max(abs(us[k]), abs(vs[k]))
                        k += 1
            for k in np.argsort(ds, kind="mergesort"):
                u, v = us[k], vs[k]
                if u0 - margin < u < u1 + margin and v0 - margin < v < v1 + margin:
                    if abs(v) >= abs(u):
                        if v >= 0:
                            v1 = v - margin
                        else:
                            v0 = v + margin
                    else:
                        if u >= 0:
                            u1 = u - margin
                        else:
                            u0 = u + margin
        rects[i, 0], rects[i, 1], rects[i, 2], rects[i, 3] = u0, u1, v0, v1


@numba.njit(cache=True, nogil=True)
def _clip(poly, n, a, b, c, scratch):
    """Clip poly[:n] to a x + b y <= c (Sutherland-Hodgman); returns the new count."""
    m = 0
    for k in range(n):
        px, py = poly[k, 0], poly[k, 1]
        qx, qy = poly[(k + 1) % n, 0], poly[(k + 1) % n, 1]
        dp = a * px + b * py - c
        dq = a * qx + b * qy - c
        if dp <= 0:
            scratch[m, 0], scratch[m, 1] = px, py
            m += 1
        if (dp <= 0) != (dq <= 0) and m < scratch.shape[0]:
            t = dp / (dp - dq)
            scratch[m, 0], scratch[m, 1] = px + t * (qx - px), py + t * (qy - py)
            m += 1
        if m >= scratch.shape[0] - 1:
            return -1
    poly[:m] = scratch[:m]
    return m


@numba.njit(cache=True, nogil=True)
def _clip_tiles(polys, counts, cx, cy, angles, pairs, gap, width, height):
    scratch = np.empty((polys.shape[1] + 2, 2))
    for p in range(len(pairs)):
        i, j = pairs[p, 0], pairs[p, 1]
        dx, dy = cx[j] - cx[i], cy[j] - cy[i]
        if dx == 0 and dy == 0:
            counts[j] = 0
            continue
        # Separate along the axis of the two tiles' mean frame nearest to the
        # line of their centres: tiles of one orientation stay rectangles.
        a = math.atan2(math.sin(4 * angles[i]) + math.sin(4 * angles[j]),
                       math.cos(4 * angles[i]) + math.cos(4 * angles[j])) / 4
        ux, uy = math.cos(a), math.sin(a)
        if abs(ux * dx + uy * dy) < abs(-uy * dx + ux * dy):
            ux, uy = -uy, ux
        if ux * dx + uy * dy < 0:
            ux, uy = -ux, -uy
        mid = ux * (cx[i] + cx[j]) / 2 + uy * (cy[i] + cy[j]) / 2
        for t, sign in ((i, 1.0), (j, -1.0)):
            if counts[t] >= 3:
                m = _clip(polys[t], counts[t], sign * ux, sign * uy,
                          sign * mid - gap / 2, scratch)
                if m >= 0:
                    counts[t] = m
    for t in range(len(counts)):
        for a, b, c in ((-1.0, 0.0, 0.5), (1.0, 0.0, width - 0.5), (0.0, -1.0, 0.5),
                        (0.0, 1.0, height - 0.5)):
            if counts[t] >= 3:
                m = _clip(polys[t], counts[t], a, b, c, scratch)
                if m >= 0:
                    counts[t] = m


def _areas(polys, counts):
    idx = np.arange(polys.shape[1])
    nxt = (idx[None, :] + 1) % np.maximum(counts, 1)[:, None]
    valid = idx[None, :] < counts[:, None]
    x, y = polys[..., 0], polys[..., 1]
    xn = np.take_along_axis(x, nxt, axis=1)
    yn = np.take_along_axis(y, nxt, axis=1)
    return 0.5 * np.abs(np.where(valid, x * yn - xn * y, 0.0).sum(axis=1))


def tile_polygons(centres, angles, features, *, tile, grout):
    """The tiles' outlines: squares cut by features, clipped by neighbours and the canvas.

    Parameters
    ----------
    centres : (N, 2) float ndarray
    angles : (N,) float ndarray
        Radians.
    features : (H, W) bool ndarray
    tile : float
        Side of a full tile (px).
    grout : float
        Least gap between tiles (px).

    Returns
    -------
    points : (P, 2) float32 ndarray
    offsets : (M + 1,) int64 ndarray
        Tile ``k`` is ``points[offsets[k]:offsets[k + 1]]``, its vertices in
        order around it.
    kept : (M,) int64 ndarray
        Index into ``centres`` of each tile.
    """
    h, w = features.shape
    xy = np.asarray(centres, np.float64).reshape(-1, 2)
    n = len(xy)
    if n == 0:
        return np.zeros((0, 2), np.float32), np.zeros(1, np.int64), np.zeros(0, np.int64)
    cos_, sin_ = np.cos(angles), np.sin(angles)
    rects = np.empty((n, 4))
    _cut_by_features(xy[:, 0].copy(), xy[:, 1].copy(), cos_, sin_, tile / 2.0, features, rects)
    u = rects[:, [0, 1, 1, 0]]
    v = rects[:, [2, 2, 3, 3]]
    polys = np.zeros((n, MAX_VERTICES, 2))
    polys[:, :4, 0] = xy[:, :1] + cos_[:, None] * u - sin_[:, None] * v
    polys[:, :4, 1] = xy[:, 1:] + sin_[:, None] * u + cos_[:, None] * v
    counts = np.where((rects[:, 1] > rects[:, 0]) & (rects[:, 3] > rects[:, 2]), 4, 0)
    pairs = cKDTree(xy).query_pairs(tile * math.sqrt(2.0) + grout, output_type="ndarray")
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else \
        np.zeros((0, 2), np.int64)
    counts = counts.astype(np.int64)
    _clip_tiles(polys, counts, xy[:, 0].copy(), xy[:, 1].copy(),
                np.asarray(angles, np.float64), pairs.astype(np.int64), float(grout),
                float(w), float(h))
    area = _areas(polys, counts)
    kept = np.flatnonzero((counts >= 3) & (area >= MIN_TILE_AREA * tile * tile))
    sizes = counts[kept]
    offsets = np.zeros(len(kept) + 1, np.int64)
    np.cumsum(sizes, out=offsets[1:])
    take = np.arange(polys.shape[1])[None, :] < sizes[:, None]
    points = polys[kept][take]
    return points.astype(np.float32), offsets, kept
