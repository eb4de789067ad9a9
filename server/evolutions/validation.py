"""Checks of the evolutions feature's request bodies (400 / 422 naming the field)."""

from __future__ import annotations

import math

from ..http import bad_request, bad_value
from ..validation import as_int, check_fields, max_size_field, painter_field, seed_field

__all__ = ["start_request", "rating_request", "finish_request", "undo_request",
           "search_options", "SEARCH_OPTIONS", "PREVIEW_SIZES", "MAX_RATINGS_PER_STEP"]

#: The search options an expert may set when starting a session (``"search"``):
#: name -> (kind, choices or [lo, hi], description).  They are the keyword
#: options of :class:`painter.search.InteractiveGA`.
SEARCH_OPTIONS = {
    "model": ("choice", ("gp", "eq15"),
              "The user model: 'gp', a Gaussian-process regression of every rating "
              "(default), or 'eq15', the paper's model M of eq. 15."),
    "acquisition": ("choice", ("mixed", "ucb", "ei", "ts"),
                    "'gp': how the candidates after its best guess are chosen: Thompson "
                    "draws and upper confidence bounds in turn (default), UCB, expected "
                    "improvement, or Thompson draws."),
    "beta": ("number", (0.0, 10.0), "'gp': exploration weight of the upper confidence "
                                    "bound (default 2)."),
    "sigma": ("number", (1e-3, 10.0), "'eq15': width of each rating's Gaussian, Euclidean "
                                      "genome units (default 0.1 * sqrt(D); the paper's "
                                      "literal value is 0.1)."),
    "selection": ("choice", ("rank", "fitness"),
                  "Roulette on linear ranks (default) or on the fitness itself (the "
                  "paper's literal rule)."),
    "pressure": ("number", (1.0, 2.0), "Ranking pressure (default 1.5)."),
    "mutation_sd": ("number", (0.0, 1.0), "Gaussian mutation sd per gene (paper: 0.1)."),
    "min_distance": ("number", (0.0, 0.5), "Smallest per-gene RMS distance between two "
                                           "candidates (default 0.08 for 'gp', 0.05 for "
                                           "'eq15')."),
    "population_size": ("integer", (16, 5000), "Individuals per generation (paper: 1000)."),
}
#: Accepted ``preview_size`` values (px, longest side of a candidate's render).
PREVIEW_SIZES = (64, 768)
#: Most ratings one step (``{"ratings": [...]}``) may carry: one per candidate.
MAX_RATINGS_PER_STEP = 9


def _string(body, name, *, required=True):
    if name not in body:
        if required:
            raise bad_request(f"{name!r} is required.", name)
        return None
    value = body[name]
    if not isinstance(value, str):
        raise bad_request(f"{name!r} must be a string.", name)
    return value


def start_request(body):
    """``(image_id, painter, preset or None, seed or None)`` of ``POST /evolutions``.

    Either ``painter`` (a registered painter) with an optional ``preset`` of
    it, or ``space``: ``"segmentation"`` (the default) or a preset of the
    layered painter.
    """
    from painter.errors import StyleError
    from painter.style import PRESETS

    from .ga import SEGMENTATION_SPACE, parse_space, space_for

    check_fields(body, ("image_id", "space", "painter", "preset", "seed", "search",
                        "preview_size"))
    image_id = _string(body, "image_id")
    if "painter" in body:
        if "space" in body:
            raise bad_request("Give 'painter' (with an optional 'preset') or 'space', not "
                              "both.", "space")
        spec = painter_field(body, default=None)
        preset = _string(body, "preset", required=False)
        try:
            space_for(spec.name, preset)
        except StyleError as exc:
            field = "preset" if exc.field == "preset" else "painter"
            raise bad_value(str(exc), field) from None
        return image_id, spec.name, preset, seed_field(body)
    if "preset" in body:
        raise bad_request("'preset' is a preset of the 'painter' searched: give 'painter' "
                          "too, or a layered preset as 'space'.", "preset")
    space = _string(body, "space", required=False) or SEGMENTATION_SPACE
    if space != SEGMENTATION_SPACE and space not in PRESETS:
        raise bad_value(f"Unknown space {space[:80]!r}: use 'segmentation' or a preset "
                        f"name ({', '.join(PRESETS)}).", "space")
    painter, preset = parse_space(space)
    return image_id, painter, preset, seed_field(body)


