"""Re-rendering a finished painting's strokes: larger (for print) and stroke by stroke
(for a time-lapse).

Strokes are vectors, so a painting re-rendered at ``scale`` times its size is
the same painting with more pixels: :func:`scale_strokes` multiplies every
control point and radius, and the renderer's lengths (texture spacing, relief
heights) go up by the same factor, so that textures and lighting slopes keep
their places relative to the strokes.  :func:`replay_frames` draws the strokes
in their drawing order in one pass of :func:`painter.render.raster.render_strokes`
per chunk, each chunk over the canvas and height map the previous one left,
and yields the (lit) canvas after every checkpoint: frame ``k`` is the
painting of the first ``checkpoints[k]`` strokes, and the last frame is the
whole painting, as :func:`painter.render.lit.render_lit` paints it.

What a re-render reproduces is one raster pass with the painting's texture
and lighting parameters (the single-layer painters draw exactly this way, and
the layered painter where its layers have no falloff); per-region styles,
layer falloff and the implicit renderer are not replayed.
"""

from __future__ import annotations

import contextlib
import numbers

import cv2
import numba
import numpy as np

from ..errors import PainterError
from ..strokes import StrokeSet
from .lighting import apply_lighting
from .raster import render_strokes

__all__ = ["scale_strokes", "replay_frames", "render_scaled", "checkpoints_for",
           "replay_options", "RENDER_OPTIONS"]

#: The renderer's parameters a painter's params may hold (the layered painter's
#: style, Litwinowicz's, streamlines'); absent ones keep :func:`replay_frames`'s
#: defaults, which are :func:`render_strokes`'s.
RENDER_OPTIONS = ("bristle", "texture_scale", "brush_height", "stroke_height", "light_azimuth")


def replay_options(params):
    """The keyword arguments of :func:`replay_frames` found in a painter's params.

    Parameters
    ----------
    params : mapping
        A painting's parameters (``ParameterSet.to_dict()``).

    Returns
    -------
    dict
        The :data:`RENDER_OPTIONS` it holds, as floats.
    """
    return {name: float(params[name]) for name in RENDER_OPTIONS
            if isinstance(params.get(name), numbers.Real)
            and not isinstance(params.get(name), bool)}


def _check_scale(scale):
    if isinstance(scale, bool) or not isinstance(scale, numbers.Real) or \
            not np.isfinite(scale) or scale <= 0:
        raise PainterError(f"scale must be a positive finite number, got {scale!r}")
    return float(scale)


def scale_strokes(strokes, scale):
    """The strokes on a canvas ``scale`` times as large.

    Parameters
    ----------
    strokes : StrokeSet
        Not modified.
    scale : float
        > 0.

    Returns
    -------
    StrokeSet
        Points scaled about the canvas corner (pixel ``[row, col]`` is centred
        at ``x = col, y = row``, so ``x' = scale (x + 0.5) - 0.5``: a point keeps
        its place relative to the canvas) and radii times ``scale``, canvas ``round(width * scale) x round(height * scale)``;
        colours, layers and texture seeds unchanged.
    """
    scale = _check_scale(scale)
    # Pixel [row, col] covers x in [col - 0.5, col + 0.5]: scale about the
    # canvas corner (-0.5, -0.5) so a point keeps its place in the picture.
    shift = np.float32((scale - 1.0) / 2.0)
    return StrokeSet(strokes.points * np.float32(scale) + shift, strokes.offsets,
                     strokes.radius * np.float32(scale), strokes.color, strokes.layer,
                     strokes.texture, width=max(1, round(strokes.width * scale)),
                     height=max(1, round(strokes.height * scale)))


def checkpoints_for(n_strokes, frames):
    """At most ``frames`` stroke counts from the first stroke to all of them.

    Parameters
    ----------
    n_strokes : int
        >= 0.
    frames : int
        >= 1.

    Returns
    -------
    (F,) int64 ndarray
        Increasing counts in ``[1, n_strokes]`` ending at ``n_strokes`` (``[0]``
        for no strokes), spaced evenly: every frame adds about as many strokes.
    """
    if isinstance(frames, bool) or not isinstance(frames, numbers.Integral) or frames < 1:
        raise PainterError(f"frames must be a positive integer, got {frames!r}")
    if isinstance(n_strokes, bool) or not isinstance(n_strokes, numbers.Integral) or \
            n_strokes < 0:
        raise PainterError(f"n_strokes must be a non-negative integer, got {n_strokes!r}")
    if n_strokes == 0:
        return np.zeros(1, np.int64)
    counts = np.ceil(np.linspace(0, n_strokes, min(frames, n_strokes) + 1)[1:]).astype(np.int64)
    return np.unique(np.clip(counts, 1, n_strokes))


