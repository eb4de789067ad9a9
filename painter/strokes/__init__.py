"""Strokes: the :class:`StrokeSet` container, planning a layer's seeds,
tracing them along a field, their colours and their spline curves; and
:class:`ShapeSet`, the filled circles and polygons of dot and tile painters."""

from .color import hsv_to_rgb, rgb_to_hsv, stroke_colors
from .planning import cell_errors, plan_layer
from .shapeset import SHAPES_FORMAT, SHAPES_VERSION, ShapeSet, shapes_schema
from .spline import bspline_to_bezier, sample_strokes, strokes_to_bezier
from .strokeset import (
    STROKES_FORMAT,
    STROKES_VERSION,
    Stroke,
    StrokeSet,
    strokes_schema,
)
from .tracing import trace_strokes

__all__ = ['Stroke', 'StrokeSet', 'strokes_schema', 'STROKES_FORMAT', 'STROKES_VERSION', 'cell_errors', 'plan_layer', 'trace_strokes', 'rgb_to_hsv', 'hsv_to_rgb', 'stroke_colors', 'sample_strokes', 'bspline_to_bezier', 'strokes_to_bezier', 'ShapeSet', 'shapes_schema', 'SHAPES_FORMAT', 'SHAPES_VERSION']
