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

from ..errors import StyleError

__all__ = ['Style', 'style_schema']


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
