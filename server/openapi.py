"""The OpenAPI 3.1 document of the HTTP API v1, served at ``/api/v1/openapi.json``.

Written as Python so that the style schema and the preset names come from
:mod:`painter.style` itself and cannot drift from the engine.
"""

from __future__ import annotations

__all__ = ["openapi_document"]

_ID = {"type": "string", "pattern": "^[0-9a-f]{32}$",
       "description": "Random 128-bit id, 32 lowercase hex digits."}
_NULLABLE_TIME = {"type": ["string", "null"], "format": "date-time"}
_BINARY = {"type": "string", "format": "binary"}

_ERROR_TEXT = {
    400: "Malformed request: unknown field, wrong type or invalid JSON (names the field).",
    401: "The bearer token is malformed or unknown.",
    404: "No such resource for this owner (another owner's resource is not found either).",
    409: "The painting is not done yet.",
    413: "The request body is too large.",
    415: "Unsupported media type (request body or uploaded image).",
    422: "A value the engine cannot accept (out of range, NaN, unknown preset or "
         "ordering; a bad, truncated or oversized image).",
    503: "The database or the broker is unavailable.",
}


def _ref(name):
    return {"$ref": f"#/components/schemas/{name}"}


def _json(schema):
    return {"application/json": {"schema": schema}}


def _errors(*codes):
    return {str(code): {"description": _ERROR_TEXT[code], "content": _json(_ref("Error"))}
            for code in sorted({*codes, 401, 503})}


def _ok(description, schema, status=200, headers=None):
    out = {"description": description, "content": _json(schema)}
    if headers:
        out["headers"] = headers
    return {str(status): out}


def _file(description, media_type):
    return {"200": {"description": description, "content": {media_type: {"schema": _BINARY}}},
            "304": {"description": "Not modified (ETag matched)."}}


_LOCATION = {"Location": {"description": "URL of the created resource.",
                          "schema": {"type": "string"}}}


def _id_param(name, description):
    return {"name": name, "in": "path", "required": True, "description": description,
            "schema": _ID}


