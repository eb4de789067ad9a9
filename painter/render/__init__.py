"""Rendering: the textured stroke rasteriser with its height map, Phong
lighting of that height map, and SVG output."""

from .lighting import apply_lighting, light_direction
from .raster import render_strokes
from .svg import strokes_to_svg

__all__ = ['render_strokes', 'apply_lighting', 'light_direction', 'strokes_to_svg']
