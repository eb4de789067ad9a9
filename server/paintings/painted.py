"""Painted maps of a painting request: ``weights`` and ``density``.

A painter whose registry ``options`` hold ``weights`` (the relaxation
painter's w_app, how much detail each pixel asks for) or ``density`` (the
stippling painter's dot density) takes that map as brush strokes painted over
the photo, in its pixels (:mod:`painter.regions.painted`)::

    "weights": {"base": 1.0, "strokes": [{"points": [[x, y], ...], "radius": 12,
                                          "value": 0.2}, ...]}

One implementation serves every such option (:data:`MAP_FIELDS`): the JSON's
shape is checked with the rest of the request (400), its values against the
image and the drawing limits (422, :func:`painted_maps`); the job stores the
checked maps in its ``design`` and the worker rasterises them at the painting's
working size (:func:`painter.regions.paint_weight_map`).
"""

from __future__ import annotations

from ..http import bad_request, bad_value
from ..limits import check_shape_work
from ..validation import check_fields, is_number, type_name

__all__ = ["MAP_FIELDS", "MAP_KEYS", "check_maps_shape", "painted_maps"]

#: Request fields that are painted maps; each is the registry option of its name.
MAP_FIELDS = ("weights", "density")
MAP_KEYS = ("base", "strokes")


def check_maps_shape(body):
    """The shape checks (400) of the painted maps a body has.

    Returns
    -------
    dict
        ``{name: {"base": float, "strokes": [...]}}`` for the maps given.
    """
    from painter.regions.painted import STROKE_KEYS

    out = {}
    for name in MAP_FIELDS:
        if name not in body:
            continue
        value = body[name]
        if not isinstance(value, dict):
            raise bad_request(f"'{name}' must be an object with 'strokes' and an optional "
                              f"'base', not {type_name(value)}.", name)
        check_fields(value, MAP_KEYS, where=name)
        if "base" in value and not is_number(value["base"]):
            raise bad_request(f"'{name}.base' must be a number in [0, 1], not "
                              f"{type_name(value['base'])}.", f"{name}.base")
        if "strokes" not in value:
            raise bad_request(f"'{name}.strokes' is required.", f"{name}.strokes")
        strokes = value["strokes"]
        if not isinstance(strokes, list):
            raise bad_request(f"'{name}.strokes' must be an array of strokes, not "
                              f"{type_name(strokes)}.", f"{name}.strokes")
        for i, item in enumerate(strokes):
            where = f"{name}.strokes[{i}]"
            if not isinstance(item, dict):
                raise bad_request(f"'{where}' must be an object, not {type_name(item)}.", where)
            check_fields(item, STROKE_KEYS, where=where)
            if not isinstance(item.get("points"), list):
                raise bad_request(f"'{where}.points' must be an array of [x, y] points.",
                                  f"{where}.points")
            for key in ("radius", "value"):
                if key in item and not is_number(item[key]):
                    raise bad_request(f"'{where}.{key}' must be a number, not "
                                      f"{type_name(item[key])}.", f"{where}.{key}")
        out[name] = {"base": value.get("base", 1.0), "strokes": strokes}
    return out


def painted_maps(maps, image):
    """The value checks (422) of painted maps on ``image`` (an Image row).

    Returns
    -------
    dict
        ``{name: {"base": float, "strokes": [{"points", "radius", "value"}]}}``,
        canonical (floats), as a job stores them.
    """
    from painter.regions.painted import PaintedMapError, check_painted_strokes

    out = {}
    shape = (image.height, image.width)
    for name, value in maps.items():
        check_shape_work(value["strokes"], shape, field=f"{name}.strokes", brushes=True)
        try:
            checked = check_painted_strokes(value["strokes"], shape, base=value["base"])
        except PaintedMapError as exc:
            raise bad_value(f"{name}.{exc}", f"{name}.{exc.field}") from None
        out[name] = {"base": float(value["base"]),
                     "strokes": [{"points": points.tolist(), "radius": radius, "value": v}
                                 for points, radius, v in checked]}
    return out
