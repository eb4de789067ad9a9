"""Checks of request bodies: 400 for the wrong shape, 422 for bad values.

Unknown fields and wrong JSON types answer 400 ``invalid_request``; values of
the right type that the engine cannot accept (out of range, NaN, an unknown
preset or ordering) answer 422 ``invalid_value``.  Both name the field.
"""

from __future__ import annotations

import json
import math

from flask import current_app, request

from .http import ApiError, bad_request, bad_value

__all__ = ["read_json_object", "type_name", "as_int", "is_number", "check_params_shape",
           "check_style_shape", "check_fields", "preset_and_style", "painter_field",
           "seed_field", "max_size_field", "preview_size_field", "SEED_MAX", "MAX_SIZE_RANGE",
           "PREVIEW_MAX_SIZE", "PREVIEW_SIZE_RANGE"]

SEED_MAX = 2**53 - 1          # the largest integer a JavaScript client keeps exactly
MAX_SIZE_RANGE = (16, 4096)
#: Default and range of the longest side of a preview (style map, field).
PREVIEW_MAX_SIZE = 512
PREVIEW_SIZE_RANGE = (16, 2048)


def type_name(value):
    """How a JSON value's type is named in messages ("an object", "null", ...)."""
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean",
            int: "an integer", float: "a number", type(None): "null"}.get(type(value),
                                                                          type(value).__name__)


def read_json_object(*, allow_empty=False, limit=None):
    """Parse the request body as one JSON object, within ``limit`` bytes (default
    ``MAX_JSON_LENGTH``).

    Raises
    ------
    ApiError
        415 if the body is not ``application/json``, 413 if it is too long,
        400 if it is not valid JSON or not an object.
    """
    limit = limit or current_app.config["MAX_JSON_LENGTH"]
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
        raise bad_request(f"The body must be a JSON object, not {type_name(data)}.")
    return data


def as_int(value):
    """``value`` as an int if JSON Schema calls it an integer (``3`` or ``3.0``), else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    return None


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_params_shape(params_cls, values, name="params"):
    """400 for unknown fields and values of the wrong JSON type in a parameter object.

    Parameters
    ----------
    params_cls : type
        A :class:`painter.parameters.ParameterSet` class (a painter's parameters).
    values : object
        The request's (full or partial) parameters.
    name : str
        The field's path in the request, for messages and ``field``.

    Ranges are not checked here: :meth:`ParameterSet.from_dict` answers those
    (422).  A choice field takes an integer or one of its names.
    """
    from painter.parameters import parameters_of

    info = {p.name: p for p in parameters_of(params_cls)}
    if not isinstance(values, dict):
        raise bad_request(f"'{name}' must be an object of {params_cls.kind}s, not "
                          f"{type_name(values)}.", name)
    for key, value in values.items():
        field = f"{name}.{key}"
        if key not in info:
            raise bad_request(f"Unknown {params_cls.kind} {key!r}; known fields: "
                              f"{', '.join(info)}.", field)
        p = info[key]
        if p.choices and isinstance(value, str):
            continue                      # a name: checked against the choices (422)
        if not is_number(value):
            kind = "an integer" if p.integer else "a number"
            names = f" or one of {', '.join(p.choices)}" if p.choices else ""
            raise bad_request(f"'{field}' must be {kind}{names}, not {type_name(value)}.",
                              field)
        if p.integer and isinstance(value, float) and not (
                math.isfinite(value) and value.is_integer()):
            raise bad_request(f"'{field}' must be an integer, got {value!r}.", field)


def check_style_shape(style, name="style"):
    """400 for unknown style fields and non-number values (``name``: the field's path)."""
    from painter.style import Style

    check_params_shape(Style, style, name)


def check_fields(body, allowed, *, where=None):
    """400 naming the first field of ``body`` not in ``allowed``."""
    for key in body:
        if key not in allowed:
            inside = f" in '{where}'" if where else ""
            field = f"{where}.{key}" if where else key
            raise bad_request(f"Unknown field {key!r}{inside}; known fields: "
                              f"{', '.join(allowed)}.", field)


def preset_and_style(body, field="style"):
    """The ``preset`` (default impressionist) and the style overrides of a body.

    Parameters
    ----------
    body : dict
    field : str
        The field holding the overrides (``style``, or ``params`` for a
        layered painting).

    Returns
    -------
    (Preset, Style)
        The preset and the full style (its style with the overrides).
    """
    from painter.errors import StyleError
    from painter.painters.registry import get_painter
    from painter.style import Style, get_preset

    preset_name = body.get("preset", get_painter("layered").default_preset)
    if not isinstance(preset_name, str):
        raise bad_request(f"'preset' must be a string, not {type_name(preset_name)}.",
                          "preset")
    try:
        preset = get_preset(preset_name)
    except StyleError as exc:
        raise bad_value(str(exc), "preset") from None
    overrides = body.get(field, {})
    check_style_shape(overrides, field)
    try:
        style = Style.from_dict(overrides, base=preset.style)
    except StyleError as exc:
        where = f"{field}.{exc.field}" if exc.field else field
        raise bad_value(str(exc), where) from None
    return preset, style


def painter_field(body, *, default):
    """The :class:`~painter.painters.registry.PainterSpec` named by ``body["painter"]``
    (``default`` when absent): 400 for a non-string, 422 listing the known ones."""
    from painter.painters.registry import available_painters

    name = body.get("painter", default)
    if not isinstance(name, str):
        raise bad_request(f"'painter' must be a string, not {type_name(name)}.", "painter")
    painters = available_painters()
    if name not in painters:
        raise bad_value(f"Unknown painter {name[:80]!r}; known painters: "
                        f"{', '.join(painters)}.", "painter")
    return painters[name]


def seed_field(body):
    """The optional ``seed`` of a request body: an int in [0, SEED_MAX] or None."""
    seed = body.get("seed")
    if seed is not None:
        if as_int(seed) is None:
            raise bad_request(f"'seed' must be an integer, got {seed!r}.", "seed")
        seed = as_int(seed)
        if not 0 <= seed <= SEED_MAX:
            raise bad_value(f"'seed' must lie in [0, {SEED_MAX}], got {seed}.", "seed")
    return seed


def max_size_field(body):
    """The ``max_size`` of a request body (the configured default when absent)."""
    max_size = as_int(body.get("max_size", current_app.config["DEFAULT_MAX_SIZE"]))
    if max_size is None:
        raise bad_request(f"'max_size' must be an integer, got {body['max_size']!r}.",
                          "max_size")
    lo, hi = MAX_SIZE_RANGE
    if not lo <= max_size <= hi:
        raise bad_value(f"'max_size' must lie in [{lo}, {hi}], got {max_size}.", "max_size")
    return max_size


def preview_size_field(body):
    """The ``max_size`` of a preview request (default :data:`PREVIEW_MAX_SIZE`)."""
    value = body.get("max_size", PREVIEW_MAX_SIZE)
    size = as_int(value)
    if size is None:
        raise bad_request(f"'max_size' must be an integer, got {value!r}.", "max_size")
    lo, hi = PREVIEW_SIZE_RANGE
    if not lo <= size <= hi:
        raise bad_value(f"'max_size' must lie in [{lo}, {hi}], got {size}.", "max_size")
    return size
