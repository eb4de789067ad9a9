"""Painting with evenly spaced streamlines: :func:`paint_streamlines`.

::

    field      the tensor edge field of the photo (strong edges propagated),
               or a designed field (Kagaya's design elements)
    lines      evenly spaced streamlines of it (:mod:`.placement`)
    strokes    every line cut into pieces: tapered ones at both ends, whose
               brush shrinks towards the tips, and in between pieces about
               d_sep long, each coloured from the photo along it (or in the
               ink colour) and thinned where the photo is light (tone)
    render     textured strokes, then the lighting post-process

The raster renderer gives each stroke one radius, so a line's taper is a
staircase of pieces whose radii fall towards its ends; consecutive pieces
share their end point and overlap in their round caps, so the line stays
continuous.
"""

from __future__ import annotations

import time

import numpy as np

from ...errors import StyleError
from ...fields.gradients import luminance
from ...fields.tensor import EdgeField, edge_field
from ...imageio import check_image
from ...render.lit import render_lit
from ...rng import check_random_state, check_seed
from ...strokes.strokeset import StrokeSet
from ..result import CANVAS_COLOR, Painting, Progress
from .params import StreamlineParams
from .placement import INTEGRATORS, evenly_spaced_streamlines

__all__ = ["paint_streamlines", "place_streamlines", "line_strokes", "TAPER_STEPS"]

#: Pieces per tapered end of a line.
TAPER_STEPS = 4
#: Distance between the control points of the strokes, in pixels.
CONTROL_SPACING = 2.0
#: Thinnest brush, as a fraction of the line's (at the tips and for tone 1 on white).
MIN_WIDTH = 0.15


def place_streamlines(field, params, *, rng):
    """The evenly spaced streamlines of ``field`` under ``params``.

    Parameters
    ----------
    field : EdgeField
    params : StreamlineParams
    rng : int or numpy.random.Generator

    Returns
    -------
    points : (P, 2) float32 ndarray
    offsets : (L + 1,) int64 ndarray
        See :func:`~painter.painters.streamlines.placement.evenly_spaced_streamlines`.
    """
    return evenly_spaced_streamlines(
        field.tensor, d_sep=params.d_sep, d_test=params.test_distance,
        step=params.integration_step, integrator=INTEGRATORS[params.integrator],
        min_length=params.min_length, max_length=params.max_length, rng=rng)


def _arc_lengths(points, offsets):
    """Arc length of every point from its line's start, and every line's length."""
    seg = np.zeros(len(points))
    seg[1:] = np.hypot(*np.diff(points.astype(np.float64), axis=0).T)
    seg[offsets[:-1]] = 0.0
    arc = np.cumsum(seg)
    arc -= np.repeat(arc[offsets[:-1]], np.diff(offsets))
    return arc, arc[offsets[1:] - 1]


