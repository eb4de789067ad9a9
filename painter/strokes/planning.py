"""Stroke planning for one layer of Hertzmann's multi-layer painter.

PAINT (seed 001; Hertzmann 1998) for brush radius R: lay a grid of spacing
``g = f_g · R`` over the canvas; the colour error of a cell is measured as in
Hertzmann's code (``Painter.doLayer``): the Euclidean RGB distances (0-255)
between the painting so far and the layer's blurred reference, summed over
the ``(2⌊g/2⌋ + 1)²`` pixels around the cell's grid point, compared with
``T · g²``.  Where it exceeds T (every cell on the first layer) a stroke
starts at the cell's largest-error pixel and is traced along the image
gradient or the edge field (:mod:`painter.tracing`).  Following Kagaya (seed
002, §5.2) the bottom layer seeds at cell centres, seeds are jittered by
``j_pos`` times the grid spacing, and colours are shifted and jittered
(:mod:`painter.color`).

All cells of a layer are evaluated at once with array reshapes; there is no
Python loop over cells or strokes.
"""

from __future__ import annotations

import numba
import numpy as np

from .color import color_noise, stroke_colors
from .strokeset import StrokeSet
from .tracing import trace_strokes

__all__ = ["cell_errors", "plan_layer", "max_stroke_count"]


