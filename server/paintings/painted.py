"""Painted maps of a painting request: ``weights`` and ``density``.

A painter whose registry ``options`` hold ``weights`` (the relaxation
painter's w_app, how much detail each pixel asks for) or ``density`` (the
stippling painter's dot density) takes that map as brush strokes painted over
the photo, in its pixels (:mod:`painter.regions.painted`)::

    "weights": {"base": 1.0, "strokes": [{"points": [[x, y], ...], "radius": 12,
                                          "value": 0.2}, ...]}

or over an uploaded grey image instead of the constant ``base``
(``"image_id"``: one of the owner's images of the photo's aspect, its
luminance resized to the working size, 1 white), strokes optional then::

    "weights": {"image_id": "<id>", "strokes": [...]}

One implementation serves every such option (:data:`MAP_FIELDS`): the JSON's
shape is checked with the rest of the request (400), its values against the
image and the drawing limits (422, :func:`painted_maps`); the job stores the
checked maps in its ``design`` and the worker rasterises them at the painting's
working size (:func:`painter.regions.paint_weight_map`).
"""

from __future__ import annotations

import numpy as np

from ..http import bad_request, bad_value
from ..limits import check_shape_work
from ..validation import check_fields, is_number, type_name

__all__ = ["MAP_FIELDS", "MAP_KEYS", "check_maps_shape", "painted_maps", "base_map"]

#: Request fields that are painted maps; each is the registry option of its name.
MAP_FIELDS = ("weights", "density")
MAP_KEYS = ("base", "image_id", "strokes")
#: How far (relative) a base image's aspect may be from the photo's.
ASPECT_TOLERANCE = 0.02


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
        if "image_id" in value:
            if not isinstance(value["image_id"], str):
                raise bad_request(f"'{name}.image_id' must be a string, not "
                                  f"{type_name(value['image_id'])}.", f"{name}.image_id")
            if "base" in value:
                raise bad_request(f"Give '{name}.base' or '{name}.image_id' (the base map), "
                                  "not both.", f"{name}.image_id")
        if "base" in value and not is_number(value["base"]):
            raise bad_request(f"'{name}.base' must be a number in [0, 1], not "
                              f"{type_name(value['base'])}.", f"{name}.base")
        if "strokes" not in value and "image_id" not in value:
            raise bad_request(f"'{name}.strokes' is required (or an 'image_id').",
                              f"{name}.strokes")
        strokes = value.get("strokes", [])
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
        out[name] = {"base": value.get("base", 1.0), "image_id": value.get("image_id"),
                     "strokes": strokes}
    return out


def painted_maps(maps, image):
    """The value checks (422) of painted maps on ``image`` (an Image row).

    Returns
    -------
    dict
        ``{name: {"base": float, "strokes": [{"points", "radius", "value"}]}}``
        (``"image_id"`` in place of ``"base"`` for a map over an uploaded
        image), canonical (floats), as a job stores them.
    """
    from painter.regions.painted import PaintedMapError, check_painted_strokes

    out = {}
    shape = (image.height, image.width)
    for name, value in maps.items():
        if value["image_id"] is not None:
            _check_base_image(value["image_id"], image, f"{name}.image_id")
        check_shape_work(value["strokes"], shape, field=f"{name}.strokes", brushes=True)
        try:
            checked = check_painted_strokes(value["strokes"], shape, base=value["base"])
        except PaintedMapError as exc:
            raise bad_value(f"{name}.{exc}", f"{name}.{exc.field}") from None
        base = ({"image_id": value["image_id"]} if value["image_id"] is not None
                else {"base": float(value["base"])})
        out[name] = {**base,
                     "strokes": [{"points": points.tolist(), "radius": radius, "value": v}
                                 for points, radius, v in checked]}
    return out


def _check_base_image(image_id, photo, field):
    """404 unless the owner has the image; 422 unless it has the photo's aspect."""
    from ..http import owned
    from ..models import Image

    base = owned(Image, image_id, "image", field=field)
    aspect, own = base.width / base.height, photo.width / photo.height
    if abs(aspect - own) > ASPECT_TOLERANCE * own:
        raise bad_value(f"{field}: the image is {base.width}x{base.height}, not of the "
                        f"photo's aspect ({photo.width}x{photo.height}).", field)


def base_map(db, painted, shape):
    """The base a stored map is painted over at the working ``shape``: its number, or
    its image's luminance resized (area average) to ``shape``.

    Raises
    ------
    ValueError
        When the base image was deleted since the job was queued.
    """
    from painter.fields.gradients import luminance
    from painter.imageio import resize_area

    from ..images.service import image_pixels
    from ..models import Image

    if painted.get("image_id") is None:
        return painted["base"]
    row = db.get(Image, painted["image_id"])
    if row is None:
        raise ValueError("The image the painted map was painted over has been deleted.")
    grey = luminance(image_pixels(row))
    return np.clip(resize_area(grey, (shape[1], shape[0])), 0.0, 1.0)
