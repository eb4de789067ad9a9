"""Checks of the regions feature's requests: segmentations, region ids and region
styles (also used by painting requests and the field preview)."""

from __future__ import annotations

import re

from ..http import ApiError, bad_request, bad_value
from ..validation import as_int, check_fields, check_style_shape, is_number, type_name

__all__ = ["segmentation_request", "check_shapes", "check_base", "feather_field", "region_error", "check_region_styles_shape",
           "region_styles", "check_id_list_shape", "check_region_ids", "style_param",
           "REGION_STYLE_FIELDS"]

SEGMENT_FIELDS = ("method", "granularity", "shapes", "base")
REGION_STYLE_FIELDS = ("preset", "style")


def segmentation_request(body):
    """Check a ``POST .../segmentations`` body.

    Returns
    -------
    dict
        ``{"shapes": [...], "base"?: str}`` or ``{"method": str, "granularity": float}``.
    """
    from painter.regions import METHODS

    check_fields(body, SEGMENT_FIELDS)
    if "shapes" in body:
        for key in ("method", "granularity"):
            if key in body:
                raise bad_request(f"Give either 'shapes' or 'method' and 'granularity', "
                                  f"not both (field {key}).", key)
        out = {"shapes": check_shapes(body["shapes"])}
        if "base" in body:
            out["base"] = check_base(body["base"])
        return out
    if "base" in body:
        raise bad_request("'base' needs 'shapes': the shapes drawn over that segmentation.",
                          "base")
    method = body.get("method", "mean_shift")
    if not isinstance(method, str):
        raise bad_request(f"'method' must be a string, not {type_name(method)}.", "method")
    if method not in METHODS:
        raise bad_value(f"Unknown segmentation 'method' {method[:60]!r}; expected one of "
                        f"{', '.join(METHODS)}.", "method")
    granularity = body.get("granularity", 0.5)
    if not is_number(granularity):
        raise bad_request(f"'granularity' must be a number, not {type_name(granularity)}.",
                          "granularity")
    granularity = float(granularity)
    if not 0.0 <= granularity <= 1.0:
        raise bad_value(f"'granularity' must lie in [0, 1], got {granularity!r}.",
                        "granularity")
    return {"method": method, "granularity": granularity}


def check_base(base):
    """400 unless ``base`` (the segmentation shapes are drawn over) is an id string."""
    if not isinstance(base, str):
        raise bad_request(f"'base' must be a segmentation id string, not {type_name(base)}.",
                          "base")
    return base


def feather_field(body, field="feather"):
    """The optional feather width of ``body`` in pixels (0 when absent): 400 unless an
    integer, 422 outside ``[0, MAX_FEATHER]``."""
    from painter.regions.feather import MAX_FEATHER

    if field.rsplit(".", 1)[-1] not in body:
        return 0
    value = body[field.rsplit(".", 1)[-1]]
    width = as_int(value)
    if width is None:
        raise bad_request(f"'{field}' must be an integer number of pixels, not "
                          f"{type_name(value)}.", field)
    if not 0 <= width <= MAX_FEATHER:
        raise bad_value(f"'{field}' must lie in [0, {MAX_FEATHER}] pixels, got {width}.", field)
    return width


def check_shapes(shapes):
    """400 unless ``shapes`` is an array of objects; returns it."""
    if not isinstance(shapes, list):
        raise bad_request(f"'shapes' must be an array of shape objects, not "
                          f"{type_name(shapes)}.", "shapes")
    for i, item in enumerate(shapes):
        if not isinstance(item, dict):
            raise bad_request(f"'shapes[{i}]' must be an object, not {type_name(item)}.",
                              f"shapes[{i}]")
    return shapes


def region_error(exc, field):
    """422 for a RegionError; shape errors name ``shapes[i]``."""
    message = str(exc)
    match = re.match(r"shape (\d+)", message)
    if field == "shapes" and match:
        field = f"shapes[{match.group(1)}]"
        message = f"{field}: {message}"
    elif field not in message:
        message = f"{field}: {message}"
    return ApiError(422, "invalid_value", message, field=field)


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
        check_fields(entry, REGION_STYLE_FIELDS, where=field)
        if "preset" in entry and not isinstance(entry["preset"], str):
            raise bad_request(f"'{field}.preset' must be a string, not "
                              f"{type_name(entry['preset'])}.", f"{field}.preset")
        if "style" in entry:
            check_style_shape(entry["style"], f"{field}.style")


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


def style_param(name, field="param"):
    """The name of a style parameter a style map can show (400 / 422 otherwise)."""
    from painter.style import NUMERIC_FIELDS

    if not isinstance(name, str):
        raise bad_request(f"'{field}' must be a string, not {type_name(name)}.", field)
    if name not in NUMERIC_FIELDS:
        raise bad_value(f"Unknown style parameter {name[:60]!r} in '{field}'; known: "
                        f"{', '.join(NUMERIC_FIELDS)}.", field)
    return name
