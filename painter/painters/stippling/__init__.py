"""Stippling: Secord's weighted Voronoi stippling and Lloyd's method (seed 001).

Registered as ``stippling``: its parameters are the fields of
:class:`StipplingParams`; the ``density`` option replaces the photo's darkness
by another map in [0, 1] (e.g. a salience map) as what the dots follow.
"""

from ..registry import PainterPreset, PainterSpec
from .painter import (
    INK,
    METHODS,
    MIN_DOT_RADIUS,
    PAPER,
    REFERENCE_SIZE,
    StipplingParams,
    check_density,
    stipple,
    stipple_density,
)
from .voronoi import CONVERGED, StippleLayout, jump_flood, stipple_points

__all__ = ["StipplingParams", "stipple", "stipple_density", "check_density", "METHODS",
           "REFERENCE_SIZE", "MIN_DOT_RADIUS", "PAPER", "INK", "StippleLayout", "CONVERGED",
           "jump_flood", "stipple_points", "PRESETS", "PAINTER"]

_SECORD = "Secord 2002, in Hertzmann's survey (seed 001)"
_DEUSSEN = "Deussen et al. 2000, in Hertzmann's survey (seed 001)"

PRESETS = {p.name: p for p in [
    PainterPreset("secord", "Weighted Voronoi", "Black dots of one size, crowded where the "
                  "photo is dark and sparse where it is light.", _SECORD, StipplingParams()),
    PainterPreset("fine-ink", "Fine ink", "Twenty thousand small dots: smooth tones and "
                  "sharp edges.", _SECORD,
                  StipplingParams(dots=20000, dot_radius=0.9, iterations=30)),
    PainterPreset("deussen", "Even dots, sized by tone", "Lloyd's method spreads the dots "
                  "evenly; each dot's area follows the darkness under it.", _DEUSSEN,
                  StipplingParams(method="lloyd", dots=6000, iterations=40, dot_radius=2.6,
                                  size_variation=1.0, gamma=1.0)),
    PainterPreset("colour-dots", "Coloured dots", "Dots take the photo's colours, denser in "
                  "its darker parts, sized a little by tone.", _SECORD,
                  StipplingParams(dots=12000, dot_radius=1.8, size_variation=0.5,
                                  gamma=0.7, colour="photo")),
]}


def _run(image, params, *, seed, progress=None, density=None):
    return stipple(image, params, seed=seed, progress=progress, density=density)


def _estimate(params, shape):
    """Exactly ``dots`` dots are placed (fewer never more)."""
    return int(params.dots)


PAINTER = PainterSpec(
    name="stippling", label="Stippling",
    description="Dots placed by centroidal Voronoi relaxation: Secord's weighted "
                "stippling crowds them where the photo is dark, Lloyd's method spaces "
                "them evenly and sizes them by tone.",
    source="Hertzmann's survey (seed 001): Lloyd's method, Deussen et al., Secord",
    params=StipplingParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    options=frozenset({"density"}), default_preset="secord", rank=30, replayable=False)