def _schemas():
    from painter.style import PRESETS, Style, style_schema

    from .validation import MAX_SIZE_RANGE, ORDERING_PATTERN, SEED_MAX

    partial = style_schema()
    partial.pop("$schema", None)
    full = dict(partial, required=[p["name"] for p in Style.parameter_info()])
    preset_names = list(PRESETS)
    error_body = {
        "type": "object", "required": ["code", "message"],
        "properties": {"code": {"type": "string", "description": "snake_case error code."},
                       "message": {"type": "string"},
                       "field": {"type": "string",
                                 "description": "The request field at fault, if one is."}},
    }
    return {
        "Error": {"type": "object", "required": ["error"],
                  "properties": {"error": _ref("ErrorBody")}},
        "ErrorBody": error_body,
        "Token": {"type": "object", "required": ["token", "owner_id"],
                  "properties": {"token": {"type": "string",
                                           "description": "Send as 'Authorization: Bearer "
                                                          "<token>'."},
                                 "owner_id": _ID}},
        "TokenRequest": {"type": "object", "additionalProperties": False, "properties": {}},
        "Image": {"type": "object",
                  "required": ["id", "width", "height", "url", "content_url", "created_at"],
                  "properties": {"id": _ID, "width": {"type": "integer", "minimum": 1},
                                 "height": {"type": "integer", "minimum": 1},
                                 "url": {"type": "string"}, "content_url": {"type": "string"},
                                 "created_at": {"type": "string", "format": "date-time"}}},
        "Upload": {"type": "object", "required": ["file"], "additionalProperties": False,
                   "properties": {"file": {**_BINARY, "description":
                                           "PNG, JPEG, WebP, BMP, TIFF or GIF (first frame)."}}},
        "StyleOverrides": partial,
        "Style": full,
        "ParameterInfo": {
            "type": "object",
            "required": ["name", "group", "label", "help", "min", "max", "integer", "default"],
            "properties": {"name": {"type": "string"},
                           "group": {"type": "string",
                                     "enum": ["strokes", "colour", "layers", "lighting"]},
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
                                  "source": {"type": "string"}, "style": _ref("Style"),
                                  "thumbnail_url": {"type": "string"}}},
        "Presets": {"type": "object", "required": ["presets", "parameters"],
                    "properties": {"presets": {"type": "array", "items": _ref("Preset")},
                                   "parameters": {"type": "array",
                                                  "items": _ref("ParameterInfo")}}},
        "PaintingRequest": {
            "type": "object", "required": ["image_id"], "additionalProperties": False,
            "properties": {
                "image_id": _ID,
                "preset": {"type": "string", "enum": preset_names, "default": "impressionist"},
                "style": {**_ref("StyleOverrides"),
                          "description": "Overrides of the preset's style. Also needed: "
                                         "min_length <= max_length, and stroke_size / "
                                         "2^layers >= 0.5 (else 422)."},
                "seed": {"type": "integer", "minimum": 0, "maximum": SEED_MAX,
                         "description": "Random when omitted; the same seed and parameters "
                                        "give the same painting."},
                "max_size": {"type": "integer", "minimum": MAX_SIZE_RANGE[0],
                             "maximum": MAX_SIZE_RANGE[1], "default": 1024,
                             "description": "Longest side of the painting in pixels (the "
                                            "photo is never enlarged)."},
                "ordering": {"type": "string", "default": "random",
                             "pattern": ORDERING_PATTERN,
                             "description": "random, rgb-min, rgb-max or "
                                            "hsv:H(min|max|warm|cool)S(min|max)V(min|max) "
                                            "in any letter order, optional @<hue cut deg>."},
                "lighting": {"type": "boolean", "default": True},
                **_regions_openapi().design_request_properties(),
            }},
        "Painting": {
            "type": "object",
            "required": ["id", "status", "progress", "stage", "error", "created_at",
                         "started_at", "finished_at", "timings", "parameters", "stroke_count",
                         "width", "height", "attempts", "links"],
            "properties": {
                "id": _ID,
                "status": {"type": "string",
                           "enum": ["queued", "running", "done", "failed", "cancelled"]},
                "progress": {"type": "number", "minimum": 0, "maximum": 1},
                "stage": {"type": ["string", "null"]},
                "error": {"oneOf": [{"type": "null"}, _ref("ErrorBody")]},
                "created_at": {"type": "string", "format": "date-time"},
                "started_at": _NULLABLE_TIME,
                "finished_at": _NULLABLE_TIME,
                "timings": {"type": ["object", "null"],
                            "additionalProperties": {"type": "number"},
                            "description": "Seconds per engine stage, plus server_paint "
                                           "(decode + engine) and server_encode."},
                "parameters": {
                    "type": "object",
                    "required": ["image_id", "preset", "style", "seed", "max_size",
                                 "ordering", "lighting"],
                    "properties": {"image_id": _ID, "preset": {"type": "string"},
                                   "style": _ref("Style"),
                                   "seed": {"type": "integer", "minimum": 0},
                                   "max_size": {"type": "integer"},
                                   "ordering": {"type": "string"},
                                   "lighting": {"type": "boolean"},
                                   **_regions_openapi().design_parameter_properties()}},
                "stroke_count": {"type": ["integer", "null"], "minimum": 0},
                "width": {"type": ["integer", "null"], "minimum": 1},
                "height": {"type": ["integer", "null"], "minimum": 1},
                "attempts": {"type": "integer", "minimum": 0},
                "links": {"type": "object",
                          "required": ["self", "image", "png", "svg", "strokes"],
                          "properties": {k: {"type": "string"}
                                         for k in ("self", "image", "png", "svg", "strokes")}},
            }},
        "PaintingList": {"type": "object", "required": ["paintings"],
                         "properties": {"paintings": {"type": "array",
                                                      "items": _ref("Painting")}}},
        "Health": {"type": "object", "required": ["status", "database", "broker"],
                   "properties": {"status": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "database": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "broker": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "error": _ref("ErrorBody")}},
    }


