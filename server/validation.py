"""Checks of request bodies: 400 for the wrong shape, 422 for bad values.

Unknown fields and wrong JSON types answer 400 ``invalid_request``; values of
the right type that the engine cannot accept (out of range, NaN, an unknown
preset or ordering) answer 422 ``invalid_value``.  Both name the field.
"""

from __future__ import annotations

import itertools
import json
import math
import re

from flask import current_app, request

from .errors import ApiError

__all__ = ["read_json_object", "painting_parameters", "SEED_MAX", "MAX_SIZE_RANGE",
           "ORDERING_PATTERN"]

SEED_MAX = 2**53 - 1          # the largest integer a JavaScript client keeps exactly
MAX_SIZE_RANGE = (16, 4096)
PAINTING_FIELDS = ("image_id", "preset", "style", "seed", "max_size", "ordering", "lighting")


def _ordering_pattern():
    """The text forms of an ordering: its grammar, exactly (see painter.ordering)."""
    modes = {"H": "H\\((?:min|max|warm|cool)\\)", "S": "S\\((?:min|max)\\)",
             "V": "V\\((?:min|max)\\)"}
    bodies = "|".join("".join(modes[c] for c in order)
                      for order in itertools.permutations("HSV"))
    degrees = "(?:[0-9]|[1-9][0-9]|[12][0-9]{2}|3[0-5][0-9])(?:\\.[0-9]+)?"
    return f"^(?:random|rgb-min|rgb-max|hsv:(?:{bodies})(?:@{degrees})?)$"


#: A regular expression (ECMA 262 and Python alike) of the accepted orderings.
ORDERING_PATTERN = _ordering_pattern()


def _bad_request(message, field=None):
    return ApiError(400, "invalid_request", message, field=field)


def _bad_value(message, field):
    return ApiError(422, "invalid_value", message, field=field)


def _type_name(value):
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean",
            int: "an integer", float: "a number", type(None): "null"}.get(type(value),
                                                                         type(value).__name__)


def read_json_object(*, allow_empty=False):
    """Parse the request body as one JSON object, within ``MAX_JSON_LENGTH``.

    Raises
    ------
    ApiError
        415 if the body is not ``application/json``, 413 if it is too long,
        400 if it is not valid JSON or not an object.
    """
    limit = current_app.config["MAX_JSON_LENGTH"]
    request.max_content_length = limit
    if request.content_length is not None and request.content_length > limit:
        raise ApiError(413, "too_large", f"A JSON body may have at most {limit:,} bytes.")
    raw = request.get_data(cache=True)
    if not raw.strip() and allow_empty:
        return {}
    if request.mimetype != "application/json":
        raise ApiError(415, "unsupported_media_type",
                       "The request body must be JSON (Content-Type: application/json).")
    try:
        text = raw.decode("utf-8")
        data = json.loads(text)
    except (UnicodeDecodeError, ValueError) as exc:
        raise ApiError(400, "invalid_json", f"The body is not valid JSON: {exc}") from None
    except RecursionError:
        raise ApiError(400, "invalid_json", "The JSON body is nested too deeply.") from None
    if not isinstance(data, dict):
        raise _bad_request(f"The body must be a JSON object, not {_type_name(data)}.")
    return data


def _as_int(value):
    """``value`` as an int if JSON Schema calls it an integer (``3`` or ``3.0``), else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    return None


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_style_shape(style):
    """400 for unknown style fields and non-number values."""
    from painter.style import Style

    info = {p["name"]: p for p in Style.parameter_info()}
    if not isinstance(style, dict):
        raise _bad_request(f"'style' must be an object of style fields, not "
                           f"{_type_name(style)}.", "style")
    for key, value in style.items():
        field = f"style.{key}"
        if key not in info:
            raise _bad_request(f"Unknown style field {key!r}; known fields: "
                               f"{', '.join(info)}.", field)
        if not _is_number(value):
            kind = "an integer" if info[key]["integer"] else "a number"
            raise _bad_request(f"'{field}' must be {kind}, not {_type_name(value)}.", field)
        if info[key]["integer"] and isinstance(value, float) and not (
                math.isfinite(value) and value.is_integer()):
            raise _bad_request(f"'{field}' must be an integer, got {value!r}.", field)


def painting_parameters(body):
    """Validate a ``POST /api/v1/paintings`` body.

    Returns
    -------
    dict
        ``image_id``, ``preset`` (name), ``style`` (the full style as a dict),
        ``seed`` (int or None), ``max_size``, ``ordering`` (canonical text) and
        ``lighting``.
    """
    from painter.errors import StyleError
    from painter.ordering import parse_ordering
    from painter.style import Style, get_preset

    for key in body:
        if key not in PAINTING_FIELDS:
            raise _bad_request(f"Unknown field {key!r}; known fields: "
                               f"{', '.join(PAINTING_FIELDS)}.", key)
    if "image_id" not in body:
        raise _bad_request("'image_id' is required.", "image_id")
    image_id = body["image_id"]
    if not isinstance(image_id, str):
        raise _bad_request(f"'image_id' must be a string, not {_type_name(image_id)}.",
                           "image_id")

    preset_name = body.get("preset", "impressionist")
    if not isinstance(preset_name, str):
        raise _bad_request(f"'preset' must be a string, not {_type_name(preset_name)}.",
                           "preset")
    try:
        preset = get_preset(preset_name)
    except StyleError as exc:
        raise _bad_value(str(exc), "preset") from None

    overrides = body.get("style", {})
    _check_style_shape(overrides)
    try:
        style = Style.from_dict(overrides, base=preset.style)
    except StyleError as exc:
        field = f"style.{exc.field}" if exc.field else "style"
        raise _bad_value(str(exc), field) from None

    seed = body.get("seed")
    if seed is not None:
        if _as_int(seed) is None:
            raise _bad_request(f"'seed' must be an integer, got {seed!r}.", "seed")
        seed = _as_int(seed)
        if not 0 <= seed <= SEED_MAX:
            raise _bad_value(f"'seed' must lie in [0, {SEED_MAX}], got {seed}.", "seed")

    max_size = _as_int(body.get("max_size", current_app.config["DEFAULT_MAX_SIZE"]))
    if max_size is None:
        raise _bad_request(f"'max_size' must be an integer, got {body['max_size']!r}.",
                           "max_size")
    lo, hi = MAX_SIZE_RANGE
    if not lo <= max_size <= hi:
        raise _bad_value(f"'max_size' must lie in [{lo}, {hi}], got {max_size}.", "max_size")

    ordering = body.get("ordering", "random")
    if not isinstance(ordering, str):
        raise _bad_request(f"'ordering' must be a string, not {_type_name(ordering)}.",
                           "ordering")
    if not re.fullmatch(ORDERING_PATTERN, ordering):
        raise _bad_value(f"Invalid 'ordering' {ordering[:80]!r}: expected random, rgb-min, "
                         "rgb-max or hsv: followed by H(min|max|warm|cool), S(min|max) and "
                         "V(min|max) in any order, with an optional @<hue cut in [0, 360)>.",
                         "ordering")
    try:
        ordering = parse_ordering(ordering).to_string()
    except ValueError as exc:
        raise _bad_value(f"Invalid 'ordering': {exc}", "ordering") from None

    lighting = body.get("lighting", True)
    if not isinstance(lighting, bool):
        raise _bad_request(f"'lighting' must be a boolean, not {_type_name(lighting)}.",
                           "lighting")
    return {"image_id": image_id, "preset": preset.name, "style": style.to_dict(),
            "seed": seed, "max_size": max_size, "ordering": ordering, "lighting": lighting}