def max_stroke_count(shape, *, stroke_size, grid_factor, layers):
    """The most strokes :func:`plan_layer` can seed on an image, over all layers.

    One stroke per grid cell per layer at most: layer ``i``'s cells are
    ``max(1, round(grid_factor * stroke_size / 2^(i + 1)))`` pixels wide.
    With per-region styles pass the smallest ``stroke_size`` and
    ``grid_factor`` and the largest ``layers`` of any region.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the working image.
    stroke_size, grid_factor : float
        Positive.
    layers : int
        Positive.

    Returns
    -------
    int
        An upper bound (no threshold is applied), as a Python int.

    Examples
    --------
    >>> max_stroke_count((100, 200), stroke_size=8, grid_factor=0.5, layers=2)
    25000
    """
    h, w = (int(v) for v in shape)
    if h < 1 or w < 1:
        raise ValueError(f"shape must be two positive sizes, got {shape!r}")
    if not (stroke_size > 0 and grid_factor > 0 and int(layers) >= 1):
        raise ValueError(f"stroke_size, grid_factor and layers must be positive, got "
                         f"{stroke_size!r}, {grid_factor!r}, {layers!r}")
    total = 0
    for layer in range(int(layers)):
        grid = max(1, int(round(grid_factor * stroke_size * 0.5 ** (layer + 1))))
        total += (-(-h // grid)) * (-(-w // grid))
    return total


@numba.njit(cache=True, nogil=True, parallel=True)
def _block_errors(canvas, reference, origins, sizes, mean, worst):
    h, w = canvas.shape[:2]
    for k in numba.prange(len(sizes)):
        r0 = origins[k, 0]
        c0 = origins[k, 1]
        r1 = min(r0 + sizes[k], h)
        c1 = min(c0 + sizes[k], w)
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
        mean[k] = 255.0 * total / ((r1 - r0) * (c1 - c0))
        worst[k, 0] = br
        worst[k, 1] = bc


def block_errors(canvas, reference, origins, sizes):
    """Mean and worst pixel of the colour error over square blocks.

    The error of a pixel is the Euclidean RGB distance between the painting
    and the reference, on Hertzmann's 0-255 scale.

    Parameters
    ----------
    canvas, reference : (H, W, 3) float32 ndarray
    origins : (K, 2) int64 ndarray
        ``(row, col)`` of each block's top-left pixel, inside the image.
    sizes : (K,) int64 ndarray
        Side of each block in pixels (>= 1); blocks are cut at the border.

    Returns
    -------
    mean : (K,) float32 ndarray
        Mean error per block over its pixels inside the image.
    worst : (K, 2) int64 ndarray
        ``(row, col)`` of the largest error in each block (the first on ties).
    """
    if canvas.shape != reference.shape:
        raise ValueError(f"canvas {canvas.shape} and reference {reference.shape} differ in shape")
    origins = np.ascontiguousarray(origins, np.int64).reshape(-1, 2)
    sizes = np.ascontiguousarray(sizes, np.int64)
    if len(sizes) and sizes.min() < 1:
        raise ValueError(f"block sizes must be >= 1, got {sizes.min()}")
    mean = np.empty(len(sizes), np.float32)
    worst = np.empty((len(sizes), 2), np.int64)
    _block_errors(np.ascontiguousarray(canvas, np.float32),
                  np.ascontiguousarray(reference, np.float32), origins, sizes, mean, worst)
    return mean, worst


def cell_errors(canvas, reference, grid):
    """Mean and worst pixel of the colour error over a regular grid of cells.

    Parameters
    ----------
    canvas, reference : (H, W, 3) float32 ndarray
    grid : int
        Cell side in pixels (>= 1).

    Returns
    -------
    mean : (ny, nx) float32 ndarray
        Mean error per cell (partial cells at the border average their own
        pixels only), 0-255 scale.
    worst : (ny, nx, 2) int64 ndarray
        ``(row, col)`` of the largest error in each cell.
    """
    if grid < 1:
        raise ValueError(f"grid must be >= 1, got {grid}")
    h, w = canvas.shape[:2]
    ny, nx = -(-h // grid), -(-w // grid)
    origins = np.stack(np.meshgrid(np.arange(ny) * grid, np.arange(nx) * grid,
                                   indexing="ij"), -1).reshape(-1, 2)
    mean, worst = block_errors(canvas, reference, origins, np.full(len(origins), grid))
    return mean.reshape(ny, nx), worst.reshape(ny, nx, 2)


def _on_lattice(start, grid, spacing):
    """Whether the cells starting at ``start`` (pixels, size ``grid``) contain
    a multiple of the local lattice ``spacing``: thins a fine grid of cells to
    the local seed density."""
    return np.floor((start + grid - 1e-6) / spacing) > np.floor((start - 1e-6) / spacing)


def cell_error(mean, size, spacing):
    """Hertzmann's cell error from the mean pixel error of a cell.

    The code sums the pixel errors over a ``size²`` block and compares the
    sum with ``T · spacing²``; a block cut by the image border is counted as
    if its missing pixels had the block's mean error, so border cells are
    not starved of strokes.

    Parameters
    ----------
    mean : (K,) float32 ndarray
        Mean pixel error over the block's pixels inside the image.
    size, spacing : (K,) int ndarray
        Block side (``2⌊g/2⌋ + 1``) and grid spacing ``g``.

    Returns
    -------
    (K,) float32 ndarray, comparable with T.
    """
    return (mean * (size.astype(np.float32) / spacing) ** 2).astype(np.float32)


def plan_layer(reference, canvas, tensor, *, layer, style_map, rng, labels=None,
               gradient=None, grid=None, covered=None, return_state=False):
    """Plan the strokes of one layer (not yet ordered or rendered).

    Parameters
    ----------
    reference : (H, W, 3) float32 ndarray
        The layer's blurred reference image.
    canvas : (H, W, 3) float32 ndarray
        The painting so far.
    tensor : (H, W, 2) float32 ndarray
        Edge tensor field (:attr:`painter.fields.tensor.EdgeField.tensor`).
    gradient : (H, W, 2) float32 ndarray, optional
        Edge tensor of the reference's own Sobel gradient, followed by the
        strokes whose ``direction_source`` is 1; without it every stroke
        follows ``tensor``.
    layer : int
        Layer index (0 = bottom, largest brush): the brush radius at a pixel
        is ``stroke_size / 2^(layer + 1)`` and only pixels whose ``layers``
        exceed ``layer`` are painted.
    style_map : StyleMap
        Parameters, constant or per pixel; each stroke reads them at its seed.
    rng : numpy.random.Generator
    labels : (H, W) int32 ndarray, optional
        Region map that strokes may not leave.
    grid : int, optional
        Side of the finest cells in pixels; by default
        ``grid_factor · stroke_size / 2^(layer + 1)`` at its minimum over the
        style map.  A video keeps it fixed over time (its spatial binning).
    covered : (H, W) bool ndarray, optional
        Pixels already covered by strokes (a video's stroke image, seed 002
        eq 5.1): a cell whose seed falls on one gets no stroke.
    return_state : bool, optional
        Also return what a video needs to keep the strokes alive.

    Returns
    -------
    strokes : StrokeSet
        Strokes in scanline order of their cells.
    params : dict of str to (N,) ndarray
        Style parameters at each stroke's seed (for the renderer).
    state : dict of str to ndarray
        Only with ``return_state``: ``seed`` (N, 2) float32, the jittered
        seed points, and ``noise`` (N, 6) float32, the colour jitter's random
        numbers (:func:`painter.strokes.color.stroke_colors`).
    """
    h, w = reference.shape[:2]
    scale = 0.5 ** (layer + 1)
    # Cells of the finest local spacing tile the canvas; where the style asks
    # for a coarser grid only the cells on that coarser lattice stay, and
    # each measures its error over its own (local) cell size.
    spacing_min = style_map.min("grid_factor") * style_map.min("stroke_size") * scale
    if grid is None:
        grid = max(1, int(round(spacing_min)))
    grid = int(grid)
    ny, nx = -(-h // grid), -(-w // grid)
    origin = np.stack(np.meshgrid(np.arange(ny) * grid, np.arange(nx) * grid,
                                  indexing="ij"), -1)
    if style_map.is_uniform():
        local = np.full((ny, nx), grid, np.int64)
        keep = np.ones((ny, nx), bool)
        layers = np.full((ny, nx), style_map.max("layers"))
    else:
        probe = np.minimum(origin + grid // 2, (h - 1, w - 1))
        cell = style_map.sample(probe[..., 0].ravel(), probe[..., 1].ravel(),
                                names=("grid_factor", "stroke_size", "layers"))
        local = np.maximum(1, np.rint(cell["grid_factor"] * cell["stroke_size"] * scale))
        local = local.reshape(ny, nx).astype(np.int64)
        keep = (_on_lattice(origin[..., 0], grid, local)
                & _on_lattice(origin[..., 1], grid, local))
        layers = cell["layers"].reshape(ny, nx)
    keep &= layers > layer
    origin, local = origin[keep], local[keep]
    centre = np.minimum(origin + local[:, None] // 2, (h - 1, w - 1))
    if layer == 0:
        seeds = centre
    else:
        # Hertzmann's cell: the (2⌊g/2⌋+1)² pixels around the grid point.
        size = 2 * (local // 2) + 1
        mean, worst = block_errors(canvas, reference, centre - local[:, None] // 2, size)
        error = cell_error(mean, size, local)
        threshold = style_map.sample(centre[:, 0], centre[:, 1], names=("threshold",))["threshold"]
        chosen = error > threshold
        seeds, local = worst[chosen], local[chosen]
    if covered is not None:
        free = ~np.asarray(covered, bool)[seeds[:, 0], seeds[:, 1]]
        seeds, local = seeds[free], local[free]
    seeds = seeds[:, ::-1].astype(np.float32)
    spacing = local.astype(np.float32)
    n = len(seeds)
    if n == 0:
        empty = StrokeSet.empty(width=w, height=h)
        if return_state:
            return empty, {}, {"seed": np.zeros((0, 2), np.float32),
                               "noise": np.zeros((0, 6), np.float32)}
        return empty, {}
    # Parameters come from the cell's seed; position jitter may not carry a
    # seed into another region (it would paint there in this style).
    cell_pix = np.rint(seeds).astype(np.int64)
    params = style_map.sample(cell_pix[:, 1], cell_pix[:, 0])
    jitter = rng.uniform(-0.5, 0.5, size=(n, 2)).astype(np.float32)
    moved = seeds + jitter * (params["jitter_position"] * spacing)[:, None]
    moved[:, 0] = np.clip(moved[:, 0], 0, w - 1)
    moved[:, 1] = np.clip(moved[:, 1], 0, h - 1)
    pix = np.rint(moved).astype(np.int64)
    if labels is not None:
        stay = labels[pix[:, 1], pix[:, 0]] == labels[cell_pix[:, 1], cell_pix[:, 0]]
        moved[~stay] = seeds[~stay]
        pix[~stay] = cell_pix[~stay]
    seeds = moved
    radius = np.maximum(0.5, params["stroke_size"] * scale).astype(np.float32)
    base = reference[pix[:, 1], pix[:, 0]]
    noise = color_noise(rng, n)
    colors = stroke_colors(
        base, rng=rng, noise=noise, shift_hue=params["shift_hue"],
        shift_saturation=params["shift_saturation"], shift_value=params["shift_value"],
        jitter_hue=params["jitter_hue"], jitter_saturation=params["jitter_saturation"],
        jitter_value=params["jitter_value"], jitter_rgb=params["jitter_rgb"])
    texture = rng.integers(0, 2**32, size=n, dtype=np.uint32)
    max_len = params["max_length"]
    min_len = np.minimum(params["min_length"], max_len)
    points, offsets = trace_strokes(
        seeds, colors, radius, reference=reference, canvas=canvas, tensor=tensor,
        min_length=min_len, max_length=max_len,
        curvature_filter=params["curvature_filter"], labels=labels, gradient=gradient,
        use_gradient=(params["direction_source"] == 1) & (gradient is not None), blank=layer == 0)
    rgba = np.concatenate([colors, params["opacity"][:, None].astype(np.float32)], axis=1)
    strokes = StrokeSet(points, offsets, radius, rgba, np.full(n, layer, np.int16), texture,
                        width=w, height=h)
    if return_state:
        return strokes, params, {"seed": seeds, "noise": noise}
    return strokes, params
