"""OpenAPI of the presets feature; the style schemas come from :mod:`painter.style`
itself, so they cannot drift from the engine."""

from __future__ import annotations

from ..schema import errors, file_response, ok, ref

__all__ = ["schemas", "paths"]


def schemas():
    from painter.style import PRESETS, Style, style_schema

    partial = style_schema()
    partial.pop("$schema", None)
    full = dict(partial, required=[p["name"] for p in Style.parameter_info()])
    preset_names = list(PRESETS)
    return {
        "StyleOverrides": partial,
        "Style": full,
        "ParameterInfo": {
            "type": "object",
            "required": ["name", "group", "label", "help", "min", "max", "integer", "default"],
            "properties": {"name": {"type": "string"},
                           "group": {"type": "string", "enum": list(dict.fromkeys(
                               p["group"] for p in Style.parameter_info()))},
                           "label": {"type": "string"}, "help": {"type": "string"},
                           "min": {"type": "number"}, "max": {"type": "number"},
                           "ga_min": {"type": "number"}, "ga_max": {"type": "number"},
                           "integer": {"type": "boolean"}, "unit": {"type": "string"},
                           "default": {"type": "number"}}},
        "Preset": {"type": "object",
                   "required": ["name", "label", "description", "source", "style",
                                "thumbnail_url"],
                   "properties": {"name": {"type": "string", "enum": preset_names},
                                  "label": {"type": "string"},
                                  "description": {"type": "string"},
                                  "source": {"type": "string"}, "style": ref("Style"),
                                  "thumbnail_url": {"type": "string"}}},
        "Presets": {"type": "object", "required": ["presets", "parameters"],
                    "properties": {"presets": {"type": "array", "items": ref("Preset")},
                                   "parameters": {"type": "array",
                                                  "items": ref("ParameterInfo")}}},
    }


def paths():
    from painter.style import PRESETS

    return {
        "/api/v1/presets": {"get": {
            "operationId": "listPresets", "tags": ["presets"],
            "summary": "The presets with their full styles, and every style parameter's "
                       "group, label, explanation and range.",
            "responses": {**ok("Presets and parameters.", ref("Presets")),
                          **errors()}}},
        "/api/v1/presets/{name}/thumbnail.png": {"get": {
            "operationId": "getPresetThumbnail", "tags": ["presets"],
            "parameters": [{"name": "name", "in": "path", "required": True,
                            "schema": {"type": "string", "enum": list(PRESETS)}}],
            "responses": {**file_response("The preset painted from a sample photo.", "image/png"),
                          **errors(404)}}},
    }
