"""Projects: one photo with everything the studio holds about painting it, as one JSON file.

A project file (``"format": "painterly.project"``, ``"version": 1``) holds
the photo (base64, optional when a photo is given separately), the painter,
its preset and the parameters changed from it, the painting options (seed,
size, stroke order, lighting), the regions (a 16-bit label PNG in base64, the
regions' names and colours, how they were made and each styled region's
preset and parameters), the design elements, the zero-field regions, the
painted detail / density maps and the history of paintings made.  The studio
saves projects on the server in this form (with the photo and the labels
kept as server resources), exports and imports it, and ``painterly paint
--project FILE.json`` paints it.

:func:`parse_project` checks a document's structure (a bad one raises
:class:`ProjectError` naming the field); :func:`project_inputs` turns a
project into what the engine paints (every parameter checked by its
painter) and :func:`paint_project` paints it, as the server's worker paints a
job with the same inputs.  :data:`PROJECT_SCHEMA` is the format as JSON
Schema.
"""

from __future__ import annotations

import base64
import binascii
import math
import re
from dataclasses import dataclass, field

from .errors import PainterError

__all__ = [
    "FORMAT",
    "MAX_NAME_LENGTH",
    "PROJECT_SCHEMA",
    "VERSION",
    "Project",
    "ProjectError",
    "ProjectInputs",
    "decode_base64",
    "encode_base64",
    "paint_project",
    "parse_project",
    "project_inputs",
]

FORMAT = "painterly.project"
VERSION = 1
MAX_NAME_LENGTH = 200

_OPTION_DEFAULTS = {"seed": None, "max_size": 1024, "ordering": "random", "lighting": True}
_TOP_FIELDS = ("format", "version", "name", "photo", "painter", "preset", "params", "options",
               "regions", "elements", "zero_field_regions", "maps", "paintings", "studio")
_REGION_FIELDS = ("labels", "segmentation_id", "regions", "mode", "method", "granularity",
                  "shapes", "merges", "styles")
_MAP_NAMES = ("weights", "density")
_ID_KEY = re.compile(r"0|[1-9][0-9]{0,5}")


class ProjectError(PainterError, ValueError):
    """A project document that cannot be read; ``field`` names the part at fault
    (dotted, e.g. ``"regions.styles.2.params"``)."""

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


def _type_name(value):
    return "null" if value is None else {dict: "object", list: "array", str: "string",
                                         bool: "boolean"}.get(type(value), type(value).__name__)


def _expect(value, kind, name):
    checks = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
              "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
              "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
              "number": lambda v: (isinstance(v, (int, float)) and not isinstance(v, bool)
                                   and math.isfinite(v))}
    if not checks[kind](value):
        raise ProjectError(f"'{name}' must be {'an' if kind[0] in 'aeiou' else 'a'} {kind}, "
                           f"not {_type_name(value)}", field=name)
    return value


def _only(obj, allowed, name):
    for key in obj:
        if key not in allowed:
            where = f"'{name}'" if name else "the project"
            raise ProjectError(f"unknown field {key!r} in {where}; known: "
                               f"{', '.join(allowed)}", field=f"{name}.{key}" if name else key)


def decode_base64(text, name):
    """The bytes of a base64 string (``ProjectError`` naming ``name`` when it is not)."""
    _expect(text, "string", name)
    try:
        return base64.b64decode(text.encode("ascii"), validate=True)
    except (binascii.Error, ValueError, UnicodeEncodeError):
        raise ProjectError(f"'{name}' is not valid base64", field=name) from None


def encode_base64(data):
    """``data`` as a base64 string."""
    return base64.b64encode(data).decode("ascii")


@dataclass(frozen=True)
class Project:
    """A parsed project document (see the module docstring).

    ``photo`` and ``labels`` are the decoded bytes (None when the document
    does not embed them); ``document`` is the document as given, minus those
    two (what a server stores).
    """

    name: str
    painter: str
    preset: str | None
    params: dict
    options: dict
    photo: bytes | None = None
    photo_size: tuple | None = None           # (width, height) the document states
    regions: dict | None = None
    labels: bytes | None = None
    elements: list = field(default_factory=list)
    zero_field_regions: list = field(default_factory=list)
    maps: dict = field(default_factory=dict)
    paintings: list = field(default_factory=list)
    document: dict = field(default_factory=dict)


