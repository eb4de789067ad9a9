"""The layered painter (Hertzmann 1998, Kagaya ch. 5): :func:`paint`.

Per layer, from the largest brush to the smallest (Hertzmann 1998; Kagaya
seed 002, ch. 5)::

    reference  blur the photo with σ = f_σ · R
    field      tensor edge field of the reference, strong edges propagated
               (or its Sobel gradient, for Hertzmann's directions)
    strokes    grid seeds where the error exceeds T, traced along the field
    order      sort within the layer (random, RGB or HSV rules)
    render     textured B-spline strokes onto the canvas and the height map
               (the spline renderer), or the layer's strokes grown at once by
               warping discs of paint along the field (the implicit renderer,
               :mod:`painter.render.implicit`), composited with the falloff β
               (:mod:`painter.render.layers`); the style's ``renderer`` may
               differ per region

then the lighting post-process shades the canvas with the height map.
"""

from __future__ import annotations

import time

import numpy as np

from ...errors import PainterError
from ...fields.gradients import blur, edge_tensor, luminance, sobel_gradients
from ...fields.tensor import edge_field
from ...imageio import check_image
from ...order.rules import (
    order_strokes,
    ordering_salience,
    parse_ordering,
    stroke_salience,
)
from ...regions.feather import check_feather, feather_band, feather_planes
from ...render.implicit import FILTERS, render_implicit
from ...render.layers import composite_layer
from ...render.lighting import apply_lighting
from ...render.raster import render_strokes
from ...rng import check_random_state, check_seed
from ...strokes.planning import plan_layer
from ...strokes.strokeset import StrokeSet
from ...style.parameters import Style
from ...style.propagation import StyleMap
from ..result import CANVAS_COLOR, Painting, Progress

__all__ = ['paint']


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


def _gradient_tensor(reference):
    """Hertzmann's stroke directions: the Sobel gradient of the reference's
    luminance, as an edge tensor whose µ is the gradient magnitude."""
    return edge_tensor(*sobel_gradients(luminance(reference)))


def _labels_of(regions, shape):
    if regions is None:
        return None
    labels = np.asarray(getattr(regions, "labels", regions))
    if labels.shape != shape:
        raise PainterError(f"region map has shape {labels.shape}, the image {shape}")
    return labels.astype(np.int32, copy=False)


def _value(style_map, name):
    """A style parameter as a float where it is constant, else its (H, W) map."""
    v = style_map.values[name]
    return float(v) if np.isscalar(v) else v


def _render_layer(strokes, params, canvas, height, tensor, *, style_map, layer, scale, labels,
                  reference, clip_open=None, feather=0):
    """Draw one layer's ordered strokes with the renderer each one's style names.

    Spline strokes are rasterised (:func:`painter.render.raster.render_strokes`):
    straight onto the canvas on the bottom layer and wherever the falloff is
    0, otherwise into a layer of their own that
    :func:`painter.render.layers.composite_layer` blends with the falloff.
    Implicit strokes are grown together (:func:`painter.render.implicit.render_implicit`)
    and composited the same way, only over the pixels whose style asks for
    the implicit renderer.  Warp steps and filtering are one per layer: the
    most steps and the most common filtering among its implicit strokes.
    """
    implicit = params["renderer"] == 1
    spline = ~implicit
    opacity = _value(style_map, "opacity")
    falloff = _value(style_map, "falloff")
    if spline.any():
        sub = strokes.take(np.flatnonzero(spline))
        kwargs = dict(bristle=params["bristle"][spline],
                      texture_scale=params["texture_scale"][spline],
                      brush_height=params["brush_height"][spline],
                      stroke_height=params["stroke_height"][spline], clip=labels)
        if clip_open is not None:
            kwargs["clip_open"] = clip_open
        if layer == 0 or np.max(params["falloff"][spline]) <= 0:
            canvas, height = render_strokes(sub, canvas=canvas, height=height, **kwargs)
        else:
            paint, paint_h, alpha = render_strokes(
                sub, canvas=np.zeros_like(canvas), height=np.zeros_like(height),
                return_alpha=True, **kwargs)
            inv = np.divide(1.0, alpha, out=np.zeros_like(alpha), where=alpha > 1e-6)
            canvas, height = composite_layer(canvas, height, paint * inv[..., None],
                                             alpha, paint_h * inv, opacity=opacity,
                                             falloff=falloff)
    if implicit.any():
        sub = strokes.take(np.flatnonzero(implicit))
        radius = np.maximum(0.5, np.asarray(_value(style_map, "stroke_size"), np.float32) * scale)
        filters = np.bincount(params["warp_filter"][implicit], minlength=len(FILTERS))
        drawn = render_implicit(
            sub, tensor, warp_length=_value(style_map, "warp_length") * radius,
            steps=int(params["warp_steps"][implicit].max()),
            threshold=_value(style_map, "fg_threshold"),
            filter=FILTERS[int(np.argmax(filters))],
            texture_scale=params["texture_scale"][implicit], clip=labels,
            reference=reference, canvas=None if layer == 0 else canvas,
            **({} if clip_open is None else {"clip_open": clip_open}))
        renderer = _value(style_map, "renderer")
        mask = None if np.isscalar(renderer) else renderer >= 0.5
        if mask is not None and clip_open is not None:
            # Feathered borders: the implicit paint fades out over the band.
            mask = feather_planes({"mask": mask.astype(np.float32)}, labels, feather)["mask"]
        layer_height = drawn.heights(brush_height=_value(style_map, "brush_height"),
                                     stroke_height=_value(style_map, "stroke_height"))
        alpha = drawn.coverage if layer == 0 else drawn.coverage * np.float32(opacity)
        canvas, height = composite_layer(canvas, height, drawn.color, alpha, layer_height,
                                         opacity=opacity, falloff=falloff, bottom=layer == 0,
                                         mask=mask)
    return canvas, height


