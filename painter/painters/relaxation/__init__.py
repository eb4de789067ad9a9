"""Paint by relaxation: the layered painter's strokes, improved by trial and error.

Registered as ``relaxation`` (Hertzmann, "Paint by relaxation" 2001; seed 000
§2.1 eqs 1-4; the survey's trial-and-error algorithms, seed 001): the
strokes of a layered painting are the start; then, one stroke at a time,
changes are proposed and kept when they lower the painting's energy
(:mod:`.energy`: appearance weighted by w_app, paint area, number of strokes,
unpainted pixels).  See :mod:`.relax` for the proposals and the incremental
scoring, :mod:`.painter` for the run.
"""

from ...strokes.planning import max_stroke_count
from ..registry import PainterSpec
from .painter import START_PRESETS, RelaxationParams, paint_relaxed

__all__ = ["RelaxationParams", "paint_relaxed", "START_PRESETS", "PAINTER"]


def _estimate(params, shape):
    """The start painting's bound (its layered preset's) plus one stroke a proposal
    (a proposal adds at most one)."""
    style = params.start_preset.style
    return max_stroke_count(shape, stroke_size=style.stroke_size,
                            grid_factor=style.grid_factor, layers=style.layers) + \
        int(params.iterations)


PAINTER = PainterSpec(
    name="relaxation", label="Paint by relaxation",
    description="Starts from a layered painting and improves it by trial and error: "
                "strokes are moved, resized, recoloured, deleted or added one at a "
                "time, and a change is kept when it lowers an energy that rewards "
                "likeness (weighted toward edges) and penalises paint, strokes and "
                "bare canvas.",
    source="Hertzmann 2001 (paint by relaxation); seed 000 §2.1; seed 001",
    params=RelaxationParams, run=paint_relaxed, estimate_strokes=_estimate,
    options=frozenset({"ordering", "lighting", "weights"}), rank=20)