def _check_options(options):
    _expect(options, "object", "options")
    _only(options, tuple(_OPTION_DEFAULTS), "options")
    out = dict(_OPTION_DEFAULTS)
    if options.get("seed") is not None:
        seed = _expect(options["seed"], "integer", "options.seed")
        if not 0 <= seed < 2 ** 63:
            raise ProjectError(f"'options.seed' must be in [0, 2^63), got {seed}",
                               field="options.seed")
        out["seed"] = seed
    if "max_size" in options:
        size = _expect(options["max_size"], "integer", "options.max_size")
        if not 16 <= size <= 4096:
            raise ProjectError(f"'options.max_size' must be in [16, 4096], got {size}",
                               field="options.max_size")
        out["max_size"] = size
    if "ordering" in options:
        out["ordering"] = _expect(options["ordering"], "string", "options.ordering")
    if "lighting" in options:
        out["lighting"] = _expect(options["lighting"], "boolean", "options.lighting")
    return out


def _check_params(params, name):
    _expect(params, "object", name)
    for key, value in params.items():
        if not isinstance(value, (int, float, str, bool)) or (
                isinstance(value, float) and not math.isfinite(value)):
            raise ProjectError(f"'{name}.{key}' must be a number, string or boolean, not "
                               f"{_type_name(value)}", field=f"{name}.{key}")
    return dict(params)


def _check_regions(regions):
    _expect(regions, "object", "regions")
    _only(regions, _REGION_FIELDS, "regions")
    out = {}
    if "segmentation_id" in regions and regions["segmentation_id"] is not None:
        out["segmentation_id"] = _expect(regions["segmentation_id"], "string",
                                         "regions.segmentation_id")
    listed = _expect(regions.get("regions", []), "array", "regions.regions")
    names = []
    for i, entry in enumerate(listed):
        where = f"regions.regions[{i}]"
        _expect(entry, "object", where)
        _only(entry, ("id", "name", "color", "area"), where)
        rid = _expect(entry.get("id"), "integer", f"{where}.id")
        if rid != i:
            raise ProjectError(f"'{where}.id' must be {i} (regions are listed by id)",
                               field=f"{where}.id")
        entry_name = _expect(entry.get("name", f"Region {i}"), "string", f"{where}.name")
        if not entry_name.strip():
            raise ProjectError(f"'{where}.name' must not be empty", field=f"{where}.name")
        color = entry.get("color", [0.5, 0.5, 0.5])
        _expect(color, "array", f"{where}.color")
        if len(color) != 3 or not all(isinstance(c, (int, float)) and not isinstance(c, bool)
                                      and 0 <= c <= 1 for c in color):
            raise ProjectError(f"'{where}.color' must be three numbers in [0, 1]",
                               field=f"{where}.color")
        names.append({"id": rid, "name": entry_name, "color": [float(c) for c in color]})
    out["regions"] = names
    mode = regions.get("mode")
    if mode is not None and mode not in ("auto", "shapes", "labels"):
        raise ProjectError(f"'regions.mode' must be 'auto', 'shapes' or 'labels', not "
                           f"{mode!r}", field="regions.mode")
    out["mode"] = mode
    if regions.get("method") is not None:
        out["method"] = _expect(regions["method"], "string", "regions.method")
    if regions.get("granularity") is not None:
        out["granularity"] = _expect(regions["granularity"], "number", "regions.granularity")
    out["shapes"] = list(_expect(regions.get("shapes", []), "array", "regions.shapes"))
    merges = _expect(regions.get("merges", []), "array", "regions.merges")
    for i, group in enumerate(merges):
        _expect(group, "array", f"regions.merges[{i}]")
        for j, name in enumerate(group):
            _expect(name, "string", f"regions.merges[{i}][{j}]")
    out["merges"] = [list(g) for g in merges]
    styles = _expect(regions.get("styles", {}), "object", "regions.styles")
    checked = {}
    for key, entry in styles.items():
        where = f"regions.styles.{key}"
        if not _ID_KEY.fullmatch(key):
            raise ProjectError(f"region style key {key!r} is not a region id", field=where)
        if names and int(key) >= len(names):
            raise ProjectError(f"region style {key!r}: the project has regions 0 .. "
                               f"{len(names) - 1}", field=where)
        _expect(entry, "object", where)
        _only(entry, ("preset", "params"), where)
        item = {}
        if entry.get("preset") is not None:
            item["preset"] = _expect(entry["preset"], "string", f"{where}.preset")
        item["params"] = _check_params(entry.get("params", {}), f"{where}.params")
        checked[key] = item
    out["styles"] = checked
    return out