def line_strokes(image, points, offsets, params, *, rng):
    """Cut streamlines into tapered, coloured brush strokes.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        The photo (colours and tone).
    points : (P, 2) float32 ndarray
    offsets : (L + 1,) int64 ndarray
        The lines, two points or more each.
    params : StreamlineParams
    rng : numpy.random.Generator
        Texture seeds.

    Returns
    -------
    StrokeSet
        Line after line, each from one end to the other, all in layer 0;
        the pieces of one line share its texture seed.
    """
    h, w = image.shape[:2]
    n_lines = len(offsets) - 1
    textures = rng.integers(0, 2 ** 32, size=max(n_lines, 1), dtype=np.uint32)[:n_lines]
    if n_lines == 0:
        return StrokeSet.empty(width=w, height=h)
    counts = np.diff(offsets)
    line_of = np.repeat(np.arange(n_lines), counts)
    arc, length = _arc_lengths(points, offsets)
    taper = np.minimum(params.taper, 0.5 * length)
    # Every segment (point j to j + 1 of one line) gets a piece key from the
    # arc length of its middle: taper steps at both ends, chunks in between.
    seg = np.flatnonzero(np.diff(line_of) == 0)
    mid = 0.5 * (arc[seg] + arc[seg + 1])
    lid = line_of[seg]
    t, total = taper[lid], length[lid]
    chunk = max(2.0 * params.d_sep, 8.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        head = np.where(t > 0, np.floor(mid / (t / TAPER_STEPS)), TAPER_STEPS)
        tail = np.where(t > 0, np.floor((total - mid) / (t / TAPER_STEPS)), TAPER_STEPS)
    body = np.floor(np.maximum(mid - t, 0.0) / chunk)
    key = np.where(head < TAPER_STEPS, head,
                   np.where(tail < TAPER_STEPS, 2 ** 40 - tail, TAPER_STEPS + body))
    # Pieces are runs of equal keys within a line.
    new = np.ones(len(seg), bool)
    new[1:] = (key[1:] != key[:-1]) | (lid[1:] != lid[:-1])
    first = np.flatnonzero(new)
    n_seg = np.diff(np.append(first, len(seg)))
    starts = seg[first]
    n_pts = n_seg + 1
    piece_off = np.zeros(len(first) + 1, np.int64)
    np.cumsum(n_pts, out=piece_off[1:])
    gather = np.repeat(starts - piece_off[:-1], n_pts) + np.arange(piece_off[-1])
    piece_points = points[gather]
    piece_line = lid[first]
    # Radius: the taper profile at the piece's middle, thinned by tone.
    centre = 0.5 * (arc[starts] + arc[starts + n_seg])
    tp = taper[piece_line]
    end_dist = np.minimum(centre, length[piece_line] - centre)
    with np.errstate(divide="ignore", invalid="ignore"):
        profile = np.where(tp > 0, np.clip(end_dist / tp, 0.0, 1.0), 1.0)
    profile = np.maximum(profile, MIN_WIDTH)
    col = np.clip(np.rint(piece_points[:, 0]).astype(np.int64), 0, w - 1)
    row = np.clip(np.rint(piece_points[:, 1]).astype(np.int64), 0, h - 1)
    piece_of = np.repeat(np.arange(len(first)), n_pts)
    counts_f = n_pts.astype(np.float64)[:, None]
    photo = np.zeros((len(first), 3))
    np.add.at(photo, piece_of, image[row, col])
    photo /= counts_f
    if params.tone > 0:
        light = luminance(photo.astype(np.float32).reshape(-1, 1, 3)).ravel()
        profile = profile * np.maximum(1.0 - params.tone * light, MIN_WIDTH)
    radius = np.maximum(0.5 * params.width * profile, 0.25)
    if params.color_source == 0:
        rgb = photo
    else:
        rgb = np.broadcast_to([params.ink_red, params.ink_green, params.ink_blue],
                              (len(first), 3))
    color = np.concatenate([rgb, np.full((len(first), 1), params.opacity)], axis=1)
    # Control points about CONTROL_SPACING apart (the spline smooths between
    # them), each piece keeping both its end points.
    every = max(1, int(round(CONTROL_SPACING / params.integration_step)))
    local = np.arange(piece_off[-1]) - np.repeat(piece_off[:-1], n_pts)
    keep = (local % every == 0) | (local == np.repeat(n_pts - 1, n_pts))
    kept_off = np.zeros_like(piece_off)
    np.cumsum(np.bincount(piece_of[keep], minlength=len(first)), out=kept_off[1:])
    return StrokeSet(piece_points[keep], kept_off, radius, color, np.zeros(len(first)),
                     textures[piece_line], width=w, height=h)


def paint_streamlines(image, params=None, *, seed, field=None, lighting=True, progress=None):
    """Paint an image with evenly spaced streamlines of its edge field.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    params : StreamlineParams, optional
        Default :class:`StreamlineParams()`.
    seed : int
        Seed of every random choice; the same seed and inputs give the same
        painting, byte for byte.
    field : EdgeField, optional
        The field the lines follow, e.g. a designed one
        (:func:`painter.fields.design.design_field`, as the studio's field
        designer makes it); default the photo's tensor edge field,
        ``edge_field(image, sigma=params.field_blur)``.  A field that vanishes
        everywhere (a flat photo) is replaced by a horizontal one.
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
        For parameters that are not a :class:`StreamlineParams`, or a field
        that is not an EdgeField of the image's size.
    PaintingCancelled
        If ``progress`` raised.
    """
    start = time.perf_counter()
    image = check_image(image)
    if params is None:
        params = StreamlineParams()
    if not isinstance(params, StreamlineParams):
        raise StyleError(f"params must be StreamlineParams, got {type(params).__name__}")
    h, w = image.shape[:2]
    if field is not None and (not isinstance(field, EdgeField)
                              or tuple(field.shape) != (h, w)):
        got = (f"an EdgeField of shape {tuple(field.shape)}" if isinstance(field, EdgeField)
               else type(field).__name__)
        raise StyleError(f"field must be an EdgeField of the image's shape {(h, w)}, got "
                         f"{got}", field="field")
    seed = check_seed(seed)
    rng = check_random_state(seed)
    report = Progress(progress, 5)
    timings = {}
    report("edge field", 0)
    t0 = time.perf_counter()
    if field is None:
        field = edge_field(image, sigma=params.field_blur)
    if not np.any(field.tensor):
        # No direction anywhere (a flat photo): horizontal lines, not a bare canvas.
        flat = np.zeros((h, w, 2), np.float32)
        flat[..., 0] = 1.0
        field = EdgeField(tensor=flat, strong=np.zeros((h, w), bool))
    timings["field"] = time.perf_counter() - t0
    report("streamlines")
    t0 = time.perf_counter()
    points, offsets = place_streamlines(field, params, rng=rng)
    timings["lines"] = time.perf_counter() - t0
    report("strokes")
    t0 = time.perf_counter()
    strokes = line_strokes(image, points, offsets, params, rng=rng)
    timings["strokes"] = time.perf_counter() - t0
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
                    timings=timings, style=params, seed=seed, ordering=None)
