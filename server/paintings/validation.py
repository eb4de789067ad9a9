"""Checks of a painting request (``POST /api/v1/paintings``): 400 for the wrong
shape, 422 for values the engine cannot accept, both naming the field."""

from __future__ import annotations

import itertools
import re

from ..http import ApiError, bad_request, bad_value
from ..validation import (
    check_fields,
    check_params_shape,
    max_size_field,
    painter_field,
    preset_and_style,
    seed_field,
    type_name,
)
from .design import check_design_shape
from .painted import check_maps_shape
from .stored import LAYERED

__all__ = ["check_fit", "painting_parameters", "painter_params", "takes", "check_stroke_budget",
           "stroke_bound",
           "ORDERING_PATTERN", "VIDEO_ORDERING_PATTERN", "PAINTING_FIELDS", "OPTION_FIELDS"]

PAINTING_FIELDS = ("image_id", "painter", "preset", "params", "style", "seed", "max_size",
                   "ordering", "lighting", "regions", "elements", "zero_field_regions",
                   "image_weight", "weights", "density", "salience_model")

#: Request fields that are painter options, and the registry options each needs
#: (:data:`painter.painters.registry.OPTIONS`).
OPTION_FIELDS = {"ordering": ("ordering",), "lighting": ("lighting",),
                 "regions": ("regions", "style_map"), "elements": ("field",),
                 "zero_field_regions": ("field",), "image_weight": ("field",),
                 "weights": ("weights",),
                 "density": ("density",), "salience_model": ("salience_model",)}
#: The design inputs only the layered painter takes: region styles are its
#: styles (:func:`painter.studio.paint_designed` paints them).  The designed
#: field (elements, zero-field regions) goes to every painter taking ``field``.
DESIGN_FIELDS = ("regions",)


def takes(spec, field):
    """Whether the painter ``spec`` (a PainterSpec) takes the request field ``field``."""
    if field in DESIGN_FIELDS and spec.name != LAYERED:
        return False
    return all(option in spec.options for option in OPTION_FIELDS[field])


def painter_params(body, spec):
    """The preset and full parameters a body gives the painter ``spec``.

    ``params`` (full or partial) override the painter's ``preset`` or its
    defaults.  For the layered painter the preset defaults to impressionist
    and ``style`` is another name of ``params`` (giving both is a 400);
    other painters take no ``style``.

    Returns
    -------
    (str or None, dict)
        The preset's name and the full parameters as JSON.
    """
    from painter.errors import StyleError

    if spec.name == LAYERED:
        if "style" in body and "params" in body:
            raise bad_request("Give the layered painter's parameters as 'params' or as "
                              "'style', not both.", "params")
        preset, style = preset_and_style(body, "params" if "params" in body else "style")
        return preset.name, style.to_dict()
    if "style" in body:
        raise bad_request(f"'style' holds the layered painter's parameters; painter "
                          f"{spec.name!r} takes 'params'.", "style")
    preset = body.get("preset")
    if "preset" in body and not isinstance(preset, str):
        raise bad_request(f"'preset' must be a string, not {type_name(preset)}.", "preset")
    overrides = body.get("params", {})
    check_params_shape(spec.params, overrides, "params")
    try:
        params = spec.make_params(overrides, preset=preset)
    except StyleError as exc:
        field = ("preset" if exc.field == "preset" else
                 f"params.{exc.field}" if exc.field else "params")
        raise bad_value(str(exc), field) from None
    return preset, params.to_dict()


def check_fit(params, image):
    """Refuse parameters the painter cannot paint ``image`` with (a 422).

    ``params`` are :func:`painting_parameters`' result; the image is the one
    the painting is of, at the size it will be painted (``max_size``).
    """
    from painter.errors import StyleError
    from painter.imageio import resized_shape
    from painter.painters.registry import get_painter

    shape = resized_shape((image.height, image.width), params["max_size"])
    try:
        get_painter(params["painter"]).check_fit(params["params"], shape)
    except StyleError as exc:
        raise bad_value(str(exc), f"params.{exc.field}" if exc.field else "params") from None


def _ordering_pattern(*, salience=True):
    """The text forms of an ordering: its grammar, exactly (see painter.order)."""
    modes = {"H": "H\\((?:min|max|warm|cool)\\)", "S": "S\\((?:min|max)\\)",
             "V": "V\\((?:min|max)\\)"}
    bodies = "|".join("".join(modes[c] for c in order)
                      for order in itertools.permutations("HSV"))
    degrees = "(?:[0-9]|[1-9][0-9]|[12][0-9]{2}|3[0-5][0-9])(?:\\.[0-9]+)?"
    names = "random|salience" if salience else "random"
    return f"^(?:{names}|rgb-min|rgb-max|hsv:(?:{bodies})(?:@{degrees})?)$"


#: A regular expression (ECMA 262 and Python alike) of the accepted orderings.
ORDERING_PATTERN = _ordering_pattern()
#: The same for videos, which have no ``salience`` ordering.
VIDEO_ORDERING_PATTERN = _ordering_pattern(salience=False)