def _check_maps(maps):
    _expect(maps, "object", "maps")
    _only(maps, _MAP_NAMES, "maps")
    out = {}
    for name, value in maps.items():
        if value is None:
            continue
        _expect(value, "object", f"maps.{name}")
        _only(value, ("base", "strokes"), f"maps.{name}")
        base = _expect(value.get("base", 1.0), "number", f"maps.{name}.base")
        strokes = _expect(value.get("strokes", []), "array", f"maps.{name}.strokes")
        out[name] = {"base": float(base), "strokes": list(strokes)}
    return out


def parse_project(data, *, require_photo=False):
    """Check a project document and return it as a :class:`Project`.

    Parameters
    ----------
    data : dict
        The parsed JSON of a project file, or a server's stored project.
    require_photo : bool, optional, keyword-only
        Whether the photo must be embedded (an import; the CLI without an
        input photo).

    Returns
    -------
    Project

    Raises
    ------
    ProjectError
        For a document that is not a project of a known version, or a field
        of the wrong type or out of range, naming it.
    """
    if not isinstance(data, dict):
        raise ProjectError(f"a project is a JSON object, not {_type_name(data)}")
    if data.get("format") != FORMAT:
        raise ProjectError(f"not a project file: 'format' must be {FORMAT!r}, got "
                           f"{data.get('format')!r}", field="format")
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ProjectError(f"'version' must be a positive integer, got {version!r}",
                           field="version")
    if version > VERSION:
        raise ProjectError(f"project version {version} is newer than this Painterly reads "
                           f"(up to {VERSION}); update Painterly", field="version")
    _only(data, _TOP_FIELDS, "")
    name = _expect(data.get("name", "Untitled"), "string", "name").strip() or "Untitled"
    if len(name) > MAX_NAME_LENGTH:
        raise ProjectError(f"'name' is longer than {MAX_NAME_LENGTH} characters", field="name")
    painter = _expect(data.get("painter", "layered"), "string", "painter")
    preset = data.get("preset")
    if preset is not None:
        _expect(preset, "string", "preset")
    params = _check_params(data.get("params", {}), "params")
    options = _check_options(data.get("options", {}))

    photo = photo_size = None
    if data.get("photo") is not None:
        _expect(data["photo"], "object", "photo")
        _only(data["photo"], ("media_type", "width", "height", "data"), "photo")
        if "width" in data["photo"] or "height" in data["photo"]:
            width = _expect(data["photo"].get("width"), "integer", "photo.width")
            height = _expect(data["photo"].get("height"), "integer", "photo.height")
            if width < 1 or height < 1:
                raise ProjectError("'photo.width' and 'photo.height' must be positive",
                                   field="photo")
            photo_size = (width, height)
        if "data" in data["photo"]:
            photo = decode_base64(data["photo"]["data"], "photo.data")
    if require_photo and photo is None:
        raise ProjectError("the project has no photo: 'photo.data' (base64) is required",
                           field="photo.data")

    regions = labels = None
    if data.get("regions") is not None:
        regions = _check_regions(data["regions"])
        if data["regions"].get("labels") is not None:
            labels = decode_base64(data["regions"]["labels"], "regions.labels")
    elements = _expect(data.get("elements", []), "array", "elements")
    for i, element in enumerate(elements):
        _expect(element, "object", f"elements[{i}]")
    zero = _expect(data.get("zero_field_regions", []), "array", "zero_field_regions")
    for i, rid in enumerate(zero):
        if _expect(rid, "integer", f"zero_field_regions[{i}]") < 0:
            raise ProjectError(f"'zero_field_regions[{i}]' must not be negative",
                               field=f"zero_field_regions[{i}]")
    maps = _check_maps(data.get("maps", {}))
    paintings = _expect(data.get("paintings", []), "array", "paintings")
    for i, entry in enumerate(paintings):
        _expect(entry, "object", f"paintings[{i}]")
    if data.get("studio") is not None:
        _expect(data["studio"], "object", "studio")

    document = {k: v for k, v in data.items() if k != "photo"}
    if photo_size is not None:
        document["photo"] = {"width": photo_size[0], "height": photo_size[1]}
    if document.get("regions") is not None:
        document["regions"] = {k: v for k, v in document["regions"].items() if k != "labels"}
    return Project(name=name, painter=painter, preset=preset, params=params, options=options,
                   photo=photo, photo_size=photo_size, regions=regions, labels=labels,
                   elements=[dict(e) for e in elements], zero_field_regions=list(zero),
                   maps=maps, paintings=[dict(p) for p in paintings], document=document)


