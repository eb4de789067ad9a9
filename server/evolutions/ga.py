"""The engine's genetic search behind a session row: spaces from the painter registry,
the GA, decoded genomes.

A session searches the parameters of one registered painter
(:meth:`painter.search.ParameterSpace.for_painter`), starting from one of its
presets or its defaults.  Its ``space`` column names both: the layered
painter's preset name alone (``"impressionist"``, as sessions have always
said) or ``"segmentation"``, else ``"<painter>"`` or ``"<painter>:<preset>"``
(:func:`space_name`, :func:`parse_space`).
"""

from __future__ import annotations

from flask import current_app

__all__ = ["SEGMENTATION_SPACE", "LAYERED", "space_name", "parse_space", "space_for",
           "space_painter", "new_ga", "load_ga", "load_space", "decoded", "decoded_params",
           "history"]

#: The space of the segmentation-based painter's 8 parameters, the default space.
SEGMENTATION_SPACE = "segmentation"
#: The painter whose presets name a space by themselves.
LAYERED = "layered"


def space_name(painter, preset):
    """The ``space`` of a session on ``painter`` from ``preset`` (or None)."""
    if preset is None:
        return painter
    return preset if painter == LAYERED else f"{painter}:{preset}"


def parse_space(space):
    """``(painter, preset or None)`` of a session's ``space`` (inverse of :func:`space_name`)."""
    from painter.style import PRESETS

    if space in PRESETS:
        return LAYERED, space
    painter, _, preset = space.partition(":")
    return painter, preset or None


def space_for(painter, preset=None):
    """``(ParameterSpace, around)``: the space of ``painter``'s parameters over their
    search ranges, with ``preset``'s values (or the defaults) for those not searched,
    and the genome of the preset to seed the population around (None without one).

    Raises
    ------
    StyleError
        For an unknown painter or preset, or a painter with nothing to search.
    """
    from painter.errors import StyleError
    from painter.painters.registry import get_painter
    from painter.search import ParameterSpace

    spec = get_painter(painter)
    base = spec.make_params(preset=preset)
    space = ParameterSpace.for_painter(spec, base=base)
    if space.dim == 0:
        raise StyleError(f"painter {spec.name!r} has no parameter with a search range",
                         field="painter")
    return space, (None if preset is None else space.encode(base))


def space_painter(space):
    """The name of the registered painter a :class:`ParameterSpace` belongs to."""
    return LAYERED if space.kind == "style" else space.kind


def new_ga(painter, preset, seed):
    """A new :class:`painter.search.InteractiveGA` of ``EVOLVE_POPULATION``."""
    from painter.search import InteractiveGA

    space, around = space_for(painter, preset)
    return InteractiveGA(space, seed=seed, around=around,
                         population_size=current_app.config["EVOLVE_POPULATION"])


def load_ga(evo):
    """The GA of a session row, replayed from its state (a few ms per rating)."""
    from painter.search import InteractiveGA

    return InteractiveGA.from_dict(evo.state)


def load_space(evo):
    """The :class:`painter.search.ParameterSpace` of a session row (no replay)."""
    from painter.search import ParameterSpace

    return ParameterSpace.from_dict(evo.state["space"])


def decoded(space, genome):
    """The painter's parameters (a ParameterSet) a genome of ``space`` stands for."""
    from painter.painters.registry import get_painter
    from painter.parameters import ParameterSet

    value = space.decode(genome)
    if isinstance(value, ParameterSet):
        return value
    return get_painter(space_painter(space)).params.from_dict(value)


def decoded_params(space, genome):
    """JSON of :func:`decoded`: every parameter of the painter."""
    return decoded(space, genome).to_dict()


def history(ga):
    """The fitness statistics stored with a session, one entry per generation."""
    return [{"generation": s.generation, "mean": s.mean, "best": s.best}
            for s in ga.fitness_history]
