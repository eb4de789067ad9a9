"""Painting style: the :class:`Style` parameters, the presets, and per-pixel
style maps propagated between regions by heat diffusion."""

from .parameters import Style, style_schema
from .presets import PRESETS, Preset, get_preset
from .propagation import NUMERIC_FIELDS, StyleMap, propagate_styles

__all__ = ['Style', 'style_schema', 'Preset', 'PRESETS', 'get_preset', 'StyleMap', 'propagate_styles', 'NUMERIC_FIELDS']
