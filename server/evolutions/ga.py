"""The engine's genetic search behind a session row: spaces, the GA, decoded genomes."""

from __future__ import annotations

from flask import current_app

__all__ = ["SEGMENTATION_SPACE", "space_for", "new_ga", "load_ga", "load_space",
           "decoded_params", "history"]

#: The space of the segmentation-based painter's 8 parameters; any other space
#: is a preset's style fields.
SEGMENTATION_SPACE = "segmentation"


def space_for(name):
    """``(ParameterSpace, around)`` of a space name: "segmentation" or a preset."""
    from painter.search import ParameterSpace
    from painter.style import get_preset

    if name == SEGMENTATION_SPACE:
        return ParameterSpace.segmentation(), None
    preset = get_preset(name)
    return ParameterSpace.for_style(preset.style), preset.style


def new_ga(space_name, seed):
    """A new :class:`painter.search.evolution.InteractiveGA` of ``EVOLVE_POPULATION``."""
    from painter.search import InteractiveGA

    space, around = space_for(space_name)
    return InteractiveGA(space, seed=seed, around=around,
                         population_size=current_app.config["EVOLVE_POPULATION"])


def load_ga(evo):
    """The GA of a session row, replayed from its state (a few ms per rating)."""
    from painter.search import InteractiveGA

    return InteractiveGA.from_dict(evo.state)


def load_space(evo):
    """The :class:`painter.search.evolution.ParameterSpace` of a session row (no replay)."""
    from painter.search import ParameterSpace

    return ParameterSpace.from_dict(evo.state["space"])


def decoded_params(space, genome):
    """JSON parameters of a genome: the 8 values, or the full style."""
    value = space.decode(genome)
    return value if isinstance(value, dict) else value.to_dict()


def history(ga):
    """The fitness statistics stored with a session, one entry per generation."""
    return [{"generation": s.generation, "mean": s.mean, "best": s.best}
            for s in ga.fitness_history]
