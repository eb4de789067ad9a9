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

import dataclasses
import math
from dataclasses import dataclass, field, fields

from .errors import StyleError

__all__ = ["Style", "Preset", "PRESETS", "get_preset", "style_schema"]

_FORMAT_VERSION = 1


def _p(default, lo, hi, group, label, help, *, ga=None, integer=False, unit="",
       choices=None):
    """Declare a style field with its validation and search metadata.

    ``choices`` names the values ``lo..hi`` of an integer field that picks
    one of several behaviours; such a field also accepts those names.
    """
    return field(
        default=default,
        metadata={
            "choices": choices,
            "range": (lo, hi),
            "ga_range": ga if ga is not None else (lo, hi),
            "group": group,
            "label": label,
            "help": help,
            "integer": integer,
            "unit": unit,
        },
    )


@dataclass(frozen=True)
class Style:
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
    stroke_size: float = _p(16.0, 1.0, 256.0, "strokes", "Stroke size",
                            "Diameter of the largest brush in pixels (d_w = 2·R₁).",
                            ga=(2.0, 48.0), unit="px")
    min_length: int = _p(4, 0, 64, "strokes", "Minimum length",
                         "A stroke has at least this many control points before "
                         "the colour test may end it (0 = dabs allowed).",
                         ga=(0, 12), integer=True)
    max_length: int = _p(16, 0, 256, "strokes", "Maximum length",
                         "Most control points per stroke (0 = round dabs).",
                         ga=(0, 32), integer=True)
    curvature_filter: float = _p(1.0, 0.0, 1.0, "strokes", "Curvature filter",
                                 "f_c: 1 follows the field exactly, lower values "
                                 "straighten strokes.")
    opacity: float = _p(1.0, 0.01, 1.0, "strokes", "Opacity",
                        "α: 1 is opaque paint, lower is a translucent wash.",
                        ga=(0.2, 1.0))
    grid_factor: float = _p(1.0, 0.1, 4.0, "strokes", "Grid spacing",
                            "f_g: seed grid spacing as a multiple of the brush "
                            "radius (density µ = f_g·R).", ga=(0.3, 2.0))
    jitter_position: float = _p(0.0, 0.0, 2.0, "strokes", "Position jitter",
                                "j_pos: random offset of each seed as a fraction "
                                "of the grid spacing.", ga=(0.0, 1.0))
    direction_source: int = _p(0, 0, 1, "strokes", "Stroke directions",
                               "Where strokes take their direction: 0 = the "
                               "tensor edge field with strong edges propagated "
                               "into flat areas and design elements (Kagaya), "
                               "1 = the Sobel gradient of the layer's reference, "
                               "strokes ending where it is flat (Hertzmann).",
                               integer=True, choices=("field", "gradient"))
    bristle: float = _p(0.6, 0.0, 1.0, "strokes", "Bristle texture",
                        "Strength of bristle streaks in the brush opacity map.")
    # --- colour ------------------------------------------------------------
    jitter_rgb: float = _p(0.0, 0.0, 1.0, "colour", "RGB jitter",
                           "j_rand: each RGB channel moves by up to ± this "
                           "amount, per stroke.", ga=(0.0, 0.4))
    jitter_hue: float = _p(0.0, 0.0, 1.0, "colour", "Hue jitter",
                           "Random hue change of up to ± half this fraction of "
                           "the colour wheel, per stroke.", ga=(0.0, 0.5))
    jitter_saturation: float = _p(0.0, 0.0, 1.0, "colour", "Saturation jitter",
                                  "Random saturation change of up to ± half this "
                                  "amount.", ga=(0.0, 0.6))
    jitter_value: float = _p(0.0, 0.0, 1.0, "colour", "Value jitter",
                             "Random brightness change of up to ± half this "
                             "amount.", ga=(0.0, 0.6))
    shift_hue: float = _p(0.0, -0.5, 0.5, "colour", "Hue shift",
                          "Constant hue rotation, as a fraction of the wheel.",
                          ga=(-0.15, 0.15))
    shift_saturation: float = _p(0.0, -1.0, 1.0, "colour", "Saturation shift",
                                 "Constant saturation change.", ga=(-0.5, 0.5))
    shift_value: float = _p(0.0, -1.0, 1.0, "colour", "Value shift",
                            "Constant brightness change.", ga=(-0.3, 0.3))
    # --- layers ------------------------------------------------------------
    layers: int = _p(3, 1, 8, "layers", "Layers",
                     "Number of brush sizes, each half the previous one.",
                     ga=(1, 4), integer=True)
    threshold: float = _p(100.0, 0.0, 441.7, "layers", "Error threshold",
                          "T: a grid cell of spacing g is repainted when the "
                          "RGB distances (0-255 scale) summed over its "
                          "(g+1)² pixels exceed T·g², as in Hertzmann's code; "
                          "lower adds detail.",
                          ga=(20.0, 200.0))
    blur_factor: float = _p(0.5, 0.0, 4.0, "layers", "Blur factor",
                            "f_σ: the reference for a layer is blurred with "
                            "σ = f_σ·R.", ga=(0.25, 2.0))
    # --- lighting ----------------------------------------------------------
    light_azimuth: float = _p(135.0, 0.0, 360.0, "lighting", "Light direction",
                              "pp1: azimuth of the light in degrees "
                              "(0 = from the right, 90 = from the top); the "
                              "light stands 45° above the canvas.", unit="°")
    texture_scale: float = _p(1.0, 0.1, 8.0, "lighting", "Texture scale",
                              "pp2: spacing of the bristle texture (larger is "
                              "coarser).", ga=(0.5, 3.0))
    brush_height: float = _p(0.5, 0.0, 4.0, "lighting", "Brush height",
                             "pp3: relief of the bristle texture inside strokes "
                             "(0 = none).", ga=(0.0, 1.5))
    stroke_height: float = _p(0.5, 0.0, 4.0, "lighting", "Stroke height",
                              "pp4: relief of each stroke's body, which lights "
                              "its edges (0 = none).", ga=(0.0, 1.5))

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            lo, hi = f.metadata["range"]
            choices = f.metadata["choices"]
            if choices and isinstance(value, str):
                if value not in choices:
                    raise StyleError(
                        f"style field {f.name!r} must be one of "
                        f"{', '.join(choices)}, got {value!r}", field=f.name)
                value = lo + choices.index(value)
                object.__setattr__(self, f.name, value)
            if f.metadata["integer"]:
                if isinstance(value, bool) or not isinstance(value, int):
                    if isinstance(value, float) and value.is_integer():
                        object.__setattr__(self, f.name, int(value))
                        value = int(value)
                    else:
                        raise StyleError(
                            f"style field {f.name!r} must be an integer, got {value!r}",
                            field=f.name)
            else:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise StyleError(
                        f"style field {f.name!r} must be a number, got {value!r}",
                        field=f.name)
                value = float(value)
                if not math.isfinite(value):
                    raise StyleError(
                        f"style field {f.name!r} must be finite, got {value!r}",
                        field=f.name)
                object.__setattr__(self, f.name, value)
            if not lo <= value <= hi:
                raise StyleError(
                    f"style field {f.name!r} must lie in [{lo}, {hi}], got {value!r}",
                    field=f.name)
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

    def replace(self, **changes):
        """Return a copy with ``changes`` applied (validated)."""
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise StyleError(f"unknown style field {unknown[0]!r}", field=unknown[0])
        return dataclasses.replace(self, **changes)

    def to_dict(self):
        """Return the style as a plain JSON-compatible dict."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, data, *, base=None):
        """Build a style from a dict, optionally as overrides of ``base``.

        Parameters
        ----------
        data : dict
            Field values.  Unknown keys are an error.
        base : Style, optional
            Style whose values are used for the fields ``data`` omits.

        Raises
        ------
        StyleError
            Naming the unknown or invalid field.
        """
        if not isinstance(data, dict):
            raise StyleError(f"a style must be a JSON object, got {type(data).__name__}")
        names = {f.name for f in fields(cls)}
        for key in data:
            if key not in names:
                raise StyleError(f"unknown style field {key!r}", field=key)
        values = (base or cls()).to_dict()
        values.update(data)
        return cls(**values)

    @classmethod
    def parameter_info(cls):
        """Describe every field: name, group, label, help, range, default.

        Returns
        -------
        list of dict
            One entry per field in declaration order, for UIs and search.
        """
        out = []
        for f in fields(cls):
            m = f.metadata
            out.append({
                "name": f.name, "group": m["group"], "label": m["label"],
                "help": m["help"], "min": m["range"][0], "max": m["range"][1],
                "ga_min": m["ga_range"][0], "ga_max": m["ga_range"][1],
                "integer": m["integer"], "unit": m["unit"], "default": f.default,
                "choices": list(m["choices"]) if m["choices"] else None,
            })
        return out


def style_schema():
    """JSON Schema (draft 2020-12) of a full or partial style object."""
    props = {}
    for info in Style.parameter_info():
        props[info["name"]] = {
            "type": "integer" if info["integer"] else "number",
            "minimum": info["min"], "maximum": info["max"],
            "description": info["help"],
        }
    return {"type": "object", "properties": props, "additionalProperties": False}


@dataclass(frozen=True)
class Preset:
    """A named style with a description of its look and its source."""

    name: str
    label: str
    description: str
    source: str
    style: Style

    def to_dict(self):
        return {"name": self.name, "label": self.label, "description": self.description,
                "source": self.source, "style": self.style.to_dict()}


_HERTZMANN = "Hertzmann 1998"
_KAGAYA = "Kagaya thesis §6.1"

PRESETS = {p.name: p for p in [
    # Hertzmann 1998, the paper's table of styles (T, R, f_c, f_σ, α, f_g,
    # minL, maxL, jitters), as his code (painterJava, Batch.java) runs them:
    # directions from the reference's Sobel gradient; f_σ = 0.15 because the
    # code's gaussianBlur divides σ by 6 and weights exp(-x²/(2π s²)), an
    # effective σ = (√π / 6) · 0.5 · R ≈ 0.15 R; RGB jitter 0.15 because its
    # RGBjitter draws ±j/2 with j = 0.3 where ours draws ±j (Kagaya's rule).
    Preset("impressionist", "Impressionist",
           "Opaque long curved strokes in three sizes (R = 8, 4, 2) that follow "
           "the image's contours; no colour jitter.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=100, curvature_filter=1.0,
                 blur_factor=0.15, opacity=1.0, grid_factor=1.0, min_length=4,
                 max_length=16, direction_source=1, brush_height=0.4,
                 stroke_height=0.5)),
    Preset("expressionist", "Expressionist",
           "Long, straighter, semi-opaque strokes (f_c = 0.25, α = 0.7) with a "
           "strong brightness jitter; a low threshold keeps many strokes.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=50, curvature_filter=0.25,
                 blur_factor=0.15, opacity=0.7, grid_factor=1.0, min_length=10,
                 max_length=16, jitter_value=0.5, direction_source=1,
                 brush_height=0.6, stroke_height=0.6)),
    Preset("colorist-wash", "Colorist Wash",
           "Translucent washes (α = 0.5) with RGB jitter (±0.15) and a high "
           "threshold: loose, layered colour.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=200, curvature_filter=1.0,
                 blur_factor=0.15, opacity=0.5, grid_factor=1.0, min_length=4,
                 max_length=16, jitter_rgb=0.15, direction_source=1, bristle=0.3,
                 brush_height=0.0, stroke_height=0.3)),
    Preset("pointillist", "Pointillist",
           "Dense round dabs (R = 4, 2, f_g = 0.5, no strokes) with strong "
           "value and hue jitter.", _HERTZMANN,
           Style(stroke_size=8, layers=2, threshold=100, curvature_filter=1.0,
                 blur_factor=0.15, opacity=1.0, grid_factor=0.5, min_length=0,
                 max_length=0, jitter_value=1.0, jitter_hue=0.3, direction_source=1,
                 bristle=0.2, brush_height=0.0, stroke_height=0.3)),
    # Kagaya's five presets; the thesis names their traits, values are ours.
    Preset("van-gogh", "Van Gogh",
           "Short opaque strokes in a single layer with moderate position and "
           "colour jitter; both stroke edges and bristle texture are lit.", _KAGAYA,
           Style(stroke_size=10, layers=1, threshold=0, curvature_filter=0.9,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.7, min_length=2,
                 max_length=6, jitter_position=0.5, jitter_rgb=0.06, bristle=0.8,
                 texture_scale=1.0, brush_height=1.0, stroke_height=1.0)),
    Preset("kagaya-colorist-wash", "Colorist Wash (Kagaya)",
           "Long semi-translucent strokes in three layers with moderate "
           "jitter; only stroke edges are lit.", _KAGAYA,
           Style(stroke_size=20, layers=3, threshold=60, curvature_filter=1.0,
                 blur_factor=0.5, opacity=0.55, grid_factor=1.0, min_length=6,
                 max_length=24, jitter_position=0.4, jitter_rgb=0.05, bristle=0.3,
                 brush_height=0.0, stroke_height=0.8)),
    Preset("kagaya-impressionism", "Impressionism (Kagaya)",
           "Long opaque strokes in three layers with moderate jitter; edges "
           "and bristle texture are lit.", _KAGAYA,
           Style(stroke_size=16, layers=3, threshold=60, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=1.0, min_length=6,
                 max_length=20, jitter_position=0.4, jitter_rgb=0.05, bristle=0.6,
                 brush_height=0.6, stroke_height=0.6)),
    Preset("kagaya-pointillism", "Pointillism (Kagaya)",
           "Round opaque dabs in one layer with large position jitter and "
           "small colour jitter; flat, unlit paint.", _KAGAYA,
           Style(stroke_size=7, layers=1, threshold=0, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.6, min_length=0,
                 max_length=0, jitter_position=1.0, jitter_rgb=0.03, bristle=0.1,
                 brush_height=0.0, stroke_height=0.0)),
    Preset("fracture", "Fracture",
           "Round opaque dabs in one layer with large position jitter and "
           "small colour jitter, with lit edges and texture: a cracked, "
           "chunky relief.", _KAGAYA,
           Style(stroke_size=12, layers=1, threshold=0, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.6, min_length=0,
                 max_length=0, jitter_position=1.0, jitter_rgb=0.03, bristle=0.7,
                 texture_scale=1.5, brush_height=1.2, stroke_height=1.5)),
]}


def get_preset(name):
    """Return the preset called ``name``.

    Raises
    ------
    StyleError
        If there is no such preset; the message lists the known names.
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise StyleError(
            f"unknown preset {name!r}; known presets: {', '.join(PRESETS)}",
            field="preset") from None
