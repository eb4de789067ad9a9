"""Salience-adaptive painting of Collomosse and Hall (seed 000 §2.2).

Registered as ``salience``: one pass gives the "loose and sketchy" painting
(:func:`paint_salient`); :mod:`.evolve` searches for the painting whose
detail best matches the salience map (the GA of §2.2.3).
"""

from ...salience import SalienceError
from ..registry import PainterSpec
from .evolve import (
    EvolutionResult,
    GAState,
    GenerationStats,
    SalienceGA,
    evolve,
    local_evaluator,
    pack_edges,
    unpack_edges,
)
from .painter import (
    STYLES,
    SUBDIVISIONS,
    Genome,
    SalienceAnalysis,
    analyse,
    edge_map,
    evaluate_genome,
    fitness,
    grow_strokes,
    paint_salient,
    plan_strokes,
    random_genome,
    render_genome,
    stroke_count,
)
from .params import PRESETS, REFERENCE_SIZE, SalienceParams

__all__ = ["PAINTER", "SalienceParams", "PRESETS", "REFERENCE_SIZE", "SalienceAnalysis",
           "Genome", "analyse", "random_genome", "grow_strokes", "plan_strokes",
           "render_genome", "edge_map", "fitness", "evaluate_genome", "paint_salient",
           "SUBDIVISIONS", "STYLES", "SalienceGA", "GAState", "GenerationStats",
           "EvolutionResult", "evolve", "local_evaluator", "pack_edges", "unpack_edges",
           "SalienceError"]


def _run(image, params, *, seed, progress=None, lighting=True, salience_model="default"):
    return paint_salient(image, params, seed=seed, model=salience_model, lighting=lighting,
                         progress=progress)


def _estimate(params, shape):
    """``strokes`` per 512² by area (``stroke_count``), for one pass and the search."""
    return stroke_count(params, shape)


PAINTER = PainterSpec(
    name="salience", label="Salience-adaptive strokes",
    description="A trainable salience measure (rarity, visibility, feature class) decides "
                "where detail goes: thin short strokes on salient edges and ridges, long "
                "broad ones elsewhere, grown along the image gradient with noisy hops and "
                "laid least salient first; a genetic search can refine it.",
    source="Collomosse and Hall, seed 000 §2.2",
    params=SalienceParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    options=frozenset({"lighting", "salience_model"}), default_preset="sketchy", rank=20)
