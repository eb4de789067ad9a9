"""Checks of request bodies: 400 for the wrong shape, 422 for bad values.

Unknown fields and wrong JSON types answer 400 ``invalid_request``; values of
the right type that the engine cannot accept (out of range, NaN, an unknown
preset or ordering) answer 422 ``invalid_value``.  Both name the field.
"""

from __future__ import annotations

import json
import math
import re

from flask import current_app, request

from .http import ApiError, bad_request, bad_value

__all__ = ["read_json_object", "type_name", "as_int", "is_number", "check_style_shape",
           "seed_field", "max_size_field", "SEED_MAX", "MAX_SIZE_RANGE",
           "check_elements_shape", "check_elements", "check_id_list_shape", "check_region_ids",
           "check_region_styles_shape", "region_styles"]

SEED_MAX = 2**53 - 1          # the largest integer a JavaScript client keeps exactly
MAX_SIZE_RANGE = (16, 4096)
REGION_STYLE_FIELDS = ("preset", "style")
ELEMENT_FIELDS = ("kind", "x", "y", "rotation", "radius", "decay", "strength", "region")


def type_name(value):
    """How a JSON value's type is named in messages ("an object", "null", ...)."""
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


def check_style_shape(style, name="style"):
    """400 for unknown style fields and non-number values (``name``: the field's path)."""
    from painter.style import Style

    info = {p["name"]: p for p in Style.parameter_info()}
    if not isinstance(style, dict):
        raise bad_request(f"'{name}' must be an object of style fields, not "
                           f"{type_name(style)}.", name)
    for key, value in style.items():
        field = f"{name}.{key}"
        if key not in info:
            raise bad_request(f"Unknown style field {key!r}; known fields: "
                               f"{', '.join(info)}.", field)
        if not is_number(value):
            kind = "an integer" if info[key]["integer"] else "a number"
            raise bad_request(f"'{field}' must be {kind}, not {type_name(value)}.", field)
        if info[key]["integer"] and isinstance(value, float) and not (
                math.isfinite(value) and value.is_integer()):
            raise bad_request(f"'{field}' must be an integer, got {value!r}.", field)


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


# ------------------------------------------------ regions and field design
def check_region_styles_shape(styles, name):
    """400 unless ``styles`` is ``{"<region id>": {"preset"?: str, "style"?: {...}}}``."""
    if not isinstance(styles, dict):
        raise bad_request(f"'{name}' must be an object mapping region ids to "
                           f"{{preset, style}}, not {type_name(styles)}.", name)
    for key, entry in styles.items():
        field = f"{name}.{key}"
        if not isinstance(entry, dict):
            raise bad_request(f"'{field}' must be an object with 'preset' and/or 'style', "
                               f"not {type_name(entry)}.", field)
        for sub in entry:
            if sub not in REGION_STYLE_FIELDS:
                raise bad_request(f"Unknown field {sub!r} in '{field}'; known fields: "
                                   f"{', '.join(REGION_STYLE_FIELDS)}.", f"{field}.{sub}")
        if "preset" in entry and not isinstance(entry["preset"], str):
            raise bad_request(f"'{field}.preset' must be a string, not "
                               f"{type_name(entry['preset'])}.", f"{field}.preset")
        if "style" in entry:
            check_style_shape(entry["style"], f"{field}.style")


def check_elements_shape(elements, name="elements"):
    """400 unless ``elements`` is a list of design element objects of the right types."""
    if not isinstance(elements, list):
        raise bad_request(f"'{name}' must be an array of design elements, not "
                           f"{type_name(elements)}.", name)
    for i, item in enumerate(elements):
        where = f"{name}[{i}]"
        if not isinstance(item, dict):
            raise bad_request(f"'{where}' must be an object, not {type_name(item)}.", where)
        for key, value in item.items():
            field = f"{where}.{key}"
            if key not in ELEMENT_FIELDS:
                raise bad_request(f"Unknown field {key!r} in '{where}'; known fields: "
                                   f"{', '.join(ELEMENT_FIELDS)}.", field)
            if key == "kind":
                if not isinstance(value, str):
                    raise bad_request(f"'{field}' must be a string, not "
                                       f"{type_name(value)}.", field)
            elif key == "region":
                if value is not None and as_int(value) is None:
                    raise bad_request(f"'{field}' must be an integer region id or null, "
                                       f"got {value!r}.", field)
            elif not is_number(value):
                raise bad_request(f"'{field}' must be a number, not {type_name(value)}.",
                                   field)
        for key in ("kind", "x", "y"):
            if key not in item:
                raise bad_request(f"'{where}.{key}' is required.", f"{where}.{key}")


