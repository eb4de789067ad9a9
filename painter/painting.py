"""The painting pipeline: :func:`paint` and its result :class:`Painting`.

Per layer, from the largest brush to the smallest (Hertzmann 1998; Kagaya
seed 002, ch. 5)::

    reference  blur the photo with σ = f_σ · R
    field      tensor edge field of the reference, strong edges propagated
    strokes    grid seeds where the error exceeds T, traced along the field
    order      sort within the layer (random, RGB or HSV rules)
    render     textured B-spline strokes onto the canvas and the height map

then the lighting post-process shades the canvas with the height map.
"""

from __future__ import annotations

import time

import numpy as np

from .errors import PainterError, PaintingCancelled
from .fields import blur, edge_field
from .hertzmann import plan_layer
from .imageio import encode_png
from .lighting import apply_lighting
from .ordering import order_strokes, parse_ordering
from .render import render_strokes
from .strokes import StrokeSet
from .style import Style
from .svg import strokes_to_svg

__all__ = ["Painting", "paint", "CANVAS_COLOR"]

#: Colour of the bare canvas before the first stroke (white, as in Kagaya).
CANVAS_COLOR = (1.0, 1.0, 1.0)


class Painting:
    """The result of :func:`paint`.

    Attributes
    ----------
    canvas : (H, W, 3) float32 ndarray
        The final painting (lit, if lighting was applied).
    unlit : (H, W, 3) float32 ndarray
        The painting before lighting.
    height : (H, W) float32 ndarray
        Paint height map written by the renderer.
    strokes : StrokeSet
        All strokes in drawing order.
    timings : dict of str to float
        Seconds spent per stage (``reference``, ``field``, ``strokes``,
        ``order``, ``render``, ``lighting``, ``total``).
    style : Style
    seed : int
    ordering : Ordering
    """

    def __init__(self, *, canvas, unlit, height, strokes, timings, style, seed, ordering):
        self.canvas = canvas
        self.unlit = unlit
        self.height = height
        self.strokes = strokes
        self.timings = timings
        self.style = style
        self.seed = seed
        self.ordering = ordering

    def to_png(self):
        """PNG bytes of :attr:`canvas` (deterministic)."""
        return encode_png(self.canvas)

    def to_svg(self):
        """SVG text with one path per stroke (unlit colours)."""
        return strokes_to_svg(self.strokes, background=CANVAS_COLOR)

    def strokes_json(self):
        """Stroke list as versioned JSON text (see :mod:`painter.strokes`)."""
        return self.strokes.to_json()

    def __repr__(self):
        h, w = self.canvas.shape[:2]
        return f"Painting({w}x{h}, {len(self.strokes)} strokes, seed={self.seed})"


class _Progress:
    """Calls the user's progress callback and turns an exception into a cancel."""

    def __init__(self, callback, total_steps):
        self.callback = callback
        self.total = max(1, total_steps)
        self.done = 0

    def __call__(self, stage, advance=1):
        self.done += advance
        if self.callback is None:
            return
        try:
            self.callback(min(1.0, self.done / self.total), stage)
        except PaintingCancelled:
            raise
        except Exception as exc:
            raise PaintingCancelled(f"painting cancelled at {stage!r}: {exc}") from exc


def _check_image(image):
    if not isinstance(image, np.ndarray):
        raise PainterError(f"image must be a numpy array, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or min(image.shape[:2]) < 1:
        raise PainterError(f"image must have shape (H, W, 3), got {image.shape}")
    image = image.astype(np.float32, copy=False)
    if not np.isfinite(image).all() or image.min() < 0 or image.max() > 1:
        raise PainterError("image values must be finite and lie in [0, 1]")
    return image


def paint(image, style, *, seed, ordering="random", lighting=True, progress=None):
    """Paint an image with curved brush strokes.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    style : Style
        All painting parameters (see :mod:`painter.style`).
    seed : int
        Seed of every random choice; the same seed and inputs give the same
        painting, byte for byte.
    ordering : str or Ordering, optional
        Stroke order within each layer (see :func:`painter.ordering.parse_ordering`).
    lighting : bool, optional
        Apply the lighting post-process (it also needs a non-zero brush or
        stroke height in the style).
    progress : callable, optional
        ``progress(fraction, stage)`` is called after every stage of every
        layer; raising from it cancels the painting.

    Returns
    -------
    Painting

    Raises
    ------
    PainterError
        For a bad image or style.
    PaintingCancelled
        If ``progress`` raised.
    """
    start = time.perf_counter()
    image = _check_image(image)
    if not isinstance(style, Style):
        raise PainterError(f"style must be a painter.Style, got {type(style).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise PainterError(f"seed must be a non-negative integer, got {seed!r}")
    ordering = parse_ordering(ordering)
    h, w = image.shape[:2]
    radii = style.brush_radii
    report = _Progress(progress, 5 * len(radii) + 1)
    report("start", 0)
    layer_rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(len(radii))]
    timings = dict.fromkeys(("reference", "field", "strokes", "order", "render"), 0.0)

    def timed(stage, label, fn, *args, **kwargs):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        timings[stage] += time.perf_counter() - t0
        report(label)
        return out

    canvas = np.empty((h, w, 3), np.float32)
    canvas[:] = CANVAS_COLOR
    height = np.zeros((h, w), np.float32)
    layers = []
    for i, (radius, rng) in enumerate(zip(radii, layer_rngs)):
        tag = f"layer {i + 1}/{len(radii)}"
        reference = timed("reference", f"{tag}: reference", blur, image,
                          style.blur_factor * radius)
        field = timed("field", f"{tag}: edge field", edge_field, reference, sigma=1.0,
                      scale=min(1.0, 1.0 / radius))
        strokes = timed("strokes", f"{tag}: strokes", plan_layer, reference, canvas,
                        field.tensor, radius=radius, style=style, layer=i,
                        first=i == 0, rng=rng)
        strokes = timed("order", f"{tag}: ordering", lambda s: s.take(
            order_strokes(s.color, ordering, rng=rng)), strokes)
        canvas, height = timed("render", f"{tag}: rendering", render_strokes, strokes,
                               canvas=canvas, height=height, bristle=style.bristle,
                               texture_scale=style.texture_scale,
                               brush_height=style.brush_height,
                               stroke_height=style.stroke_height)
        layers.append(strokes)
    unlit = canvas
    t0 = time.perf_counter()
    if lighting and style.lighting_enabled:
        canvas = apply_lighting(unlit, height, azimuth=style.light_azimuth)
    else:
        canvas = unlit.copy()
    timings["lighting"] = time.perf_counter() - t0
    report("lighting")
    timings["total"] = time.perf_counter() - start
    return Painting(canvas=canvas, unlit=unlit, height=height,
                    strokes=StrokeSet.concatenate(layers, width=w, height=h),
                    timings=timings, style=style, seed=int(seed), ordering=ordering)