def painting_parameters(body):
    """Validate a ``POST /api/v1/paintings`` body.

    Returns
    -------
    dict
        ``image_id``, ``painter`` (name), ``preset`` (name or None),
        ``params`` (the painter's full parameters as a dict), ``seed`` (int or
        None), ``max_size``, ``ordering`` (canonical text), ``lighting`` and
        ``design`` (the design inputs' shape, or None), ``maps`` (the painted
        ``weights`` / ``density`` maps given, :mod:`.painted`) and ``salience_model``
        (the model a salience painting names, or None; resolved by the view).
    """
    check_fields(body, PAINTING_FIELDS)
    if "image_id" not in body:
        raise bad_request("'image_id' is required.", "image_id")
    image_id = body["image_id"]
    if not isinstance(image_id, str):
        raise bad_request(f"'image_id' must be a string, not {type_name(image_id)}.",
                          "image_id")
    spec = painter_field(body, default=LAYERED)
    for field in OPTION_FIELDS:
        if field in body and not takes(spec, field):
            takes_now = [f for f in OPTION_FIELDS if takes(spec, f)]
            raise bad_request(f"painter {spec.name!r} does not take {field} (it takes: "
                              f"{', '.join(takes_now) or 'none of the options'}).", field)
    preset, params = painter_params(body, spec)
    seed = seed_field(body)
    max_size = max_size_field(body)
    ordering = _ordering(body.get("ordering", "random"))
    lighting = body.get("lighting", True)
    if not isinstance(lighting, bool):
        raise bad_request(f"'lighting' must be a boolean, not {type_name(lighting)}.",
                          "lighting")
    design = check_design_shape(body)
    salience_model = body.get("salience_model")
    if salience_model is not None and (not isinstance(salience_model, str) or
                                       not salience_model):
        raise bad_request(f"'salience_model' must be a non-empty string, not "
                          f"{type_name(salience_model)}.", "salience_model")
    return {"image_id": image_id, "painter": spec.name, "preset": preset, "params": params,
            "seed": seed, "max_size": max_size, "ordering": ordering, "lighting": lighting,
            "design": design, "maps": check_maps_shape(body),
            "salience_model": salience_model}


def _ordering(ordering):
    """The canonical text of a request's ``ordering`` (400 / 422)."""
    from painter.order import parse_ordering

    if not isinstance(ordering, str):
        raise bad_request(f"'ordering' must be a string, not {type_name(ordering)}.",
                          "ordering")
    if not re.fullmatch(ORDERING_PATTERN, ordering):
        raise bad_value(f"Invalid 'ordering' {ordering[:80]!r}: expected random, salience, "
                        "rgb-min, rgb-max or hsv: followed by H(min|max|warm|cool), S(min|max) and "
                        "V(min|max) in any order, with an optional @<hue cut in [0, 360)>.",
                        "ordering")
    try:
        return parse_ordering(ordering).to_string()
    except ValueError as exc:
        raise bad_value(f"Invalid 'ordering': {exc}", "ordering") from None


def _coarser(spec, params, shape, bound):
    """The painter's parameters whose other end lowers the bound most, best first,
    as ``(name, value, bound there)`` (at most two)."""
    found = []
    for p in spec.parameters:
        if p.choices:
            continue
        for value in (p.min, p.max):
            if value == params.get(p.name):
                continue
            try:
                there = spec.stroke_bound({**params, p.name: value}, shape)
            except ValueError:
                continue
            if there < bound:
                found.append((there, p.name, value))
    best = {}
    for there, name, value in sorted(found):
        best.setdefault(name, (name, value, there))
    return list(best.values())[:2]


def stroke_bound(painter, params, design, shape):
    """The most strokes a painting can have at its working ``shape`` (the painter's
    ``estimate_strokes``; a layered painting with region styles at the finest of
    its own and its regions' styles)."""
    from painter.painters.registry import get_painter

    spec = get_painter(painter)
    if not isinstance(params, dict):           # a ParameterSet (a video's Style)
        params = params.to_dict()
    if painter == LAYERED:
        styles = [params] + [entry.get("style") or {} for entry in
                             ((design or {}).get("regions") or {}).get("styles", {}).values()]
        styles = [{**params, **s} for s in styles if s]
        params = {**params, "stroke_size": min(s["stroke_size"] for s in styles),
                  "grid_factor": min(s["grid_factor"] for s in styles),
                  "layers": max(s["layers"] for s in styles)}
    return spec, params, spec.stroke_bound(params, shape)


def check_stroke_budget(painter, params, design, image_shape, max_size, *, per="painting",
                        factor=1):
    """422 ``too_many_strokes`` before any work when a painting could have more than
    ``MAX_STROKES`` strokes (its painter's ``estimate_strokes`` at its working size,
    times ``factor``), naming the parameter that lowers the bound most (else
    ``max_size``) and saying what the bound is at a coarser value of it."""
    from flask import current_app

    from painter.imageio import resized_shape

    shape = resized_shape(image_shape, max_size)
    spec, params, bound = stroke_bound(painter, params, design, shape)
    estimate = bound * int(factor)
    limit = current_app.config["MAX_STROKES"]
    if estimate <= limit:
        return
    hints = _coarser(spec, params, shape, bound)
    advice = "; ".join(f"{name} {value:g} gives up to {there * int(factor):,}"
                       for name, value, there in hints)
    raise ApiError(422, "too_many_strokes",
                   f"This {per} could have up to {estimate:,} strokes ({painter} painter at "
                   f"{shape[1]} x {shape[0]} px, max_size {max_size}), more than the limit of "
                   f"{limit:,}: use a smaller max_size"
                   + (f" or change {' or '.join(repr(h[0]) for h in hints)} ({advice})."
                      if hints else "."),
                   field=hints[0][0] if hints else "max_size")
