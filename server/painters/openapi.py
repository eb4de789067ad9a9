"""OpenAPI of the painters feature, built from the registry when the document is:
for every painter, its parameters' schemas (full and partial) and its description.

``<Name>Params`` (every parameter) and ``<Name>ParamsOverrides`` (any of them)
are what ``params`` of a painting request and of a painting are, ``<Name>Painter``
what ``GET /api/v1/painters/<name>`` answers (see
:func:`server.schema.painter_schema_name`).
"""

from __future__ import annotations

from ..schema import ERROR_TEXT, errors, ok, painter_schema_name, ref

__all__ = ["schemas", "paths", "params_ref", "overrides_ref"]


def params_ref(name):
    """The schema of every parameter of the painter ``name``."""
    return ref(painter_schema_name(name, "Params"))


def overrides_ref(name):
    """The schema of a partial parameter object of the painter ``name``."""
    return ref(painter_schema_name(name, "ParamsOverrides"))


def _full(spec):
    schema = spec.params.schema()
    return dict(schema, required=list(schema["properties"]))


def _painter(spec):
    from painter.painters.registry import OPTIONS

    text = {"type": "string"}
    preset = {"type": "object",
              "required": ["name", "label", "description", "source", "params"],
              "properties": {"name": {"type": "string", "enum": list(spec.presets)},
                             "label": text, "description": text, "source": text,
                             "params": params_ref(spec.name)}}
    return {
        "type": "object",
        "required": ["name", "label", "description", "source", "parameters", "schema",
                     "defaults", "presets", "options"],
        "description": f"The painter {spec.name!r}: {spec.label}.",
        "properties": {
            "name": {"type": "string", "enum": [spec.name]},
            "label": text, "description": text, "source": text,
            "parameters": {"type": "array",
                           "items": ref("PainterParameter"),
                           "description": "Every parameter, in declaration order."},
            "schema": {"type": "object",
                       "description": "JSON Schema (draft 2020-12) of a full or partial "
                                      "'params' object."},
            "defaults": params_ref(spec.name),
            "presets": ({"type": "array", "items": preset} if spec.presets else
                        {"type": "array", "maxItems": 0}),
            "options": {"type": "array", "items": {"type": "string", "enum": list(OPTIONS)},
                        "description": "Options it takes besides its parameters: "
                                       + "; ".join(f"{k}: {v}" for k, v in OPTIONS.items())},
            "default_preset": ({"type": "string", "enum": [spec.default_preset],
                                "description": "The preset a painting starts from when "
                                               "the request names none."}
                               if spec.default_preset else {"type": "null"}),
            "replayable": {"type": "boolean", "enum": [spec.replayable],
                           "description": "Whether its paintings re-render at 2x / 4x and "
                                          "as a time-lapse (its strokes are drawn in one "
                                          "raster pass)."},
        }}


def schemas():
    from painter.painters.registry import available_painters

    painters = available_painters()
    out = {
        "PainterName": {"type": "string", "enum": list(painters),
                        "description": "A painting algorithm (GET /api/v1/painters)."},
        "PainterParameter": {
            "type": "object",
            "required": ["name", "default", "min", "max", "ga_min", "ga_max", "group", "label",
                         "help", "integer", "unit", "choices", "scale"],
            "properties": {"name": {"type": "string"}, "default": {"type": "number"},
                           "min": {"type": "number"}, "max": {"type": "number"},
                           "ga_min": {"type": "number"}, "ga_max": {"type": "number"},
                           "group": {"type": "string"}, "label": {"type": "string"},
                           "help": {"type": "string"}, "integer": {"type": "boolean"},
                           "unit": {"type": "string"},
                           "choices": {"type": ["array", "null"],
                                       "items": {"type": "string"},
                                       "description": "Names of the integers min..max of a "
                                                      "choice parameter (which also takes "
                                                      "the names)."},
                           "scale": {"type": "string", "enum": ["linear", "log"]}}},
        "Painter": {"oneOf": [ref(painter_schema_name(n, "Painter")) for n in painters]},
        "PainterList": {"type": "object", "required": ["painters"],
                        "properties": {"painters": {"type": "array",
                                                    "items": ref("Painter")}}},
    }
    for name, spec in painters.items():
        out[painter_schema_name(name, "Params")] = _full(spec)
        out[painter_schema_name(name, "ParamsOverrides")] = spec.params.schema()
        out[painter_schema_name(name, "Painter")] = _painter(spec)
    return out


def paths():
    from painter.painters.registry import painter_names

    return {
        "/api/v1/painters": {"get": {
            "operationId": "listPainters", "tags": ["painters"],
            "summary": "Every painting algorithm: its parameters (groups, labels, help, "
                       "ranges, search ranges), their JSON Schema, defaults, presets and "
                       "the options it takes.",
            "responses": {**ok("The painters, in listing order.", ref("PainterList")),
                          **errors()}}},
        "/api/v1/painters/{name}": {"get": {
            "operationId": "getPainter", "tags": ["painters"],
            "parameters": [{"name": "name", "in": "path", "required": True,
                            "schema": {"type": "string", "enum": list(painter_names())}}],
            "responses": {**ok("The painter.", ref("Painter")),
                          **errors(404, texts={**ERROR_TEXT, 404: "No such painter."})}}},
    }
