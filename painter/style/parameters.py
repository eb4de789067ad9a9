"""Painting style: one frozen dataclass for every parameter of the painter.

A :class:`Style` unites the parameters of Hertzmann's multi-layer curved-stroke
painter ("Painterly rendering with curved brush strokes of multiple sizes",
SIGGRAPH 1998) and Kagaya's style parameters (thesis, seed 002, §5 list of
aliases) into one coherent set.  Where the two papers name the same idea,
there is one field:

=====================  ==========================  ===========================
field                  Hertzmann 1998              Kagaya
=====================  ==========================  ===========================
``stroke_size``        2 · R₁ (largest radius)     d_w (stroke size)
``layers``             number of radii n           n_layers
(brush radii)          R_i = R₁ / 2^(i-1)          d_w / 2^(i+1)
``threshold``          T (approximation threshold) c (area error tolerance)
``blur_factor``        f_σ
``grid_factor``        f_g                         µ = f_g · R_i (density)
``curvature_filter``   f_c
``min_length``         minStrokeLength             l_min
``max_length``         maxStrokeLength             l_max
``opacity``            α                           α_init
``jitter_position``                                j_pos
``jitter_rgb``         j_r = j_g = j_b             j_rand
``jitter_hue`` …       j_h, j_s, j_v (random)
``shift_hue`` …                                    j_h, j_s, j_v (HSV shift)
``light_azimuth``                                  pp1
``texture_scale``                                  pp2
``brush_height``                                   pp3
``stroke_height``                                  pp4
``renderer``                                       explicit / implicit (§5.4)
``falloff``                                        β (compositelayers)
``warp_length``                                    l_disp (implicit, eq 5.11)
``warp_steps``                                     n warp iterations
``fg_threshold``                                   α_bgfg (eq 5.8)
``warp_filter``                                    weighted / nearest (Fig 5.8)
=====================  ==========================  ===========================

Units: colours are in [0, 1]; ``threshold`` keeps Hertzmann's scale and
meaning (the Euclidean RGB distances on 0-255 channels summed over a cell of
(g+1)² pixels centred on a grid point, compared with T·g²) so that preset
values mean what they mean in his paper and code; lengths are counted in control points (the step
between control points is the brush radius); sizes are in pixels of the image
being painted.

Every field declares its kind (``group``), a short explanation and the range
used for validation and for normalised search (``ga_range``), so that user
interfaces and genetic search read them from one place.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import StyleError
from ..parameters import ParameterSet, param

__all__ = ['Style', 'style_schema']


_FORMAT_VERSION = 1


@dataclass(frozen=True)
class Style(ParameterSet):
    """All parameters of a painting style.

    Instances are immutable and validated on construction; use
    :meth:`replace` to derive a changed copy and :meth:`to_dict` /
    :meth:`from_dict` for JSON.

    Raises
    ------
    StyleError
        If a field has the wrong type or lies outside its range; the message
        and ``error.field`` name the field.
    """

    # --- strokes -----------------------------------------------------------
    stroke_size: float = param(16.0, 1.0, 256.0, "strokes", "Stroke size",
                            "Diameter of the largest brush in pixels (twice Hertzmann's "
                            "largest radius R₁).",
                            ga=(2.0, 48.0), unit="px", scale="log", notation="d_w")
    min_length: int = param(4, 0, 64, "strokes", "Minimum length",
                         "A stroke has at least this many control points before "
                         "the colour test may end it (0 = dabs allowed).",
                         ga=(0, 12), integer=True, scale="log", notation="l_min",
                         level="advanced")
    max_length: int = param(16, 0, 256, "strokes", "Maximum length",
                         "Most control points per stroke, each a brush "
                         "radius apart (0 = round dabs).",
                         ga=(0, 32), integer=True, scale="log", notation="l_max")
    curvature_filter: float = param(1.0, 0.0, 1.0, "strokes", "Curve following",
                                 "1 follows the field exactly, lower values "
                                 "straighten strokes.", notation="f_c",
                                 level="advanced")
    opacity: float = param(1.0, 0.01, 1.0, "strokes", "Opacity",
                        "1 is opaque paint, lower is a translucent wash.",
                        ga=(0.2, 1.0), notation="α")
    grid_factor: float = param(1.0, 0.1, 4.0, "strokes", "Stroke spacing",
                            "Distance between stroke seeds as a multiple of the "
                            "brush radius (density µ = f_g·R); lower is denser.",
                            ga=(0.3, 2.0), scale="log", notation="f_g", level="advanced")
    jitter_position: float = param(0.0, 0.0, 2.0, "strokes", "Position jitter",
                                "Random offset of each seed as a fraction "
                                "of the stroke spacing.", ga=(0.0, 1.0),
                                notation="j_pos", level="advanced")
    direction_source: int = param(0, 0, 1, "strokes", "Stroke directions",
                               "Where strokes take their direction: 0 = the "
                               "tensor edge field with strong edges propagated "
                               "into flat areas and design elements (Kagaya), "
                               "1 = the Sobel gradient of the layer's reference, "
                               "strokes ending where it is flat (Hertzmann).",
                               integer=True, choices=("field", "gradient"))
    bristle: float = param(0.6, 0.0, 1.0, "strokes", "Bristle texture",
                        "Strength of bristle streaks in the brush opacity map.",
                        level="advanced")
    # --- colour ------------------------------------------------------------
    jitter_rgb: float = param(0.0, 0.0, 1.0, "colour", "Colour jitter",
                           "Each RGB channel moves by up to ± this "
                           "amount (1 = the full range), per stroke.", ga=(0.0, 0.4),
                           notation="j_rand")
    jitter_hue: float = param(0.0, 0.0, 1.0, "colour", "Hue jitter",
                           "Random hue change of up to ± half this fraction of "
                           "the colour wheel, per stroke.", ga=(0.0, 0.5),
                           notation="j_h", level="advanced")
    jitter_saturation: float = param(0.0, 0.0, 1.0, "colour", "Saturation jitter",
                                  "Random saturation change of up to ± half this "
                                  "amount.", ga=(0.0, 0.6), notation="j_s",
                                  level="advanced")
    jitter_value: float = param(0.0, 0.0, 1.0, "colour", "Value jitter",
                             "Random brightness change of up to ± half this "
                             "amount.", ga=(0.0, 0.6), notation="j_v",
                             level="advanced")
    shift_hue: float = param(0.0, -0.5, 0.5, "colour", "Hue shift",
                          "Constant hue rotation, as a fraction of the wheel.",
                          ga=(-0.15, 0.15), level="advanced")
    shift_saturation: float = param(0.0, -1.0, 1.0, "colour", "Saturation shift",
                                 "Constant saturation change.", ga=(-0.5, 0.5),
                                 level="advanced")
    shift_value: float = param(0.0, -1.0, 1.0, "colour", "Value shift",
                            "Constant brightness change.", ga=(-0.3, 0.3),
                            level="advanced")
    # --- layers ------------------------------------------------------------
    layers: int = param(3, 1, 8, "layers", "Brush sizes",
                     "Number of layers, each painted with a brush half the "
                     "size of the one before.", ga=(1, 4), integer=True, notation="n")
    threshold: float = param(100.0, 0.0, 441.7, "layers", "Detail threshold",
                          "A grid cell of spacing g is repainted when the "
                          "RGB distances (0-255 scale) summed over its "
                          "(g+1)² pixels exceed T·g², as in Hertzmann's code; "
                          "lower adds detail.",
                          ga=(20.0, 200.0), notation="T")
    blur_factor: float = param(0.5, 0.0, 4.0, "layers", "Reference blur",
                            "Each layer copies a blurred photo, blurred by "
                            "this many brush radii (σ = f_σ·R).", ga=(0.25, 2.0),
                            notation="f_σ", level="advanced")
    falloff: float = param(0.0, 0.0, 0.95, "layers", "Layer falloff",
                        "A layer above the first is blended only where its "
                        "opacity exceeds β·α, and with α·(r - β)/(1 - β) there "
                        "(r its opacity relative to α), so faded stroke edges "
                        "leave the paint below alone; 0 blends everything (the "
                        "spline renderer then paints straight onto the canvas).",
                        ga=(0.0, 0.6), notation="β", level="advanced")
    # --- lighting ----------------------------------------------------------
    light_azimuth: float = param(135.0, 0.0, 360.0, "lighting", "Light direction",
                              "Azimuth of the light in degrees "
                              "(0 = from the right, 90 = from the top); the "
                              "light stands 45° above the canvas.", unit="°",
                              notation="pp1")
    texture_scale: float = param(1.0, 0.1, 8.0, "lighting", "Texture scale",
                              "Spacing of the bristle texture (larger is "
                              "coarser).", ga=(0.5, 3.0), scale="log", notation="pp2",
                              level="advanced")
    brush_height: float = param(0.5, 0.0, 4.0, "lighting", "Brush height",
                             "Relief of the bristle texture inside strokes "
                             "(0 = none).", ga=(0.0, 1.5), notation="pp3")
    stroke_height: float = param(0.5, 0.0, 4.0, "lighting", "Stroke height",
                              "Relief of each stroke's body, which lights "
                              "its edges (0 = none).", ga=(0.0, 1.5), notation="pp4")
    # --- renderer ----------------------------------------------------------
    renderer: int = param(0, 0, 1, "renderer", "Renderer",
                       "How a layer's strokes are drawn: 'spline' traces each "
                       "stroke as a textured B-spline (explicit), 'implicit' "
                       "grows all of them at once by warping discs of paint "
                       "along the edge field (Kagaya's IBFV-style renderer).",
                       integer=True, choices=("spline", "implicit"), level="advanced")
    warp_length: float = param(0.5, 0.0, 4.0, "renderer", "Warp length",
                            "Implicit renderer: how far the paint moves "
                            "at each warp step, in brush radii; strokes grow by "
                            "about steps × this each way, 0 paints round dabs.",
                            ga=(0.0, 1.5), notation="l_disp", level="advanced")
    warp_steps: int = param(6, 0, 64, "renderer", "Warp steps",
                         "Implicit renderer: warp iterations per layer.",
                         ga=(1, 12), integer=True, scale="log", level="advanced")
    fg_threshold: float = param(0.3, 0.0, 0.95, "renderer", "Foreground threshold",
                             "Implicit renderer: a pixel whose stroke "
                             "coverage exceeds this is paint, otherwise canvas.",
                             ga=(0.1, 0.7), notation="α_bgfg", level="advanced")
    warp_filter: int = param(0, 0, 1, "renderer", "Warp filtering",
                          "Implicit renderer: 'linear' samples the moving paint "
                          "by weighted average (soft stroke edges), 'nearest' "
                          "by the nearest texel (hard edges, blockier "
                          "directions).", integer=True, choices=("linear", "nearest"),
                          level="advanced")

    kind = "style field"

    def _fit_scaled(self, values):
        """Fewer layers when a scaled-down stroke size would make the finest
        brush narrower than :meth:`_check_joint` allows (a brush under a pixel
        paints nothing a smaller picture could show)."""
        while values["layers"] > 1 and values["stroke_size"] / 2 ** values["layers"] < 0.5:
            values["layers"] -= 1
        return values

    def _check_joint(self):
        if self.min_length > self.max_length:
            raise StyleError(
                f"style field 'min_length' ({self.min_length}) must not exceed "
                f"max_length ({self.max_length})", field="min_length")
        if self.stroke_size / 2 ** self.layers < 0.5:
            raise StyleError(
                f"style field 'layers' ({self.layers}) makes the finest brush "
                f"radius smaller than 0.5 px for stroke_size {self.stroke_size}",
                field="layers")

    # ------------------------------------------------------------------ API
    @property
    def brush_radii(self):
        """Brush radii in pixels, largest first: ``R_i = stroke_size / 2^(i+1)``."""
        return tuple(self.stroke_size / 2.0 ** (i + 1) for i in range(self.layers))

    @property
    def lighting_enabled(self):
        """Whether the lighting post-process has any relief to shade."""
        return self.brush_height > 0.0 or self.stroke_height > 0.0


def style_schema():
    """JSON Schema (draft 2020-12) of a full or partial style object."""
    return Style.schema()