@dataclass(frozen=True)
class ProjectInputs:
    """What a project paints with, checked by its painter (:func:`project_inputs`).

    ``spec`` is the painter's :class:`~painter.painters.registry.PainterSpec`,
    ``params`` its full parameters, ``region_map`` and ``region_styles``
    (region id -> full :class:`~painter.style.Style`) at the photo's size,
    ``elements`` the design elements in the photo's pixels.
    """

    spec: object
    params: object
    options: dict
    region_map: object = None
    region_styles: dict | None = None
    elements: list = field(default_factory=list)
    zero_field_regions: list = field(default_factory=list)
    maps: dict = field(default_factory=dict)


def _region_map(project, shape):
    from .regions import Region, RegionError, RegionMap

    if project.labels is None:
        raise ProjectError("the project's regions have no label map: 'regions.labels' "
                           "(a base64 label PNG) is required to paint them",
                           field="regions.labels")
    try:
        stored = RegionMap.from_label_png(project.labels)
    except (RegionError, PainterError) as exc:
        raise ProjectError(f"'regions.labels': {exc}", field="regions.labels") from None
    listed = project.regions.get("regions") or []
    if listed and len(listed) == stored.count:
        stored = RegionMap(stored.labels, tuple(Region(r["id"], r["name"], tuple(r["color"]))
                                                for r in listed))
    if stored.shape != tuple(shape):
        stored = stored.resized(shape)
    return stored