def search_options(body):
    """The ``search`` object of ``POST /evolutions`` as InteractiveGA keyword options
    (``{}`` when absent); 400 for an unknown key or a wrong type, 422 out of range."""
    if "search" not in body:
        return {}
    search = body["search"]
    if not isinstance(search, dict):
        raise bad_request("'search' must be an object of search options.", "search")
    check_fields(search, tuple(SEARCH_OPTIONS), where="search")
    out = {}
    for name, value in search.items():
        kind, allowed, _ = SEARCH_OPTIONS[name]
        field = f"search.{name}"
        if kind == "choice":
            if not isinstance(value, str):
                raise bad_request(f"'{field}' must be a string.", field)
            if value not in allowed:
                raise bad_value(f"'{field}' must be one of {', '.join(allowed)}, got "
                                f"{value[:40]!r}.", field)
            out[name] = value
            continue
        if kind == "integer":
            number = as_int(value)
            if number is None:
                raise bad_request(f"'{field}' must be an integer, got {value!r:.40}.", field)
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad_request(f"'{field}' must be a number, got {value!r:.40}.", field)
            number = float(value)
        lo, hi = allowed
        if not (math.isfinite(number) and lo <= number <= hi):
            raise bad_value(f"'{field}' must lie in [{lo}, {hi}], got {value!r}.", field)
        out[name] = number
    return out


def preview_size(body, default):
    """The ``preview_size`` of ``POST /evolutions`` (px), ``default`` when absent."""
    if "preview_size" not in body:
        return int(default)
    size = as_int(body["preview_size"])
    if size is None:
        raise bad_request(f"'preview_size' must be an integer, got "
                          f"{body['preview_size']!r:.40}.", "preview_size")
    lo, hi = PREVIEW_SIZES
    if not lo <= size <= hi:
        raise bad_value(f"'preview_size' must lie in [{lo}, {hi}], got {size}.",
                        "preview_size")
    return size


def _score(value, field):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise bad_request(f"'{field}' must be a number in [-1, 1], not {value!r:.40}.", field)
    if not math.isfinite(value) or not -1.0 <= value <= 1.0:
        raise bad_value(f"'{field}' must be a finite number in [-1, 1], got {value!r}.",
                        field)
    return float(value)


def rating_request(body):
    """The ratings of one step of ``POST .../ratings``: a list of ``(key, score)``.

    ``{candidate_id, score}`` rates one candidate; ``{ratings: [{candidate_id,
    score}, ...]}`` several of the current generation at once (each at most
    once); ``{params, score}`` rates settings given literally (an expert's),
    ``key`` then being the ``params`` dict, checked against the painter later.
    """
    if "ratings" in body:
        check_fields(body, ("ratings",))
        items = body["ratings"]
        if not isinstance(items, list) or not items:
            raise bad_request("'ratings' must be a non-empty list of {candidate_id, score}.",
                              "ratings")
        if len(items) > MAX_RATINGS_PER_STEP:
            raise bad_value(f"'ratings' holds at most {MAX_RATINGS_PER_STEP} ratings, got "
                            f"{len(items)}.", "ratings")
        out = []
        for i, item in enumerate(items):
            where = f"ratings[{i}]"
            if not isinstance(item, dict):
                raise bad_request(f"'{where}' must be an object {{candidate_id, score}}.",
                                  where)
            check_fields(item, ("candidate_id", "score"), where=where)
            if not isinstance(item.get("candidate_id"), str):
                raise bad_request(f"'{where}.candidate_id' is required, a string.",
                                  f"{where}.candidate_id")
            if "score" not in item:
                raise bad_request(f"'{where}.score' is required.", f"{where}.score")
            out.append((item["candidate_id"], _score(item["score"], f"{where}.score")))
        ids = [cid for cid, _ in out]
        if len(set(ids)) != len(ids):
            raise bad_value("Each candidate may be rated once per step of 'ratings'.",
                            "ratings")
        return out
    if "params" in body:
        check_fields(body, ("params", "score"))
        if not isinstance(body["params"], dict):
            raise bad_request("'params' must be an object of the painter's parameters.",
                              "params")
        if "score" not in body:
            raise bad_request("'score' is required.", "score")
        return [(dict(body["params"]), _score(body["score"], "score"))]
    check_fields(body, ("candidate_id", "score", "ratings", "params"))
    candidate_id = _string(body, "candidate_id")
    if "score" not in body:
        raise bad_request("'score' is required.", "score")
    return [(candidate_id, _score(body["score"], "score"))]


def undo_request(body):
    """An undo takes no fields."""
    check_fields(body, ())


def finish_request(body):
    """``(candidate_id or None, max_size)`` of ``POST .../finish``."""
    check_fields(body, ("candidate_id", "max_size"))
    return _string(body, "candidate_id", required=False), max_size_field(body)
