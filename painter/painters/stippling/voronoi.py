"""Centroidal Voronoi placement of stipples: Lloyd's method and Secord's weighting.

The survey (seed 001, "Voronoi algorithms") gives the energy
``E = sum_p sum_i L_pi kappa(p) |p - C_i|^2`` over the pixels ``p`` of an
image, with ``L_pi = 1`` when ``C_i`` is the centroid nearest to ``p``.
Lloyd's method alternates the two steps that each minimise it:

1. **labelling**: every pixel to its nearest centroid (the Voronoi diagram),
   here by a jump flood (Rong & Tan 2006) over the pixel grid, numba, in
   ``ceil(log2 max(H, W))`` passes of halving steps plus one pass of step 1
   (JFA+1), rows in parallel;
2. **centroids**: ``C_i = sum_p L_pi rho(p) p / sum_p L_pi rho(p)``, all
   at once with ``np.bincount``.

With ``rho = 1`` this is Lloyd's method (evenly spaced points, Deussen et
al.'s stippling, tone then given by dot sizes), started as the survey's
LLOYDSMETHOD is from points uniform over the image.  Weighted (Secord 2002),
the points crowd where the density ``kappa`` is high, started as Secord's
are from rejection sampling (uniform candidate points kept with probability
``kappa(p) / max kappa``, drawn directly from that distribution).  The
weight is ``rho = kappa^2``, not Secord's ``kappa``: the points of a
centroidal Voronoi tessellation of weight ``rho`` settle at a density
proportional to ``rho^(d / (d + 2))``, the square root in the plane
(Gersho's asymptotics of optimal quantisers), so ``kappa^2`` makes the dot
density follow ``kappa`` itself, as the start does, and the relaxation keeps
the tone it starts with.

The grid is the density map resampled so that an average cell has at least
:data:`MIN_CELL_PIXELS` pixels (at most :data:`MAX_SCALE` times the image
per side and :data:`MAX_WORK_PIXELS` pixels in all); at most one point per
:data:`MIN_POINT_PIXELS` grid pixels (of those with a density above 0, when
weighted) is placed.  A cell that receives no weight keeps its centroid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from ...rng import check_random_state

__all__ = ["StippleLayout", "jump_flood", "stipple_points", "working_scale", "CONVERGED",
           "MIN_CELL_PIXELS", "MIN_POINT_PIXELS", "MAX_SCALE", "MAX_WORK_PIXELS"]

#: Grid pixels an average Voronoi cell should have (the grid is enlarged up to that).
MIN_CELL_PIXELS = 12
#: The iterations stop once the points move less than this (image px, on average).
CONVERGED = 0.01
#: At most one point per this many grid pixels.
MIN_POINT_PIXELS = 4
#: The grid is at most this many times the image per side ...
MAX_SCALE = 3.0
#: ... and has at most this many pixels.
MAX_WORK_PIXELS = 4_000_000
# Grids at least this large are flooded with rows in parallel.
_PARALLEL_PIXELS = 200_000
# Longest jump of a repaired labelling; points moving further are flooded anew.
_WARM_REACH = 8


@numba.njit(cache=True, nogil=True, inline="always")
def _jfa_row(sx, sy, src, dst, step, r):
    """One row of a jump-flood pass: each pixel takes the nearest of the seeds
    labelling it and its 8 neighbours ``step`` pixels away."""
    h, w = src.shape
    for c in range(w):
        best = src[r, c]
        bd = np.inf
        if best >= 0:
            bd = (c - sx[best]) ** 2 + (r - sy[best]) ** 2
        for dy in (-step, 0, step):
            rr = r + dy
            if rr < 0 or rr >= h:
                continue
            for dx in (-step, 0, step):
                cc = c + dx
                if cc < 0 or cc >= w:
                    continue
                cand = src[rr, cc]
                if cand < 0 or cand == best:
                    continue
                d = (c - sx[cand]) ** 2 + (r - sy[cand]) ** 2
                if d < bd or (d == bd and cand < best):
                    best = cand
                    bd = d
        dst[r, c] = best


@numba.njit(cache=True, nogil=True, parallel=True)
def _jfa_pass_parallel(sx, sy, src, dst, step):
    for r in numba.prange(src.shape[0]):
        _jfa_row(sx, sy, src, dst, step, r)


@numba.njit(cache=True, nogil=True)
def _jfa_pass(sx, sy, src, dst, step):
    for r in range(src.shape[0]):
        _jfa_row(sx, sy, src, dst, step, r)


@numba.njit(cache=True, nogil=True)
def _plant(sx, sy, labels):
    h, w = labels.shape
    for i in range(len(sx)):
        c = min(w - 1, max(0, int(math.floor(sx[i] + 0.5))))
        r = min(h - 1, max(0, int(math.floor(sy[i] + 0.5))))
        if labels[r, c] < 0 or labels[r, c] >= len(sx) or _closer(sx, sy, i, labels[r, c], c, r):
            labels[r, c] = i


@numba.njit(cache=True, nogil=True)
def _closer(sx, sy, i, j, c, r):
    di = (c - sx[i]) ** 2 + (r - sy[i]) ** 2
    dj = (c - sx[j]) ** 2 + (r - sy[j]) ** 2
    return di < dj or (di == dj and i < j)


def jump_flood(seeds, shape, *, start=None, max_step=None):
    """Nearest-seed labelling of a pixel grid (the discrete Voronoi diagram).

    Parameters
    ----------
    seeds : (N, 2) float ndarray
        ``x, y`` of each seed in grid pixels (pixel ``[r, c]`` at ``x = c, y = r``).
    shape : (int, int)
        ``(H, W)`` of the grid.
    start : (H, W) int32 ndarray, optional, keyword-only
        A labelling of seeds near these (the previous iteration's): the
        flood starts from it (not modified).
    max_step : int, optional, keyword-only
        Largest jump (default: half the grid's longer side, a power of two);
        from a ``start`` whose seeds moved at most ``m`` pixels, a step of
        ``2 m`` or more repairs it.

    Returns
    -------
    (H, W) int32 ndarray
        Index of the (approximately: jump flooding errs on rare pixels)
        nearest seed of each pixel, ties to the lower index; -1 everywhere
        if there is no seed.  Two seeds in one pixel: the second gets none.
    """
    h, w = int(shape[0]), int(shape[1])
    seeds = np.asarray(seeds, np.float64).reshape(-1, 2)
    sx, sy = np.ascontiguousarray(seeds[:, 0]), np.ascontiguousarray(seeds[:, 1])
    a = np.full((h, w), -1, np.int32) if start is None else np.array(start, np.int32)
    if len(seeds) == 0:
        return np.full((h, w), -1, np.int32)
    _plant(sx, sy, a)
    b = np.empty_like(a)
    top = (1 << max(0, math.ceil(math.log2(max(h, w))) - 1)) if max_step is None \
        else min(max(1, int(max_step)), max(h, w))
    step = 1 << int(math.floor(math.log2(top)))
    steps = []
    while step >= 1:
        steps.append(step)
        step //= 2
    steps.append(1)
    flood = _jfa_pass_parallel if h * w >= _PARALLEL_PIXELS else _jfa_pass
    for step in steps:
        flood(sx, sy, a, b, np.int64(step))
        a, b = b, a
    return a


def working_scale(shape, count):
    """Grid scale for ``count`` points on an image of ``shape`` (see the module docstring)."""
    pixels = float(shape[0]) * float(shape[1])
    scale = math.sqrt(MIN_CELL_PIXELS * max(1, count) / pixels)
    return float(min(max(scale, 1.0), MAX_SCALE, max(1.0, math.sqrt(MAX_WORK_PIXELS / pixels))))


@dataclass(frozen=True)
class StippleLayout:
    """Where the stipples go.

    Attributes
    ----------
    points : (N, 2) float32 ndarray
        ``x, y`` in image pixels.
    cell_density : (N,) float32 ndarray
        Mean density over each point's final Voronoi cell.
    cell_area : (N,) float32 ndarray
        Area of each cell, in image pixels.
    displacement : (k,) float64 ndarray
        Mean distance (image pixels) the points moved at each of the ``k``
        iterations run (at most the ones asked for).
    energy : (k,) float64 ndarray
        The energy ``sum rho |p - C|^2`` (grid pixels) of each iteration's
        labelling, before its centroid update.
    labels : (h, w) int32 ndarray
        The final labelling on the working grid.
    scale : float
        Grid pixels per image pixel.
    """

    points: np.ndarray
    cell_density: np.ndarray
    cell_area: np.ndarray
    displacement: np.ndarray
    energy: np.ndarray
    labels: np.ndarray
    scale: float


def _rejection_sample(kappa, count, rng):
    """``count`` grid points distributed as Secord's rejection sampling gives
    them (uniform candidates kept with probability kappa / max kappa at their
    nearest pixel), drawn directly: pixels with probability proportional to
    kappa, then a uniform position within the pixel."""
    h, w = kappa.shape
    p = kappa.ravel() / kappa.sum()
    index = rng.choice(h * w, size=count, p=p)
    r, c = np.divmod(index, w)
    return np.column_stack([c, r]).astype(np.float64) + rng.random((count, 2)) - 0.5


def stipple_points(density, count, *, weighted=True, iterations=20, rng=None, progress=None):
    """Place ``count`` points by Lloyd's method or Secord's weighted Voronoi stippling.

    Parameters
    ----------
    density : (H, W) float ndarray
        ``kappa`` >= 0 (e.g. darkness); not modified.
    count : int
        Points wanted (fewer if the grid is too small, see the module
        docstring; none if the density is 0 everywhere).
    weighted : bool, keyword-only
        True: Secord's density-weighted centroids; False: Lloyd's plain ones.
    iterations : int, keyword-only
        Most Lloyd iterations (labelling + centroid update); they stop
        earlier once the points' mean move is below :data:`CONVERGED`.
    rng : int, numpy.random.Generator or None, keyword-only
        The initial sample.
    progress : callable, optional
        Called as ``progress(i)`` after iteration ``i``.

    Returns
    -------
    StippleLayout
    """
    rng = check_random_state(rng)
    density = np.asarray(density, np.float64)
    h, w = density.shape
    scale = working_scale((h, w), count)
    gh, gw = max(1, round(h * scale)), max(1, round(w * scale))
    sx_, sy_ = gw / w, gh / h               # exact per-axis grid scales
    kappa = density if (gh, gw) == (h, w) else cv2.resize(
        density.astype(np.float32), (gw, gh), interpolation=cv2.INTER_LINEAR).astype(np.float64)
    kappa = np.maximum(kappa, 0.0)
    # At most one point per MIN_POINT_PIXELS pixels of the grid, and of where
    # the points may go.
    support = gh * gw if not weighted else int(np.count_nonzero(kappa))
    count = int(min(count, gh * gw // MIN_POINT_PIXELS, support // MIN_POINT_PIXELS))
    if count <= 0 or kappa.max() <= 0:
        empty = np.zeros(0, np.float32)
        return StippleLayout(np.zeros((0, 2), np.float32), empty, empty, np.zeros(0),
                             np.zeros(0), np.full((gh, gw), -1, np.int32), scale)
    seeds = _rejection_sample(kappa if weighted else np.ones_like(kappa), count, rng)
    # A centroidal Voronoi tessellation of weight rho spaces its points at a
    # density proportional to sqrt(rho) in the plane: weight kappa^2 puts them
    # at a density proportional to kappa.
    weight = (kappa * kappa if weighted else np.ones_like(kappa)).ravel()
    yy, xx = np.divmod(np.arange(gh * gw, dtype=np.float64), gw)
    wx, wy = weight * xx, weight * yy
    wsq = weight * (xx * xx + yy * yy)
    moves, energies = [], []
    labels, reach = None, None
    for it in range(int(iterations)):
        # Once the points move little, the last labelling is repaired with
        # short jumps instead of flooded anew.
        grid = jump_flood(seeds, (gh, gw), start=labels, max_step=reach)
        labels = grid.ravel()
        total = np.bincount(labels, weight, minlength=count)
        mx = np.bincount(labels, wx, minlength=count)
        my = np.bincount(labels, wy, minlength=count)
        # E = sum w |p|^2 - 2 C . sum w p + |C|^2 sum w, per cell, with the old centroids.
        energies.append(float(wsq.sum() - 2 * (seeds[:, 0] @ mx + seeds[:, 1] @ my)
                              + (seeds ** 2).sum(axis=1) @ total))
        has = total > 0
        new = seeds.copy()
        new[has, 0] = mx[has] / total[has]
        new[has, 1] = my[has] / total[has]
        step = np.hypot(new[:, 0] - seeds[:, 0], new[:, 1] - seeds[:, 1])
        moves.append(float(np.hypot((new[:, 0] - seeds[:, 0]) / sx_,
                                    (new[:, 1] - seeds[:, 1]) / sy_).mean()))
        seeds = new
        far = 2.0 * float(step.max()) + 1.0
        labels, reach = (grid, math.ceil(far)) if far <= _WARM_REACH else (None, None)
        if progress is not None:
            progress(it)
        if moves[-1] < CONVERGED:
            break
    labels = jump_flood(seeds, (gh, gw), start=labels, max_step=reach)
    flat = labels.ravel()
    area = np.bincount(flat, minlength=count).astype(np.float64)
    mean = np.bincount(flat, kappa.ravel(), minlength=count) / np.maximum(area, 1)
    points = np.column_stack([(seeds[:, 0] + 0.5) / sx_ - 0.5, (seeds[:, 1] + 0.5) / sy_ - 0.5])
    return StippleLayout(points.astype(np.float32), mean.astype(np.float32),
                         (area / (sx_ * sy_)).astype(np.float32), np.array(moves),
                         np.array(energies), labels, scale)
