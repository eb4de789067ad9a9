"""Checks of the evolutions feature's request bodies (400 / 422 naming the field)."""

from __future__ import annotations

import math

from ..http import bad_request, bad_value
from ..validation import check_fields, max_size_field, painter_field, seed_field

__all__ = ["start_request", "rating_request", "finish_request", "undo_request"]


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

    check_fields(body, ("image_id", "space", "painter", "preset", "seed"))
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


def rating_request(body):
    """``(candidate_id, score)`` of ``POST .../ratings``; score finite in [-1, 1]."""
    check_fields(body, ("candidate_id", "score"))
    candidate_id = _string(body, "candidate_id")
    if "score" not in body:
        raise bad_request("'score' is required.", "score")
    score = body["score"]
    if isinstance(score, bool) or not isinstance(score, (int, float)):
        raise bad_request(f"'score' must be a number in [-1, 1], not {score!r:.40}.", "score")
    if not math.isfinite(score) or not -1.0 <= score <= 1.0:
        raise bad_value(f"'score' must be a finite number in [-1, 1], got {score!r}.",
                        "score")
    return candidate_id, float(score)


def undo_request(body):
    """An undo takes no fields."""
    check_fields(body, ())


def finish_request(body):
    """``(candidate_id or None, max_size)`` of ``POST .../finish``."""
    check_fields(body, ("candidate_id", "max_size"))
    return _string(body, "candidate_id", required=False), max_size_field(body)
