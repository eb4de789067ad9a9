"""Bulk solution of the discrete Laplace equation with fixed values.

:func:`diffuse` fills the unknown pixels of any number of channels with the
steady state of the heat equation (Kagaya eq 4.18 for the edge field, eq 4.4
for style propagation), known pixels staying fixed: a cascadic multigrid
(push-pull pyramid as the first guess, then Jacobi sweeps from coarse to
fine with OpenCV filters), never per pixel in Python.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..imageio import resize_area

__all__ = ['diffuse']


_JACOBI = np.array([[0, 0.25, 0], [0.25, 0, 0.25], [0, 0.25, 0]], np.float32)


def _jacobi(values, fixed_values, fixed, iterations):
    for _ in range(iterations):
        values = cv2.filter2D(values, -1, _JACOBI, borderType=cv2.BORDER_REPLICATE)
        np.copyto(values, fixed_values, where=fixed)
    return values


def diffuse(values, fixed, *, iterations=40, min_size=16, full_sweeps=None,
            smooth_size=None):
    """Fill unfixed pixels by solving the discrete Laplace equation.

    Pixels where ``fixed`` is true keep their values (Dirichlet sources); the
    rest satisfy ``Δu = 0`` (the steady state of eq 4.18 / eq 4.4) with
    zero-flux image borders.  Solved by a cascadic multigrid: a pyramid of
    source-weighted averages (push-pull) gives the coarsest solution, which is
    refined level by level with Jacobi sweeps.

    Parameters
    ----------
    values : (H, W) or (H, W, C) float32 ndarray
        Values at the fixed pixels (others are ignored).
    fixed : (H, W) bool ndarray
    iterations : int, optional
        Jacobi sweeps per level up to 128 px; the coarsest level gets four
        times as many, and finer levels proportionally fewer (a cascadic
        multigrid needs fewer sweeps where the start is already smooth).
    min_size : int, optional
        Side length at which the pyramid stops.
    full_sweeps : int, optional
        Sweeps at every level regardless of size (for a close-to-exact
        solve, e.g. in tests against a direct sparse solution).
    smooth_size : int, optional
        Levels larger than this side length are only interpolated from the
        level below (sources re-imposed), without sweeps: for fields known
        to be smooth between large sources, such as propagated styles.

    Returns
    -------
    ndarray of the shape of ``values``, float32.  All zeros if nothing is
    fixed.
    """
    values = np.asarray(values, np.float32)
    fixed = np.asarray(fixed, bool)
    if fixed.shape != values.shape[:2]:
        raise ValueError(f"fixed has shape {fixed.shape}, expected {values.shape[:2]}")
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    squeeze = values.ndim == 2
    if squeeze:
        values = values[..., None]
    if not fixed.any():
        out = np.zeros_like(values)
        return out[..., 0] if squeeze else out
    weight = fixed.astype(np.float32)
    # Push: pyramid of source-weighted values and weights.
    levels = [(values * weight[..., None], weight)]
    while min(levels[-1][1].shape) > min_size:
        wv, w = levels[-1]
        h, wd = w.shape
        size = ((wd + 1) // 2, (h + 1) // 2)
        # An odd side halves inexactly, where OpenCV's area resampling takes
        # at most four channels: resize_area takes any number.
        levels.append((resize_area(wv, size), resize_area(w, size)))
    # Pull: solve coarse to fine, sources fixed at each level.
    solution = None
    finest = len(levels) - 1
    for depth, (wv, w) in enumerate(reversed(levels)):
        if depth == finest:
            known, src = fixed, values
        else:
            known = w > 1e-6
            src = wv / np.maximum(w, 1e-6)[..., None]
        if solution is None:
            mean = src[known].mean(axis=0)
            solution = np.broadcast_to(mean, src.shape).astype(np.float32).copy()
            sweeps = iterations * 4
        else:
            solution = cv2.resize(solution, (w.shape[1], w.shape[0]),
                                  interpolation=cv2.INTER_LINEAR)
            if solution.ndim == 2:
                solution = solution[..., None]
            side = max(w.shape)
            sweeps = iterations if side <= 128 else max(2, iterations * 128 // side)
            if smooth_size is not None and side > smooth_size:
                sweeps = 0
        if full_sweeps is not None:
            sweeps = full_sweeps
        np.copyto(solution, src, where=known[..., None])
        if sweeps:
            solution = _jacobi_channels(solution, src, known, sweeps)
    return solution[..., 0] if squeeze else solution


def _jacobi_channels(solution, src, known, sweeps):
    # cv2.filter2D handles up to 4 channels at once; keep a trailing axis.
    c = solution.shape[2]
    if c == 1:
        out = _jacobi(solution[..., 0], src[..., 0], known, sweeps)
        return out[..., None]
    if c <= 4:
        return _jacobi(solution, src, np.repeat(known[..., None], c, axis=2), sweeps)
    return np.concatenate([_jacobi_channels(solution[..., i:i + 4], src[..., i:i + 4], known,
                                            sweeps) for i in range(0, c, 4)], axis=2)
