"""Rendering: the textured stroke rasteriser with its height map, Phong
lighting of that height map, SVG output, and filled shapes (raster and SVG)."""

from .lighting import apply_lighting, light_direction
from .lit import render_lit
from .raster import render_strokes
from .shapes import render_shapes, shape_coverage, shapes_to_svg
from .svg import strokes_to_svg

__all__ = ['render_strokes', 'render_lit', 'apply_lighting', 'light_direction', 'strokes_to_svg', 'render_shapes', 'shapes_to_svg', 'shape_coverage']