def project_inputs(project, shape):
    """Check a project's painter, parameters and design for a photo of ``shape``.

    Parameters
    ----------
    project : Project
    shape : (int, int)
        ``(H, W)`` of the photo painted.  When it differs from the project's
        photo, regions, elements and painted maps are taken to it.

    Returns
    -------
    ProjectInputs

    Raises
    ------
    ProjectError
        For an unknown painter or preset, a bad parameter (naming it), or a
        design that does not fit the photo.
    """
    from .errors import StyleError
    from .fields.design import DesignError, as_elements
    from .fields.design.scaling import scale_elements
    from .painters.registry import get_painter
    from .style import Style, get_preset

    shape = (int(shape[0]), int(shape[1]))
    try:
        spec = get_painter(project.painter)
    except (StyleError, KeyError, ValueError) as exc:
        raise ProjectError(str(exc), field="painter") from None
    try:
        params = spec.make_params(project.params, preset=project.preset)
    except StyleError as exc:
        sub = "preset" if exc.field == "preset" else (
            f"params.{exc.field}" if exc.field else "params")
        raise ProjectError(f"'{sub}': {exc}", field=sub) from None
    options = {"ordering": project.options["ordering"], "lighting": project.options["lighting"]}
    options = {k: v for k, v in options.items() if k in spec.options}
    source = shape if project.photo_size is None else (project.photo_size[1],
                                                       project.photo_size[0])
    region_map = region_styles = None
    if project.regions is not None and project.regions.get("styles") and \
            "regions" in spec.options and "style_map" in spec.options:
        region_map = _region_map(project, shape)
        region_styles = {}
        base = Style.from_dict(params.to_dict()) if hasattr(params, "to_dict") else params
        for key, entry in project.regions["styles"].items():
            where = f"regions.styles.{key}"
            rid = int(key)
            if rid >= region_map.count:
                raise ProjectError(f"region style {key!r}: the label map has regions 0 .. "
                                   f"{region_map.count - 1}", field=where)
            try:
                start = get_preset(entry["preset"]).style if "preset" in entry else base
                region_styles[rid] = Style.from_dict(entry["params"], base=start)
            except StyleError as exc:
                sub = f"{where}.params.{exc.field}" if exc.field else where
                raise ProjectError(f"'{sub}': {exc}", field=sub) from None
    elements, zero = [], []
    if "field" in spec.options:
        try:
            elements = as_elements(project.elements)
            if source != shape:
                elements = scale_elements(elements, source, shape)
            for i, element in enumerate(elements):
                element.validate(shape, prefix=f"elements[{i}].")
        except (DesignError, TypeError, ValueError) as exc:
            raise ProjectError(f"elements: {exc}", field=getattr(exc, "field", None)
                               or "elements") from None
        zero = list(project.zero_field_regions)
        if zero:
            count = 1
            if project.regions is not None and project.labels is not None:
                if region_map is None:
                    region_map = _region_map(project, shape)
                count = region_map.count
            bad = [rid for rid in zero if rid >= count]
            if bad:
                raise ProjectError(f"zero-field region {bad[0]} is not a region of the "
                                   f"project (0 .. {count - 1})", field="zero_field_regions")
    maps = {name: project.maps[name] for name in _MAP_NAMES
            if name in project.maps and name in spec.options}
    return ProjectInputs(spec=spec, params=params, options=options, region_map=region_map,
                         region_styles=region_styles, elements=elements,
                         zero_field_regions=zero, maps=maps)


def paint_project(project, image, *, seed=None, max_size=None, progress=None):
    """Paint ``image`` as ``project`` says: its painter, style, regions and elements.

    Parameters
    ----------
    project : Project
    image : (H, W, 3) float32 ndarray
        The photo at its own size (the project's, or another one: regions
        and elements are taken to its size).  Not modified.
    seed : int, optional, keyword-only
        Default the project's seed, else 0.
    max_size : int, optional, keyword-only
        Longest side of the painting; default the project's ``max_size``.
    progress : callable, optional, keyword-only

    Returns
    -------
    Painting
    """
    from .imageio import check_image, resize_to_max
    from .painters.registry import paint_with
    from .regions import paint_weight_map
    from .studio import designed_field, paint_designed
    from .style import Style

    image = check_image(image)
    inputs = project_inputs(project, image.shape[:2])
    if seed is None:
        seed = project.options["seed"] if project.options["seed"] is not None else 0
    if max_size is None:
        max_size = project.options["max_size"]
    spec = inputs.spec
    if spec.name == "layered":
        return paint_designed(image, Style.from_dict(inputs.params.to_dict()), seed=seed,
                              max_size=max_size, regions=inputs.region_map,
                              region_styles=inputs.region_styles, elements=inputs.elements,
                              zero_field_regions=inputs.zero_field_regions,
                              progress=progress, **inputs.options)
    pixels = resize_to_max(image, max_size)
    options = dict(inputs.options)
    if "field" in spec.options and (inputs.elements or inputs.zero_field_regions):
        field_ = designed_field(pixels, image.shape[:2], elements=inputs.elements,
                                zero_field_regions=inputs.zero_field_regions)
        if field_ is not None:
            options["field"] = field_
    for name, painted in inputs.maps.items():
        options[name] = paint_weight_map(pixels.shape[:2], painted["strokes"],
                                         base=painted["base"], source_shape=image.shape[:2])
    return paint_with(spec, pixels, inputs.params, seed=seed, progress=progress, **options)