def paint(image, style, *, seed, ordering="random", lighting=True, progress=None,
          regions=None, field=None, feather=0):
    """Paint an image with curved brush strokes.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    style : Style or StyleMap
        All painting parameters (see :mod:`painter.style`), the same
        everywhere or per pixel (:func:`painter.style.propagation.propagate_styles`).
        Each stroke takes its parameters at its seed pixel.
    seed : int
        Seed of every random choice; the same seed and inputs give the same
        painting, byte for byte.
    ordering : str or Ordering, optional
        Stroke order within each layer (see :func:`painter.order.rules.parse_ordering`).
        ``"salience"`` measures the image's salience once and draws the least
        salient strokes first (:func:`painter.order.rules.ordering_salience`).
    lighting : bool, optional
        Apply the lighting post-process (it also needs a non-zero brush or
        stroke height in the style).
    progress : callable, optional
        ``progress(fraction, stage)`` is called after every stage of every
        layer; raising from it cancels the painting.
    regions : (H, W) int ndarray or RegionMap, optional
        Region labels; strokes stop where they would leave their seed's
        region, so one region's style does not bleed into another.
    feather : int, optional
        With ``regions``: width in pixels of the band across region borders
        where strokes of both sides may paint
        (:func:`painter.regions.feather.feather_band`) and, between a region
        of each renderer, the implicit paint fades out, so the borders are
        not hard seams; give the style map the same feather
        (:func:`painter.style.propagation.propagate_styles`).  0 (the
        default): strokes are clipped at the border.
    field : EdgeField, optional
        Stroke orientation field for every layer (e.g. a designed field from
        :func:`painter.fields.design.design_field`); it overrides the style's
        ``direction_source``.  By default each layer's strokes follow the edge
        field or the Sobel gradient of its own blurred reference, as the
        style's ``direction_source`` says.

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
    feather = check_feather(feather)
    clip_open = feather_band(labels, feather) if labels is not None and feather else None
    t0 = time.perf_counter()
    salience_map = ordering_salience(image, ordering)   # None unless "salience"
    salience_time = time.perf_counter() - t0
    if field is not None and tuple(field.shape) != (h, w):
        raise PainterError(f"edge field has shape {tuple(field.shape)}, the image {(h, w)}")
    n_layers = int(round(style_map.max("layers")))
    # Strokes follow the gradient where direction_source is 1 and the tensor
    # field elsewhere; a layer computes only what some stroke may follow.
    # A designed field is the user's explicit choice: every stroke follows it.
    needs_gradient = field is None and style_map.max("direction_source") >= 0.5
    needs_field = field is not None or style_map.min("direction_source") < 0.5
    report = Progress(progress, (4 + needs_gradient + needs_field) * n_layers + 1)
    report("start", 0)
    layer_rngs = check_random_state(seed).spawn(n_layers)
    timings = dict.fromkeys(("reference", "field", "strokes", "order", "render"), 0.0)
    timings["order"] = salience_time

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
    # Strokes that all follow the gradient never read the tensor field.
    no_field = None if needs_field else np.zeros((h, w, 2), np.float32)
    for i, rng in enumerate(layer_rngs):
        tag = f"layer {i + 1}/{n_layers}"
        scale = 0.5 ** (i + 1)
        reference = timed("reference", f"{tag}: reference", _reference, image,
                          blur_factor * size * scale)
        # The field's resolution follows the layer's largest brush, and its
        # strong edges are chosen per region, so that one region's style does
        # not change another's stroke directions.
        radius = max(0.5, style_map.max("stroke_size") * scale)
        if not needs_field:
            tensor = no_field
        elif field is None:
            tensor = timed("field", f"{tag}: edge field", edge_field, reference, sigma=1.0,
                           scale=min(1.0, 1.0 / radius), labels=labels).tensor
        else:
            tensor = field.tensor
            report(f"{tag}: edge field")
        gradient = None
        if needs_gradient:
            gradient = timed("field", f"{tag}: gradient", _gradient_tensor, reference)
        strokes, params = timed("strokes", f"{tag}: strokes", plan_layer, reference, canvas,
                                tensor, layer=i, style_map=style_map, rng=rng,
                                labels=labels, gradient=gradient)
        keys = (None if salience_map is None
                else stroke_salience(strokes.points, strokes.offsets, salience_map))
        order = timed("order", f"{tag}: ordering", order_strokes, strokes.color, ordering,
                      rng=rng, salience=keys)
        strokes = strokes.take(order)
        if len(strokes):
            params = {k: v[order] for k, v in params.items()}
            if needs_field and gradient is not None and field is None:
                # Implicit strokes warp along the field their style names.
                follow = np.where((style_map.field("direction_source") >= 0.5)[..., None],
                                  gradient, tensor)
            else:
                follow = tensor if gradient is None else gradient
            canvas, height = timed("render", f"{tag}: rendering", _render_layer, strokes,
                                   params, canvas, height, follow, style_map=style_map,
                                   layer=i, scale=scale, labels=labels,
                                   reference=reference, clip_open=clip_open, feather=feather)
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