def check_id_list_shape(ids, name):
    """400 unless ``ids`` is a list of integers."""
    if not isinstance(ids, list):
        raise bad_request(f"'{name}' must be an array of region ids, not "
                           f"{type_name(ids)}.", name)
    for i, value in enumerate(ids):
        if as_int(value) is None:
            raise bad_request(f"'{name}[{i}]' must be an integer region id, got "
                               f"{value!r}.", f"{name}[{i}]")


def region_styles(styles, count, *, name, preset, base_style):
    """Validate region style entries against a region map of ``count`` regions (422).

    An entry's style is its ``preset`` (default ``preset``, the painting's)
    with its ``style`` overrides; an entry without ``preset`` starts from
    ``base_style`` (the painting's full style, top-level overrides included).

    Returns
    -------
    dict of int to (str, Style)
        Region id -> (preset name, full style).
    """
    from painter.errors import StyleError
    from painter.style import Style, get_preset

    if not styles:
        raise bad_value(f"'{name}' needs at least one region with a style; the others "
                         "get theirs by diffusion.", name)
    out = {}
    for key, entry in styles.items():
        field = f"{name}.{key}"
        rid = int(key) if re.fullmatch(r"0|[1-9][0-9]{0,5}", key) else None
        if rid is None or rid >= count:
            raise bad_value(f"Unknown region id {key!r} in '{name}' (field {key}): the "
                             f"segmentation has regions 0 .. {count - 1}.", field)
        try:
            if "preset" in entry:
                entry_preset = get_preset(entry["preset"])
                preset_name, base = entry_preset.name, entry_preset.style
            else:
                preset_name, base = preset, base_style
        except StyleError as exc:
            raise bad_value(f"'{field}.preset': {exc}", f"{field}.preset") from None
        try:
            style = Style.from_dict(entry.get("style", {}), base=base)
        except StyleError as exc:
            sub = f"{field}.style.{exc.field}" if exc.field else f"{field}.style"
            raise bad_value(f"'{sub}': {exc}", sub) from None
        out[rid] = (preset_name, style)
    return out


def check_region_ids(ids, count, name):
    """422 naming the id unless every id lies in ``0 .. count - 1``; returns sorted ints."""
    out = set()
    for i, value in enumerate(ids):
        rid = as_int(value)
        if not 0 <= rid < count:
            raise bad_value(f"Unknown region id {rid} in '{name}' (field {name}[{i}]): the "
                             f"region ids are 0 .. {count - 1}.", f"{name}[{i}]")
        out.add(rid)
    return sorted(out)


def check_elements(elements, shape, labels, name="elements"):
    """Parse design elements against the image (422 naming e.g. ``elements[2].x``).

    Returns
    -------
    list of dict
        The elements' canonical JSON (:meth:`DesignElement.to_dict`).
    """
    from painter.design import DesignError, DesignElement

    out = []
    for i, item in enumerate(elements):
        prefix = f"{name}[{i}]."
        try:
            element = DesignElement.from_dict(item, shape=shape, regions=labels, prefix=prefix)
        except DesignError as exc:
            field = exc.field or f"{name}[{i}]"
            message = str(exc)
            last = field.split(".")[-1]
            if last not in message:
                message = f"{field}: {message}"
            raise bad_value(message, field) from None
        out.append(element.to_dict())
    return out
