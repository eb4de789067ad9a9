"""Evenly spaced streamlines (Jobard and Lefer 1997; Hertzmann's survey, seed 001).

Registered as ``streamlines``: its parameters are the fields of
:class:`StreamlineParams`, its presets :data:`PRESETS`.  The lines follow the
photo's tensor edge field, or the designed field of the studio's field
designer (the ``field`` option).
"""

import math

from ..registry import PainterSpec
from .painter import TAPER_STEPS, line_strokes, paint_streamlines, place_streamlines
from .params import COLOR_SOURCES, PRESETS, StreamlineParams
from .placement import INTEGRATORS, evenly_spaced_streamlines

__all__ = ["StreamlineParams", "PRESETS", "COLOR_SOURCES", "INTEGRATORS", "TAPER_STEPS",
           "evenly_spaced_streamlines", "place_streamlines", "line_strokes",
           "paint_streamlines", "PAINTER"]


def _run(image, params, *, seed, progress=None, field=None, lighting=True):
    return paint_streamlines(image, params, seed=seed, field=field, lighting=lighting,
                             progress=progress)


def _estimate(params, shape):
    """Every line's seed is at least ``d_sep`` from every earlier line's points, so
    the seeds are ``d_sep`` apart: at most one in each square of side
    ``d_sep / sqrt 2``."""
    h, w = shape
    cell = params.d_sep / math.sqrt(2.0)
    return math.ceil(h / cell) * math.ceil(w / cell)


PAINTER = PainterSpec(
    name="streamlines", label="Evenly spaced streamlines",
    description="Long tapered lines that follow the photo's edge field (or a field "
                "designed with Kagaya's elements), spaced evenly: each new line is "
                "seeded at a set distance beside the lines already drawn and grows "
                "until it comes too close to another; coloured from the photo along "
                "the line, or in one ink colour with the width following the tone.",
    source="Jobard and Lefer 1997, in Hertzmann's survey (seed 001)",
    params=StreamlineParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    options=frozenset({"field", "lighting"}), default_preset="brushed", rank=30)
