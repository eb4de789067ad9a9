"""Litwinowicz's short, edge-clipped strokes (1997; Hertzmann's survey, seed 001).

Registered as ``litwinowicz``: its parameters are the fields of
:class:`LitwinowiczParams`, its presets :data:`PRESETS`.
"""

import math

from ..registry import PainterSpec
from .clipping import clip_strokes
from .painter import (
    edge_magnitude,
    grid_centres,
    paint_litwinowicz,
    plan_strokes,
    stroke_directions,
)
from .params import DIRECTION_SOURCES, PRESETS, LitwinowiczParams

__all__ = ["LitwinowiczParams", "PRESETS", "DIRECTION_SOURCES", "paint_litwinowicz",
           "plan_strokes", "stroke_directions", "edge_magnitude", "grid_centres",
           "clip_strokes", "PAINTER"]


def _run(image, params, *, seed, progress=None, ordering="random", lighting=True):
    return paint_litwinowicz(image, params, seed=seed, ordering=ordering, lighting=lighting,
                             progress=progress)


def _estimate(params, shape):
    """One stroke per cell of the jittered grid (``grid_centres``); clipping at edges
    shortens strokes, never splits them."""
    h, w = shape
    return math.ceil(h / params.spacing) * math.ceil(w / params.spacing)


PAINTER = PainterSpec(
    name="litwinowicz", label="Short strokes (Litwinowicz)",
    description="One layer of short straight strokes on a jittered grid, each coloured "
                "from the photo at its centre and oriented along the image's edges (the "
                "gradient's normal or the tensor edge field), with random colour, "
                "intensity and angle perturbations; every stroke grows from its centre "
                "and stops at an edge it would cross, and strokes are drawn in random "
                "order.",
    source="Litwinowicz 1997, in Hertzmann's survey (seed 001)",
    params=LitwinowiczParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    options=frozenset({"ordering", "lighting"}), default_preset="classic", rank=20)
