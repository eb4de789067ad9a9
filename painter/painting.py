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
from .imageio import check_image, encode_png
from .lighting import apply_lighting
from .ordering import order_strokes, parse_ordering
from .render import render_strokes
from .propagation import StyleMap
from .rng import check_random_state, check_seed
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
        The rule that ordered the strokes within each layer (layers are
        always drawn from the first to the last).
    ground : (H, W, 3) float32 ndarray or None
        The canvas before the first stroke, when it is not the plain
        :data:`CANVAS_COLOR` (None); e.g. the segmentation painter's region
        colours.  :meth:`to_svg` draws the strokes on it.
    """

    def __init__(self, *, canvas, unlit, height, strokes, timings, style, seed, ordering,
                 ground=None):
        self.canvas = canvas
        self.unlit = unlit
        self.height = height
        self.strokes = strokes
        self.timings = timings
        self.style = style
        self.seed = seed
        self.ordering = ordering
        self.ground = ground

    def to_png(self):
        """PNG bytes of :attr:`canvas` (deterministic)."""
        return encode_png(self.canvas)

    @property
    def background(self):
        """What the strokes were painted on: :attr:`ground`, or :data:`CANVAS_COLOR`."""
        return CANVAS_COLOR if self.ground is None else self.ground

    def to_svg(self):
        """SVG text with one path per stroke (unlit colours) over :attr:`background`."""
        return strokes_to_svg(self.strokes, background=self.background)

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


def _reference(image, sigma):
    """Blur ``image`` by a constant or per-pixel Gaussian ``sigma``.

    A per-pixel sigma (multi-style paintings, seed 002 §5.1 and §7.4) is
    realised by blurring at sigmas a quarter octave apart and interpolating
    between the two levels around each pixel's sigma, so one pass serves any
    number of regions and smoothly propagated sizes.
    """
    if np.isscalar(sigma):
        return blur(image, float(sigma))
    sigma = np.maximum(sigma, 0.0)
    lo, hi = float(sigma.min()), float(sigma.max())
    if hi - lo < 1e-3:
        return blur(image, lo)
    octaves = np.log2(np.maximum(sigma, 0.25))
    steps = np.arange(np.floor(octaves.min() * 4), np.ceil(octaves.max() * 4) + 1) / 4
    position = np.interp(octaves, steps, np.arange(len(steps)))
    below = np.floor(position).astype(np.int64)
    frac = (position - below)[..., None].astype(np.float32)
    out = np.zeros_like(image)
    for i, octave in enumerate(steps):
        level = 2.0 ** octave
        weight = np.where((below == i)[..., None], 1 - frac, 0) + \
            np.where((below == i - 1)[..., None], frac, 0)
        if weight.any():
            out += weight * blur(image, level if level > 0.25 else 0.0)
    return out.astype(np.float32)


def _labels_of(regions, shape):
    if regions is None:
        return None
    labels = np.asarray(getattr(regions, "labels", regions))
    if labels.shape != shape:
        raise PainterError(f"region map has shape {labels.shape}, the image {shape}")
    return labels.astype(np.int32, copy=False)


def paint(image, style, *, seed, ordering="random", lighting=True, progress=None,
          regions=None, field=None):
    """Paint an image with curved brush strokes.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    style : Style or StyleMap
        All painting parameters (see :mod:`painter.style`), the same
        everywhere or per pixel (:func:`painter.propagation.propagate_styles`).
        Each stroke takes its parameters at its seed pixel.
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
    regions : (H, W) int ndarray or RegionMap, optional
        Region labels; strokes stop where they would leave their seed's
        region, so one region's style does not bleed into another.
    field : EdgeField, optional
        Stroke orientation field for every layer (e.g. a designed field from
        :func:`painter.design.design_field`).  By default each layer uses the
        edge field of its own blurred reference.

    Returns
    -------
    Painting

    Raises
    ------
    PainterError
        For a bad image, style or region map.
    SeedError
        (a PainterError and ValueError) for a seed that is not a non-negative
        integer.
    PaintingCancelled
        If ``progress`` raised.
    """
    start = time.perf_counter()
    image = check_image(image)
    h, w = image.shape[:2]
    if isinstance(style, Style):
        style_map = StyleMap.uniform(style, (h, w))
    elif isinstance(style, StyleMap):
        style_map = style
        if tuple(style_map.shape) != (h, w):
            raise PainterError(f"style map has shape {style_map.shape}, the image {(h, w)}")
    else:
        raise PainterError(f"style must be a painter.Style or StyleMap, got "
                           f"{type(style).__name__}")
    seed = check_seed(seed)
    ordering = parse_ordering(ordering)
    labels = _labels_of(regions, (h, w))
    if field is not None and tuple(field.shape) != (h, w):
        raise PainterError(f"edge field has shape {tuple(field.shape)}, the image {(h, w)}")
    n_layers = int(round(style_map.max("layers")))
    report = _Progress(progress, 5 * n_layers + 1)
    report("start", 0)
    layer_rngs = check_random_state(seed).spawn(n_layers)
    timings = dict.fromkeys(("reference", "field", "strokes", "order", "render"), 0.0)

    def timed(stage, label, fn, *args, **kwargs):
        report(label, 0)                  # announce the stage, then count it done
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        timings[stage] += time.perf_counter() - t0
        report(label)
        return out

    size = style_map.values["stroke_size"]
    blur_factor = style_map.values["blur_factor"]
    canvas = np.empty((h, w, 3), np.float32)
    canvas[:] = CANVAS_COLOR
    height = np.zeros((h, w), np.float32)
    layers = []
    for i, rng in enumerate(layer_rngs):
        tag = f"layer {i + 1}/{n_layers}"
        scale = 0.5 ** (i + 1)
        reference = timed("reference", f"{tag}: reference", _reference, image,
                          blur_factor * size * scale)
        # The field's resolution follows the layer's largest brush, and its
        # strong edges are chosen per region, so that one region's style does
        # not change another's stroke directions.
        radius = max(0.5, style_map.max("stroke_size") * scale)
        if field is None:
            tensor = timed("field", f"{tag}: edge field", edge_field, reference, sigma=1.0,
                           scale=min(1.0, 1.0 / radius), labels=labels).tensor
        else:
            tensor = field.tensor
            report(f"{tag}: edge field")
        strokes, params = timed("strokes", f"{tag}: strokes", plan_layer, reference, canvas,
                                tensor, layer=i, style_map=style_map, rng=rng,
                                labels=labels)
        order = timed("order", f"{tag}: ordering", order_strokes, strokes.color, ordering,
                      rng=rng)
        strokes = strokes.take(order)
        if len(strokes):
            canvas, height = timed(
                "render", f"{tag}: rendering", render_strokes, strokes, canvas=canvas,
                height=height, bristle=params["bristle"][order],
                texture_scale=params["texture_scale"][order],
                brush_height=params["brush_height"][order],
                stroke_height=params["stroke_height"][order], clip=labels)
        else:
            report(f"{tag}: rendering")
        layers.append(strokes)
    unlit = canvas
    t0 = time.perf_counter()
    lit = style_map.max("brush_height") > 0 or style_map.max("stroke_height") > 0
    if lighting and lit:
        azimuth = style_map.values["light_azimuth"]
        canvas = apply_lighting(unlit, height, azimuth=azimuth)
    else:
        canvas = unlit.copy()
    timings["lighting"] = time.perf_counter() - t0
    report("lighting")
    timings["total"] = time.perf_counter() - start
    return Painting(canvas=canvas, unlit=unlit, height=height,
                    strokes=StrokeSet.concatenate(layers, width=w, height=h),
                    timings=timings, style=style, seed=seed, ordering=ordering)