def _paths():
    from painter.style import PRESETS

    painting_id = _id_param("painting_id", "Id of the painting job.")
    image_id = _id_param("image_id", "Id of the uploaded image.")
    return {
        "/api/v1/tokens": {"post": {
            "operationId": "createToken", "tags": ["identity"],
            "summary": "Create an API token for the requesting owner (a new owner for a "
                       "request with no session and no token).",
            "requestBody": {"required": False, "content": _json(_ref("TokenRequest"))},
            "responses": {**_ok("The token (shown only once).", _ref("Token"), 201),
                          **_errors(400, 413, 415)}}},
        "/api/v1/images": {"post": {
            "operationId": "uploadImage", "tags": ["images"],
            "summary": "Upload a photo; it is re-encoded as PNG with EXIF orientation "
                       "applied and metadata stripped.",
            "requestBody": {"required": True,
                            "content": {"multipart/form-data": {"schema": _ref("Upload")}}},
            "responses": {**_ok("The stored image.", _ref("Image"), 201, _LOCATION),
                          **_errors(400, 413, 415, 422)}}},
        "/api/v1/images/{image_id}": {"get": {
            "operationId": "getImage", "tags": ["images"], "parameters": [image_id],
            "responses": {**_ok("The image.", _ref("Image")), **_errors(404)}}},
        "/api/v1/images/{image_id}/content": {"get": {
            "operationId": "getImageContent", "tags": ["images"], "parameters": [image_id],
            "responses": {**_file("The image as PNG.", "image/png"), **_errors(404)}}},
        "/api/v1/presets": {"get": {
            "operationId": "listPresets", "tags": ["presets"],
            "summary": "The presets with their full styles, and every style parameter's "
                       "group, label, explanation and range.",
            "responses": {**_ok("Presets and parameters.", _ref("Presets")),
                          **_errors()}}},
        "/api/v1/presets/{name}/thumbnail.png": {"get": {
            "operationId": "getPresetThumbnail", "tags": ["presets"],
            "parameters": [{"name": "name", "in": "path", "required": True,
                            "schema": {"type": "string", "enum": list(PRESETS)}}],
            "responses": {**_file("The preset painted from a sample photo.", "image/png"),
                          **_errors(404)}}},
        "/api/v1/paintings": {
            "post": {
                "operationId": "createPainting", "tags": ["paintings"],
                "summary": "Start painting an image; poll the returned painting.",
                "requestBody": {"required": True, "content": _json(_ref("PaintingRequest"))},
                "responses": {**_ok("The queued painting.", _ref("Painting"), 202, _LOCATION),
                              **_errors(400, 404, 413, 415, 422)}},
            "get": {
                "operationId": "listPaintings", "tags": ["paintings"],
                "summary": "The owner's paintings, newest first.",
                "parameters": [{"name": "limit", "in": "query", "required": False,
                                "schema": {"type": "integer", "minimum": 1, "maximum": 1000}}],
                "responses": {**_ok("The paintings.", _ref("PaintingList")), **_errors(400)}}},
        "/api/v1/paintings/{painting_id}": {
            "get": {"operationId": "getPainting", "tags": ["paintings"],
                    "parameters": [painting_id],
                    "responses": {**_ok("The painting.", _ref("Painting")), **_errors(404)}},
            "delete": {"operationId": "deletePainting", "tags": ["paintings"],
                       "summary": "Cancel a queued or running painting (202), or delete a "
                                  "finished one with its files (204).",
                       "parameters": [painting_id],
                       "responses": {**_ok("Cancelled.", _ref("Painting"), 202),
                                     "204": {"description": "Deleted."}, **_errors(404)}}},
        "/api/v1/paintings/{painting_id}/painting.png": {"get": {
            "operationId": "getPaintingPng", "tags": ["paintings"], "parameters": [painting_id],
            "responses": {**_file("The painting as PNG.", "image/png"), **_errors(404, 409)}}},
        "/api/v1/paintings/{painting_id}/painting.svg": {"get": {
            "operationId": "getPaintingSvg", "tags": ["paintings"], "parameters": [painting_id],
            "responses": {**_file("The strokes as SVG.", "image/svg+xml"),
                          **_errors(404, 409)}}},
        "/api/v1/paintings/{painting_id}/strokes.json": {"get": {
            "operationId": "getPaintingStrokes", "tags": ["paintings"],
            "parameters": [painting_id],
            "responses": {"200": {"description": "The stroke list (format painterly.strokes, "
                                                 "version 1).",
                                  "content": _json({"type": "object"})},
                          "304": {"description": "Not modified (ETag matched)."},
                          **_errors(404, 409)}}},
        "/api/v1/openapi.json": {"get": {
            "operationId": "getOpenapi", "tags": ["meta"],
            "responses": {"200": {"description": "This document.",
                                  "content": _json({"type": "object"})}}}},
        "/healthz": {"get": {
            "operationId": "health", "tags": ["meta"], "security": [],
            "responses": {"200": {"description": "Database and broker reachable.",
                                  "content": _json(_ref("Health"))},
                          "503": {"description": "The database or the broker is unreachable.",
                                  "content": _json(_ref("Health"))}}}},
    }


def openapi_document():
    """Return the OpenAPI 3.1 document as a dict."""
    return {
        "openapi": "3.1.0",
        "info": {
            "title": "Painterly API", "version": "1.0.0",
            "description": "Turn photos into stroke-based paintings. Upload an image, start "
                           "a painting with a preset and optional style overrides, poll it, "
                           "download PNG, SVG or the stroke list. Every error is "
                           "{\"error\": {\"code\", \"message\"}}.",
        },
        "security": [{}, {"bearerAuth": []}, {"sessionCookie": []}],
        "paths": {**_paths(), **_regions_openapi().openapi_paths(), **_evolution_paths()},
        "components": {
            "schemas": {**_schemas(), **_regions_openapi().openapi_schemas(),
                        **_evolution_schemas()},
            "securitySchemes": {
                "bearerAuth": {"type": "http", "scheme": "bearer",
                               "description": "A token from POST /api/v1/tokens."},
                "sessionCookie": {"type": "apiKey", "in": "cookie",
                                  "name": "painterly_session",
                                  "description": "Anonymous signed session, set on the first "
                                                 "request."},
            },
        },
    }


def _evolution_paths():
    from .evolution_api import openapi_paths

    return openapi_paths()


def _evolution_schemas():
    from .evolution_api import openapi_schemas

    return openapi_schemas()


def _regions_openapi():
    from . import regions_openapi

    return regions_openapi
