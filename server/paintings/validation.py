"""Checks of a painting request (``POST /api/v1/paintings``): 400 for the wrong
shape, 422 for values the engine cannot accept, both naming the field."""

from __future__ import annotations

import itertools
import re

from ..http import bad_request, bad_value
from ..validation import (
    check_fields,
    max_size_field,
    preset_and_style,
    seed_field,
    type_name,
)
from .design import check_design_shape

__all__ = ["painting_parameters", "ORDERING_PATTERN", "PAINTING_FIELDS"]

PAINTING_FIELDS = ("image_id", "preset", "style", "seed", "max_size", "ordering", "lighting",
                   "regions", "elements", "zero_field_regions")


def _ordering_pattern():
    """The text forms of an ordering: its grammar, exactly (see painter.order)."""
    modes = {"H": "H\\((?:min|max|warm|cool)\\)", "S": "S\\((?:min|max)\\)",
             "V": "V\\((?:min|max)\\)"}
    bodies = "|".join("".join(modes[c] for c in order)
                      for order in itertools.permutations("HSV"))
    degrees = "(?:[0-9]|[1-9][0-9]|[12][0-9]{2}|3[0-5][0-9])(?:\\.[0-9]+)?"
    return f"^(?:random|rgb-min|rgb-max|hsv:(?:{bodies})(?:@{degrees})?)$"


#: A regular expression (ECMA 262 and Python alike) of the accepted orderings.
ORDERING_PATTERN = _ordering_pattern()


def painting_parameters(body):
    """Validate a ``POST /api/v1/paintings`` body.

    Returns
    -------
    dict
        ``image_id``, ``preset`` (name), ``style`` (the full style as a dict),
        ``seed`` (int or None), ``max_size``, ``ordering`` (canonical text) and
        ``lighting``.
    """
    from painter.order import parse_ordering

    check_fields(body, PAINTING_FIELDS)
    if "image_id" not in body:
        raise bad_request("'image_id' is required.", "image_id")
    image_id = body["image_id"]
    if not isinstance(image_id, str):
        raise bad_request(f"'image_id' must be a string, not {type_name(image_id)}.",
                          "image_id")

    preset, style = preset_and_style(body)
    seed = seed_field(body)

    max_size = max_size_field(body)

    ordering = body.get("ordering", "random")
    if not isinstance(ordering, str):
        raise bad_request(f"'ordering' must be a string, not {type_name(ordering)}.",
                          "ordering")
    if not re.fullmatch(ORDERING_PATTERN, ordering):
        raise bad_value(f"Invalid 'ordering' {ordering[:80]!r}: expected random, rgb-min, "
                        "rgb-max or hsv: followed by H(min|max|warm|cool), S(min|max) and "
                        "V(min|max) in any order, with an optional @<hue cut in [0, 360)>.",
                        "ordering")
    try:
        ordering = parse_ordering(ordering).to_string()
    except ValueError as exc:
        raise bad_value(f"Invalid 'ordering': {exc}", "ordering") from None

    lighting = body.get("lighting", True)
    if not isinstance(lighting, bool):
        raise bad_request(f"'lighting' must be a boolean, not {type_name(lighting)}.",
                          "lighting")
    design = check_design_shape(body)
    return {"image_id": image_id, "preset": preset.name, "style": style.to_dict(),
            "seed": seed, "max_size": max_size, "ordering": ordering, "lighting": lighting,
            "design": design}
