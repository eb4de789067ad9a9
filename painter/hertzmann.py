"""Stroke planning for one layer of Hertzmann's multi-layer painter.

PAINT (seed 001; Hertzmann 1998) for brush radius R: lay a grid of spacing
``f_g · R`` over the canvas; in every cell whose mean colour error between the
painting so far and the layer's blurred reference exceeds T (every cell on the
first layer), start a stroke at the cell's worst pixel and trace it along the
edge field (:mod:`painter.tracing`).  Following Kagaya (seed 002, §5.2) the
bottom layer seeds at cell centres, seeds are jittered by ``j_pos`` times the
grid spacing, and colours are shifted and jittered (:mod:`painter.color`).

All cells of a layer are evaluated at once with array reshapes; there is no
Python loop over cells or strokes.
"""

from __future__ import annotations

import numba
import numpy as np

from .color import stroke_colors
from .strokes import StrokeSet
from .tracing import trace_strokes

__all__ = ["cell_errors", "plan_layer"]


@numba.njit(cache=True, parallel=True)
def _cell_errors(canvas, reference, grid, mean, worst):
    h, w = canvas.shape[:2]
    ny, nx = mean.shape
    for cy in numba.prange(ny):
        r0 = cy * grid
        r1 = min(r0 + grid, h)
        for cx in range(nx):
            c0 = cx * grid
            c1 = min(c0 + grid, w)
            total = 0.0
            best = -1.0
            br = r0
            bc = c0
            for r in range(r0, r1):
                for c in range(c0, c1):
                    d0 = canvas[r, c, 0] - reference[r, c, 0]
                    d1 = canvas[r, c, 1] - reference[r, c, 1]
                    d2 = canvas[r, c, 2] - reference[r, c, 2]
                    d = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                    total += d
                    if d > best:
                        best = d
                        br = r
                        bc = c
            mean[cy, cx] = 255.0 * total / ((r1 - r0) * (c1 - c0))
            worst[cy, cx, 0] = br
            worst[cy, cx, 1] = bc


def cell_errors(canvas, reference, grid):
    """Mean and worst pixel of the colour error over grid cells.

    The error of a pixel is the Euclidean RGB distance between the painting
    and the reference, on Hertzmann's 0-255 scale.

    Parameters
    ----------
    canvas, reference : (H, W, 3) float32 ndarray
    grid : int
        Cell side in pixels (>= 1).

    Returns
    -------
    mean : (ny, nx) float32 ndarray
        Mean error per cell (partial cells at the border average their own
        pixels only).
    worst : (ny, nx, 2) int64 ndarray
        ``(row, col)`` of the largest error in each cell (the first one on ties).
    """
    if grid < 1:
        raise ValueError(f"grid must be >= 1, got {grid}")
    if canvas.shape != reference.shape:
        raise ValueError(f"canvas {canvas.shape} and reference {reference.shape} differ in shape")
    h, w = canvas.shape[:2]
    ny, nx = -(-h // grid), -(-w // grid)
    mean = np.empty((ny, nx), np.float32)
    worst = np.empty((ny, nx, 2), np.int64)
    _cell_errors(np.ascontiguousarray(canvas, np.float32),
                 np.ascontiguousarray(reference, np.float32), int(grid), mean, worst)
    return mean, worst


def plan_layer(reference, canvas, tensor, *, radius, style, layer, first, rng,
               labels=None):
    """Plan the strokes of one layer (not yet ordered or rendered).

    Parameters
    ----------
    reference : (H, W, 3) float32 ndarray
        The layer's blurred reference image.
    canvas : (H, W, 3) float32 ndarray
        The painting so far.
    tensor : (H, W, 2) float32 ndarray
        Edge tensor field (:attr:`painter.fields.EdgeField.tensor`).
    radius : float
        Brush radius of the layer in pixels.
    style : Style
    layer : int
        Layer index stored in the strokes.
    first : bool
        Whether this is the bottom layer (every cell is painted).
    rng : numpy.random.Generator
    labels : (H, W) int32 ndarray, optional
        Region map that strokes may not leave.

    Returns
    -------
    StrokeSet
        Strokes in scanline order of their cells.
    """
    h, w = reference.shape[:2]
    grid = max(1, int(round(style.grid_factor * radius)))
    mean, worst = cell_errors(canvas, reference, grid)
    if first:
        ny, nx = mean.shape
        rows = np.minimum(np.arange(ny) * grid + grid // 2, h - 1)
        cols = np.minimum(np.arange(nx) * grid + grid // 2, w - 1)
        seeds = np.stack(np.broadcast_arrays(cols[None, :], rows[:, None]), -1).reshape(-1, 2)
    else:
        chosen = mean > style.threshold
        seeds = worst[chosen][:, ::-1]
    n = len(seeds)
    if n == 0:
        return StrokeSet.empty(width=w, height=h)
    seeds = seeds.astype(np.float32)
    jitter = rng.uniform(-0.5, 0.5, size=(n, 2)).astype(np.float32)
    seeds += jitter * (style.jitter_position * grid)
    seeds[:, 0] = np.clip(seeds[:, 0], 0, w - 1)
    seeds[:, 1] = np.clip(seeds[:, 1], 0, h - 1)
    pix = np.rint(seeds).astype(np.int64)
    base = reference[pix[:, 1], pix[:, 0]]
    colors = stroke_colors(
        base, rng=rng, shift_hue=style.shift_hue, shift_saturation=style.shift_saturation,
        shift_value=style.shift_value, jitter_hue=style.jitter_hue,
        jitter_saturation=style.jitter_saturation, jitter_value=style.jitter_value,
        jitter_rgb=style.jitter_rgb)
    texture = rng.integers(0, 2**32, size=n, dtype=np.uint32)
    points, offsets = trace_strokes(
        seeds, colors, radius, reference=reference, canvas=canvas, tensor=tensor,
        min_length=style.min_length, max_length=style.max_length,
        curvature_filter=style.curvature_filter, labels=labels)
    rgba = np.concatenate([colors, np.full((n, 1), style.opacity, np.float32)], axis=1)
    return StrokeSet(points, offsets, np.full(n, radius, np.float32), rgba,
                     np.full(n, layer, np.int16), texture, width=w, height=h)