def _schema():
    number = {"type": "number"}
    params = {"type": "object", "additionalProperties": {"type": ["number", "string", "boolean"]},
              "description": "Parameters changed from the preset (or the painter's defaults)."}
    region = {"type": "object", "required": ["id"], "additionalProperties": False,
              "properties": {"id": {"type": "integer", "minimum": 0},
                             "name": {"type": "string"},
                             "color": {"type": "array", "items": number, "minItems": 3,
                                       "maxItems": 3},
                             "area": {"type": "integer"}}}
    painted = {"type": ["object", "null"], "additionalProperties": False,
               "properties": {"base": number, "strokes": {"type": "array"}}}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "painterly.project.v1",
        "title": "Painterly project",
        "description": "A photo and everything the studio holds about painting it "
                       "(painter.project).",
        "type": "object", "required": ["format", "version"], "additionalProperties": False,
        "properties": {
            "format": {"const": FORMAT},
            "version": {"type": "integer", "minimum": 1, "maximum": VERSION},
            "name": {"type": "string", "maxLength": MAX_NAME_LENGTH},
            "photo": {"type": ["object", "null"], "additionalProperties": False,
                      "properties": {"media_type": {"type": "string"},
                                     "width": {"type": "integer", "minimum": 1},
                                     "height": {"type": "integer", "minimum": 1},
                                     "data": {"type": "string", "contentEncoding": "base64"}}},
            "painter": {"type": "string", "default": "layered"},
            "preset": {"type": ["string", "null"]},
            "params": params,
            "options": {"type": "object", "additionalProperties": False,
                        "properties": {"seed": {"type": ["integer", "null"], "minimum": 0},
                                       "max_size": {"type": "integer", "minimum": 16,
                                                    "maximum": 4096},
                                       "ordering": {"type": "string"},
                                       "lighting": {"type": "boolean"}}},
            "regions": {"type": ["object", "null"], "additionalProperties": False,
                        "properties": {
                            "labels": {"type": "string", "contentEncoding": "base64",
                                       "description": "16-bit label PNG, value = region id, "
                                                      "at the photo's size."},
                            "segmentation_id": {"type": ["string", "null"],
                                                "description": "The server's segmentation "
                                                               "(stored projects only)."},
                            "regions": {"type": "array", "items": region},
                            "mode": {"enum": ["auto", "shapes", "labels", None]},
                            "method": {"type": "string"}, "granularity": number,
                            "shapes": {"type": "array"},
                            "merges": {"type": "array",
                                       "items": {"type": "array", "items": {"type": "string"}}},
                            "styles": {"type": "object",
                                       "propertyNames": {"pattern": "^(0|[1-9][0-9]{0,5})$"},
                                       "additionalProperties": {
                                           "type": "object", "additionalProperties": False,
                                           "properties": {"preset": {"type": "string"},
                                                          "params": params}}}}},
            "elements": {"type": "array", "items": {"type": "object"},
                         "description": "Design elements, the field designer's JSON, in the "
                                        "photo's pixels."},
            "zero_field_regions": {"type": "array", "items": {"type": "integer", "minimum": 0}},
            "maps": {"type": "object", "additionalProperties": False,
                     "properties": {"weights": painted, "density": painted}},
            "paintings": {"type": "array", "items": {"type": "object"},
                          "description": "The paintings made in the project, latest last."},
            "studio": {"type": ["object", "null"],
                       "description": "What the studio keeps besides (e.g. the running job)."},
        },
    }


#: The project format as a JSON Schema (draft 2020-12).
PROJECT_SCHEMA = _schema()
