"""Litwinowicz's short-stroke painter (1997): :func:`paint_litwinowicz`.

As Hertzmann's survey (seed 001) describes it::

    field      orientation of every pixel: the normal of the blurred photo's
               gradient (a base angle where the photo is flat), or the
               tensor edge field with strong edges propagated
    grid       one stroke centre per cell of a grid, randomly displaced
    strokes    each stroke's colour from the photo at its centre, perturbed
               in RGB and intensity; its angle from the field, perturbed;
               its line grown from the centre both ways and clipped where
               it would cross an edge (:mod:`.clipping`)
    order      random (or any ordering rule)
    render     textured strokes, then the lighting post-process

The result is one layer of straight, short strokes of one brush.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...errors import StyleError
from ...fields.gradients import blur, luminance, sobel_gradients
from ...fields.tensor import edge_field
from ...imageio import check_image
from ...order.rules import (
    order_strokes,
    ordering_salience,
    parse_ordering,
    stroke_salience,
)
from ...render.lit import render_lit
from ...rng import check_random_state, check_seed
from ...strokes.strokeset import StrokeSet
from ..result import CANVAS_COLOR, Painting, Progress
from .clipping import clip_strokes
from .params import LitwinowiczParams

__all__ = ["paint_litwinowicz", "plan_strokes", "stroke_directions", "edge_magnitude",
           "grid_centres"]

#: Gradient magnitude (intensity per pixel) below which the photo counts as flat
#: and a stroke takes the base angle.
FLAT_GRADIENT = 1e-3

# Random numbers drawn per stroke, whatever the parameters (so that changing
# one parameter does not reshuffle the others): x, y, angle, length, r, g, b,
# intensity.
_DRAWS = 8


def edge_magnitude(image, *, sigma):
    """Sobel gradient magnitude of the blurred luminance.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    sigma : float
        Gaussian blur before the Sobel filter, in pixels.

    Returns
    -------
    (H, W) float32 ndarray
        Intensity per pixel.
    """
    gx, gy = sobel_gradients(blur(luminance(image), sigma))
    return np.sqrt(gx * gx + gy * gy)


def stroke_directions(image, params):
    """Unit stroke direction per pixel and where it is defined.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    params : LitwinowiczParams

    Returns
    -------
    directions : (H, W, 2) float32 ndarray
        ``(dx, dy)``; zero where the field gives no direction.
    """
    if params.direction_source == 0:
        gx, gy = sobel_gradients(blur(luminance(image), params.field_blur))
        mag = np.sqrt(gx * gx + gy * gy)
        # The normal of the gradient: (-gy, gx) / |g|, along the edge.
        inv = np.divide(1.0, mag, out=np.zeros_like(mag), where=mag > FLAT_GRADIENT)
        return np.stack([-gy * inv, gx * inv], axis=-1).astype(np.float32)
    return edge_field(image, sigma=params.field_blur).directions()


def grid_centres(shape, spacing):
    """Centres of the cells of a grid over the canvas.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the canvas.
    spacing : float
        Grid spacing in pixels.

    Returns
    -------
    (N, 2) float64 ndarray
        ``(x, y)`` inside the canvas, row by row: ``ceil(H / spacing) *
        ceil(W / spacing)`` centres.
    """
    h, w = shape
    # ceil(side / spacing) cells along each side; the last may hang over.
    xs = np.minimum((np.arange(math.ceil(w / spacing)) + 0.5) * spacing - 0.5, w - 1)
    ys = np.minimum((np.arange(math.ceil(h / spacing)) + 0.5) * spacing - 0.5, h - 1)
    gy, gx = np.meshgrid(ys, xs, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def plan_strokes(image, params, *, rng, directions=None):
    """Litwinowicz's strokes of an image, unordered.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1].  Not modified.
    params : LitwinowiczParams
    rng : int or numpy.random.Generator
    directions : (H, W, 2) float32 ndarray, optional
        The per-pixel directions (default :func:`stroke_directions`).

    Returns
    -------
    StrokeSet
        Two-point (or, clipped to nothing, one-point) straight strokes.
    """
    rng = check_random_state(rng)
    h, w = image.shape[:2]
    if directions is None:
        directions = stroke_directions(image, params)
    centres = grid_centres((h, w), params.spacing)
    n = len(centres)
    draws = rng.uniform(-0.5, 0.5, size=(n, _DRAWS))
    centres = centres + draws[:, :2] * (params.jitter_position * params.spacing)
    centres = np.clip(centres, 0, [w - 1, h - 1]).astype(np.float32)
    col = np.rint(centres[:, 0]).astype(np.int64)
    row = np.rint(centres[:, 1]).astype(np.int64)
    field = directions[row, col]
    base = np.radians(params.base_angle)
    flat = np.hypot(field[:, 0], field[:, 1]) == 0
    angle = np.where(flat, base, np.arctan2(-field[:, 1], field[:, 0]))
    angle = angle + np.radians(params.angle_jitter) * 2.0 * draws[:, 2]
    # Angles are counter-clockwise on screen, where y points down.
    unit = np.stack([np.cos(angle), -np.sin(angle)], axis=1).astype(np.float32)
    half = 0.5 * params.stroke_length * np.maximum(
        0.0, 1.0 + params.length_jitter * 2.0 * draws[:, 3])
    magnitude = edge_magnitude(image, sigma=params.edge_blur)
    ends = clip_strokes(centres, unit, half, magnitude, threshold=params.edge_threshold,
                        clip=bool(params.clip_edges))
    dab = np.all(ends[:, 0] == ends[:, 1], axis=1)
    lengths = np.where(dab, 1, 2)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=offsets[1:])
    keep = np.ones((n, 2), bool)
    keep[dab, 1] = False
    points = ends[keep]
    rgb = image[row, col]
    scale = 1.0 + params.jitter_intensity * 2.0 * draws[:, 7:8]
    rgb = np.clip(rgb * scale + params.jitter_rgb * 2.0 * draws[:, 4:7], 0.0, 1.0)
    color = np.concatenate([rgb, np.full((n, 1), params.opacity)], axis=1)
    texture = rng.integers(0, 2 ** 32, size=n, dtype=np.uint32)
    return StrokeSet(points, offsets, np.full(n, params.brush_radius), color,
                     np.zeros(n), texture, width=w, height=h)


def paint_litwinowicz(image, params=None, *, seed, ordering="random", lighting=True,
                      progress=None):
    """Paint an image with Litwinowicz's short, edge-clipped strokes.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    params : LitwinowiczParams, optional
        Default :class:`LitwinowiczParams()`.
    seed : int
        Seed of every random choice; the same seed and inputs give the same
        painting, byte for byte.
    ordering : str or Ordering, optional
        Drawing order of the strokes (Litwinowicz's is random; see
        :func:`painter.order.rules.parse_ordering`).
        ``"salience"`` measures the image's salience once and draws the least
        salient strokes first (:func:`painter.order.rules.ordering_salience`).
    lighting : bool, optional
        Apply the lighting post-process (it also needs a non-zero brush or
        stroke height).
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it cancels.

    Returns
    -------
    Painting

    Raises
    ------
    StyleError
        For parameters that are not a :class:`LitwinowiczParams`.
    PaintingCancelled
        If ``progress`` raised.
    """
    start = time.perf_counter()
    image = check_image(image)
    if params is None:
        params = LitwinowiczParams()
    if not isinstance(params, LitwinowiczParams):
        raise StyleError(f"params must be LitwinowiczParams, got {type(params).__name__}")
    seed = check_seed(seed)
    ordering = parse_ordering(ordering)
    h, w = image.shape[:2]
    report = Progress(progress, 5)
    report("orientation field", 0)
    rng = check_random_state(seed)
    timings = {}
    t0 = time.perf_counter()
    directions = stroke_directions(image, params)
    timings["field"] = time.perf_counter() - t0
    report("strokes")
    t0 = time.perf_counter()
    strokes = plan_strokes(image, params, rng=rng, directions=directions)
    timings["strokes"] = time.perf_counter() - t0
    report("ordering")
    t0 = time.perf_counter()
    salience_map = ordering_salience(image, ordering)   # None unless "salience"
    keys = (None if salience_map is None
            else stroke_salience(strokes.points, strokes.offsets, salience_map))
    strokes = strokes.take(order_strokes(strokes.color, ordering, rng=rng, salience=keys))
    timings["order"] = time.perf_counter() - t0
    report("rendering")
    canvas, unlit, height, render_timings = render_lit(
        strokes, (h, w), background=CANVAS_COLOR, bristle=params.bristle,
        texture_scale=params.texture_scale, brush_height=params.brush_height,
        stroke_height=params.stroke_height, light_azimuth=params.light_azimuth,
        lighting=lighting)
    timings.update(render_timings)
    report("lighting")
    report("done")
    timings["total"] = time.perf_counter() - start
    return Painting(canvas=canvas, unlit=unlit, height=height, strokes=strokes,
                    timings=timings, style=params, seed=seed, ordering=ordering)