def _canvas(background, shape):
    h, w = shape
    background = np.asarray(background, np.float32)
    if background.shape == (3,):
        canvas = np.empty((h, w, 3), np.float32)
        canvas[:] = background
        return canvas
    if background.ndim != 3 or background.shape[2] != 3:
        raise PainterError(f"background must be an RGB colour or an (H, W, 3) image, got shape "
                           f"{background.shape}")
    if background.shape[:2] == (h, w):
        return background.copy()
    return cv2.resize(background, (w, h), interpolation=cv2.INTER_LINEAR)


@contextlib.contextmanager
def _numba_threads(count):
    """Run the block's numba kernels on ``count`` threads (None: as they are)."""
    if count is None:
        yield
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(min(count, previous))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


def replay_frames(strokes, *, checkpoints, background, scale=1.0, bristle=0.6,
                  texture_scale=1.0, brush_height=0.5, stroke_height=0.5, light_azimuth=135.0,
                  lighting=True):
    """Yield the painting after each checkpoint, stroke counts in drawing order.

    Parameters
    ----------
    strokes : StrokeSet
        In drawing order, on the painting's canvas (``width x height``).
    checkpoints : sequence of int
        Increasing stroke counts in ``[0, len(strokes)]``.
    background : (3,) sequence of float or (H, W, 3) float32 ndarray
        The bare canvas: a colour, or the ground the strokes were painted on
        (resized to the scaled canvas when its size differs).
    scale : float, optional
        Render ``scale`` times as large (:func:`scale_strokes`); the texture
        spacing and both relief heights scale with it.
    bristle, texture_scale, brush_height, stroke_height : float, optional
        As :func:`render_strokes` (at the painting's own size).
    light_azimuth : float, optional
        Degrees, as :func:`apply_lighting`.
    lighting : bool, optional
        Light each frame's relief (skipped when there is none).

    Yields
    ------
    (H', W', 3) float32 ndarray
        A new array per checkpoint, ``H' = round(height * scale)``.

    Raises
    ------
    PainterError
        For a bad scale, background or checkpoints.
    """
    scale = _check_scale(scale)
    counts = np.asarray(checkpoints, np.int64).reshape(-1)
    n = len(strokes)
    if len(counts) == 0 or np.any(np.diff(counts) <= 0) or counts[0] < 0 or counts[-1] > n:
        raise PainterError(f"checkpoints must increase within [0, {n}], got "
                           f"{counts[:5].tolist()}{'...' if len(counts) > 5 else ''}")
    drawn = strokes if scale == 1.0 else scale_strokes(strokes, scale)
    shape = (drawn.height, drawn.width)
    canvas = _canvas(background, shape)
    height = np.zeros(shape, np.float32)
    options = {"bristle": bristle, "texture_scale": texture_scale * scale,
               "brush_height": brush_height * scale, "stroke_height": stroke_height * scale}
    lit = lighting and (brush_height > 0 or stroke_height > 0)
    # Many small passes: numba's parallel launch per pass costs more than the
    # pass (74 ms against 5 ms for a chunk of a 600 px painting on a busy
    # 2-core machine), so a replay of several checkpoints renders on the
    # calling thread alone; the output does not depend on the thread count.
    threads = 1 if len(counts) > 1 else None
    done = 0
    for count in counts:
        if count > done:
            with _numba_threads(threads):
                canvas, height = render_strokes(drawn.take(np.arange(done, count)),
                                                canvas=canvas, height=height, **options)
            done = int(count)
        yield apply_lighting(canvas, height, azimuth=light_azimuth) if lit else canvas.copy()


def render_scaled(strokes, *, scale, background, **options):
    """The whole painting re-rendered ``scale`` times as large.

    Parameters
    ----------
    strokes : StrokeSet
    scale : float
    background : colour or (H, W, 3) float32 ndarray
    **options
        ``bristle``, ``texture_scale``, ``brush_height``, ``stroke_height``,
        ``light_azimuth``, ``lighting`` of :func:`replay_frames`.

    Returns
    -------
    (H', W', 3) float32 ndarray
    """
    (frame,) = replay_frames(strokes, checkpoints=[len(strokes)], background=background,
                             scale=scale, **options)
    return frame
