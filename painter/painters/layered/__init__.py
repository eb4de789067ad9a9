"""Hertzmann's multi-layer curved-stroke painter with Kagaya's style maps.

Registered as ``layered``: its parameters are the fields of
:class:`~painter.style.Style`, its presets Hertzmann's four and Kagaya's five.
"""

from ...strokes.planning import max_stroke_count
from ...style.parameters import Style
from ...style.presets import PRESETS
from ..registry import PainterSpec
from .painter import paint

__all__ = ["paint", "PAINTER"]


def _run(image, style, *, seed, progress=None, style_map=None, **options):
    return paint(image, style if style_map is None else style_map, seed=seed,
                 progress=progress, **options)


def _estimate(style, shape):
    """One stroke per grid cell per layer at most (``max_stroke_count``)."""
    return max_stroke_count(shape, stroke_size=style.stroke_size,
                            grid_factor=style.grid_factor, layers=style.layers)


PAINTER = PainterSpec(
    name="layered", label="Layered strokes",
    description="Long curved strokes in layers from the largest brush to the finest, "
                "each layer repainting where the painting still differs from a "
                "blurred reference; strokes follow the image gradient or the tensor "
                "edge field, with styles that can change per region.",
    source="Hertzmann 1998; Kagaya thesis ch. 5",
    params=Style, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    options=frozenset({"ordering", "lighting", "regions", "field", "style_map"}),
    default_preset="impressionist", rank=0)
