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

from ..http import ApiError

__all__ = ["SEGMENTATION_SPACE", "LAYERED", "space_name", "parse_space", "space_for",
           "space_painter", "new_ga", "load_ga", "remember_ga", "rating_key", "load_space",
           "decoded", "decoded_params", "history", "search_of"]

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


def new_ga(painter, preset, seed, options=None):
    """A new :class:`painter.search.InteractiveGA` of ``EVOLVE_POPULATION`` individuals,
    with an expert's search ``options`` (its keyword options, checked by
    :func:`server.evolutions.validation.search_options`) over the defaults."""
    from painter.search import InteractiveGA

    space, around = space_for(painter, preset)
    options = {"population_size": current_app.config["EVOLVE_POPULATION"], **(options or {})}
    return InteractiveGA(space, seed=seed, around=around, **options)


def load_ga(evo):
    """The GA of a session row: from the per-process cache when this process wrote or
    read the row's revision last (a copy), else replayed from its state (a few ms per
    rating).

    Raises
    ------
    ApiError
        409 ``session_unreadable`` when the stored state cannot be replayed.
    """
    import copy

    from painter.search import InteractiveGA

    from .cache import ga_cache

    def replay():
        try:
            return InteractiveGA.from_dict(evo.state)
        except ValueError as exc:
            # A state this version cannot replay (written by an incompatible
            # engine, or damaged): the client's request is fine, the session is not.
            raise ApiError(409, "session_unreadable",
                           f"Evolution {evo.id} cannot be resumed by this version of the "
                           f"server ({exc}); start a new evolution.") from None

    key = ("ga", evo.id, evo.revision)
    ga = ga_cache().get(key, replay)
    return copy.deepcopy(ga)


def remember_ga(evo_id, revision, ga):
    """Keep ``ga`` (a copy) as the state of ``evo_id`` at ``revision`` in the process cache,
    so the next request on the session need not replay it."""
    import copy

    from .cache import ga_cache

    snapshot = copy.deepcopy(ga)
    ga_cache().get(("ga", evo_id, revision), lambda: snapshot)


def rating_key(space, painter, key):
    """What :meth:`InteractiveGA.rate_many` takes for literal ``params`` (a dict): the
    genome of the painter's parameters (the session's base supplies what is omitted).

    Raises
    ------
    StyleError
        For an unknown or bad parameter, naming it.
    """
    from painter.painters.registry import get_painter

    spec = get_painter(painter)
    base = space.base if space.base is not None else spec.params()
    return space.encode(spec.params.from_dict(key, base=base))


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


def search_of(evo):
    """The search options of a session row (its model and the rest), as stored."""
    options = dict(evo.state.get("options", {}))
    options.pop("around", None)
    if evo.state.get("format") == 1:
        options["model"] = "eq15"
    options.setdefault("noise_prior", None)      # searched before the option: none
    return options


def history(ga):
    """The fitness statistics stored with a session, one entry per generation."""
    return [{"generation": s.generation, "mean": s.mean, "best": s.best}
            for s in ga.fitness_history]
