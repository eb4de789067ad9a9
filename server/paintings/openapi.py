"""OpenAPI of the paintings feature: jobs, their files, and the design inputs of a
painting request (schemas of the regions and field features, by reference)."""

from __future__ import annotations

from ..painters.openapi import overrides_ref, params_ref
from ..schema import (
    ID,
    LOCATION,
    NULLABLE_TIME,
    errors,
    file_response,
    id_param,
    json_content,
    ok,
    painter_schema_name,
    ref,
)
from .stored import LAYERED

__all__ = ["schemas", "paths"]


def schemas():
    from painter.painters.registry import available_painters

    painters = available_painters()
    out = {
        "PaintingRequest": {
            "oneOf": [ref(painter_schema_name(name, "PaintingRequest")) for name in painters],
            "description": "A painting of one of the registered painters (GET "
                           "/api/v1/painters), by 'painter' (default 'layered'): its "
                           "'params' (full or partial) over its 'preset' or its defaults, "
                           "and the options it takes; a field it does not take is a 400 "
                           "naming it."},
        "Painting": {
            "type": "object",
            "required": ["id", "status", "progress", "stage", "error", "created_at",
                         "started_at", "finished_at", "timings", "parameters", "stroke_count",
                         "width", "height", "attempts", "replayable", "links"],
            "properties": {
                "id": ID,
                "status": {"type": "string",
                           "enum": ["queued", "running", "done", "failed", "cancelled"]},
                "progress": {"type": "number", "minimum": 0, "maximum": 1},
                "stage": {"type": ["string", "null"]},
                "error": {"oneOf": [{"type": "null"}, ref("ErrorBody")]},
                "created_at": {"type": "string", "format": "date-time"},
                "started_at": NULLABLE_TIME,
                "finished_at": NULLABLE_TIME,
                "timings": {"type": ["object", "null"],
                            "additionalProperties": {"type": "number"},
                            "description": "Seconds per engine stage, plus server_paint "
                                           "(decode + engine) and server_encode."},
                "parameters": {
                    "type": "object",
                    "required": ["image_id", "painter", "params", "preset", "style", "seed",
                                 "max_size", "ordering", "lighting"],
                    "properties": {
                        "image_id": ID, "painter": ref("PainterName"),
                        "params": {"anyOf": [params_ref(name) for name in painters],
                                   "description": "The painter's full parameters."},
                        "preset": {"type": ["string", "null"],
                                   "description": "The preset they started from."},
                        "style": {"oneOf": [{"type": "null"}, ref("Style")],
                                  "description": "The layered painter's params (the same "
                                                 "object); null for other painters."},
                        "seed": {"type": "integer", "minimum": 0},
                        "max_size": {"type": "integer"},
                        "ordering": {"type": ["string", "null"],
                                     "description": "Null for a painter that takes none."},
                        "lighting": {"type": ["boolean", "null"],
                                     "description": "Null for a painter that takes none."},
                        **_design_parameter_properties()}},
                "stroke_count": {"type": ["integer", "null"], "minimum": 0},
                "width": {"type": ["integer", "null"], "minimum": 1},
                "height": {"type": ["integer", "null"], "minimum": 1},
                "attempts": {"type": "integer", "minimum": 0},
                "replayable": {"type": "boolean",
                               "description": "Whether its painter's strokes re-render: the "
                                              "2x / 4x exports and the time-lapse exist."},
                "links": {"type": "object",
                          "required": ["self", "image", "png", "svg", "strokes", "export",
                                       "timelapse_webp", "timelapse_mp4"],
                          "properties": {k: {"type": "string"}
                                         for k in ("self", "image", "png", "svg", "strokes",
                                                   "export", "timelapse_webp",
                                                   "timelapse_mp4")}},
            }},
        **_painted_map_schemas(),
        "PaintingList": {"type": "object", "required": ["paintings"],
                         "properties": {"paintings": {"type": "array",
                                                      "items": ref("Painting")}}},
    }
    for name, spec in painters.items():
        out[painter_schema_name(name, "PaintingRequest")] = _request(spec)
    return out


def _request(spec):
    """The painting request of one painter: only the fields it takes."""
    from ..validation import MAX_SIZE_RANGE, SEED_MAX
    from .validation import OPTION_FIELDS, ORDERING_PATTERN, takes

    layered = spec.name == LAYERED
    props = {"image_id": ID,
             "painter": {"type": "string", "enum": [spec.name],
                         **({"default": LAYERED} if layered else {})}}
    if spec.presets:
        props["preset"] = {"type": "string", "enum": list(spec.presets),
                           **({"default": spec.default_preset} if spec.default_preset else {}),
                           "description": "The painter's preset that 'params' override."}
    rules = (" Also needed: min_length <= max_length, and stroke_size / 2^layers >= 0.5 "
             "(else 422)." if layered else "")
    props["params"] = {**overrides_ref(spec.name),
                       "description": "The painter's parameters, full or partial, over its "
                                      f"preset (or its defaults).{rules}"}
    if layered:
        props["style"] = {**ref("StyleOverrides"),
                          "description": "The layered painter's parameters under their older "
                                         f"name: the same as 'params' (not both).{rules}"}
    props["seed"] = {"type": "integer", "minimum": 0, "maximum": SEED_MAX,
                     "description": "Random when omitted; the same seed and parameters give "
                                    "the same painting."}
    props["max_size"] = {"type": "integer", "minimum": MAX_SIZE_RANGE[0],
                         "maximum": MAX_SIZE_RANGE[1], "default": 1024,
                         "description": "Longest side of the painting in pixels (the photo "
                                        "is never enlarged)."}
    options = {
        "ordering": {"type": "string", "default": "random", "pattern": ORDERING_PATTERN,
                     "description": "random, salience (least salient strokes first, "
                                    "by the built-in salience model), rgb-min, rgb-max or "
                                    "hsv:H(min|max|warm|cool)S(min|max)V(min|max) in any "
                                    "letter order, optional @<hue cut deg>."},
        "lighting": {"type": "boolean", "default": True},
        "salience_model": {"type": "string", "minLength": 1, "default": "default",
                           "description": "The salience classifier: a built-in model "
                                          "('default') or the name or id of one of your "
                                          "models (GET /api/v1/salience/models); another "
                                          "name is a 422."},
        **_design_request_properties(),
        "weights": {**ref("PaintedMap"),
                    "description": "w_app painted by hand: how much detail each pixel asks "
                                   "for (0 paints loosely, 1 as close to the photo as the "
                                   "energy allows); it replaces the painter's own, edge-based "
                                   "map. Brush strokes in image pixels (422 beyond the limits "
                                   "of drawn shapes)."},
        "density": {**ref("PaintedMap"),
                    "description": "The dot density painted by hand (1 crowded, 0 bare), in "
                                   "place of the photo's darkness. Brush strokes in image "
                                   "pixels (422 beyond the limits of drawn shapes)."},
    }
    props.update({field: options[field] for field in OPTION_FIELDS if takes(spec, field)})
    request = {"type": "object", "additionalProperties": False,
               "required": ["image_id"] if layered else ["image_id", "painter"],
               "description": f"A painting by the painter {spec.name!r} ({spec.label}).",
               "properties": props}
    if layered:
        request["not"] = {"required": ["style", "params"]}
    return request


def paths():
    painting_id = id_param("painting_id", "Id of the painting job.")
    return {
        "/api/v1/paintings": {
            "post": {
                "operationId": "createPainting", "tags": ["paintings"],
                "summary": "Start painting an image; poll the returned painting.",
                "requestBody": {"required": True, "content": json_content(ref("PaintingRequest"))},
                "responses": {**ok("The queued painting.", ref("Painting"), 202, LOCATION),
                              **errors(400, 404, 413, 415, 422)}},
            "get": {
                "operationId": "listPaintings", "tags": ["paintings"],
                "summary": "The owner's paintings, newest first.",
                "parameters": [{"name": "limit", "in": "query", "required": False,
                                "schema": {"type": "integer", "minimum": 1, "maximum": 1000}}],
                "responses": {**ok("The paintings.", ref("PaintingList")), **errors(400)}}},
        "/api/v1/paintings/{painting_id}": {
            "get": {"operationId": "getPainting", "tags": ["paintings"],
                    "parameters": [painting_id],
                    "responses": {**ok("The painting.", ref("Painting")), **errors(404)}},
            "delete": {"operationId": "deletePainting", "tags": ["paintings"],
                       "summary": "Cancel a queued or running painting (202), or delete a "
                                  "finished one with its files (204).",
                       "parameters": [painting_id],
                       "responses": {**ok("Cancelled.", ref("Painting"), 202),
                                     "204": {"description": "Deleted."}, **errors(404)}}},
        "/api/v1/paintings/{painting_id}/painting.png": {"get": {
            "operationId": "getPaintingPng", "tags": ["paintings"], "parameters": [painting_id],
            "responses": {**file_response("The painting as PNG.", "image/png"),
                          **errors(404, 409)}}},
        "/api/v1/paintings/{painting_id}/painting.svg": {"get": {
            "operationId": "getPaintingSvg", "tags": ["paintings"], "parameters": [painting_id],
            "responses": {**file_response("The strokes as SVG (for a painter of dots or tiles its "
                                                 "circles and polygons).", "image/svg+xml"),
                          **_building("SVG"), **errors(404, 409)}}},
        "/api/v1/paintings/{painting_id}/strokes.json": {"get": {
            "operationId": "getPaintingStrokes", "tags": ["paintings"],
            "parameters": [painting_id],
            "responses": {"200": {"description": "The stroke list (format painterly.strokes, "
                                                 "version 1); for a painter of dots or tiles "
                                                 "its shape list (format painterly.shapes, "
                                                 "version 1).",
                                  "content": json_content({"type": "object"})},
                          "304": {"description": "Not modified (ETag matched)."},
                          **_building("stroke list"), **errors(404, 409)}}},
        "/api/v1/paintings/{painting_id}/export": {"get": {
            "operationId": "getPaintingExport", "tags": ["paintings"],
            "summary": "The painting as PNG, JPEG or WebP, at its size or re-rendered from its "
                       "strokes at 2x or 4x for print (lit as the painting; at most "
                       "EXPORT_MAX_PIXELS). Content-Disposition names it "
                       "painterly-<preset>-<seed>[-2x].<ext>.",
            "parameters": [painting_id,
                           {"name": "format", "in": "query", "required": False,
                            "schema": {"type": "string", "enum": ["png", "jpeg", "webp"],
                                       "default": "png"}},
                           {"name": "scale", "in": "query", "required": False,
                            "schema": {"type": "integer", "enum": [1, 2, 4], "default": 1}}],
            "responses": {**file_response("The painting.", "image/*"),
                          **_building("re-render"), **errors(400, 404, 409, 422)}}},
        "/api/v1/paintings/{painting_id}/timelapse.{fmt}": {"get": {
            "operationId": "getPaintingTimelapse", "tags": ["paintings"],
            "summary": "The painting stroke by stroke (at most TIMELAPSE_MAX_FRAMES frames of "
                       "at most TIMELAPSE_MAX_SIZE px, the finished painting held 1.5 s): an "
                       "animated WebP or an MP4 (H.264, or MPEG-4 Part 2 where OpenCV has no "
                       "H.264 encoder).",
            "parameters": [painting_id,
                           {"name": "fmt", "in": "path", "required": True,
                            "schema": {"type": "string", "enum": ["webp", "mp4"]}}],
            "responses": {**file_response("The time-lapse.", "image/webp"),
                          **_building("time-lapse"), **errors(404, 409, 422)}}},
    }


def _building(what):
    """The 202 of an export a worker builds first (server.paintings.exports)."""
    from .kinds import WORKER_KINDS

    return {"202": {
        "description": f"The {what} is being built by a worker (a large painting's SVG or "
                       "stroke list, every re-render); ask "
                       "again after Retry-After seconds.",
        "headers": {"Retry-After": {"schema": {"type": "integer"}}},
        "content": json_content({
            "type": "object", "required": ["status", "kind", "painting_id"],
            "properties": {"status": {"const": "building"},
                           "kind": {"type": "string",
                                    "enum": ["svg", "strokes", *sorted(WORKER_KINDS)]},
                           "painting_id": {"type": "string"},
                           "stroke_count": {"type": ["integer", "null"]},
                           "strokes_written": {"type": "integer", "minimum": 0},
                           "progress": {"type": "number", "minimum": 0, "maximum": 1,
                                        "description": "Fraction of the strokes written "
                                                       "so far."},
                           "started_at": {"type": ["string", "null"], "format": "date-time"},
                           "retry_after": {"type": "integer"}}})}}


def _design_request_properties():
    """The design inputs of a ``PaintingRequest`` (regions and field features)."""
    return {
        "regions": {**ref("RegionsSpec"),
                    "description": "Per-region styles over a segmentation of this image "
                                   "(another image's -> 422, unknown -> 404)."},
        "elements": {"type": "array", "items": ref("DesignElement"),
                     "description": "Design elements editing the stroke orientation field."},
        "zero_field_regions": {"type": "array", "items": {"type": "integer", "minimum": 0},
                               "description": "Regions starting from the zero field instead "
                                              "of the image field (ids of the 'regions' "
                                              "segmentation; without it only 0, the whole "
                                              "image)."},
        "image_weight": {"type": "number", "minimum": 0.01, "maximum": 4, "default": 0.5,
                         "description": "Weight of the photo's own edge field against the "
                                        "elements' (painter.fields.design.design_field)."},
    }


def _painted_map_schemas():
    """A painted ``weights`` / ``density`` map (server.paintings.painted)."""
    unit = {"type": "number", "minimum": 0, "maximum": 1}
    stroke = {"type": "object", "additionalProperties": False,
              "required": ["points", "radius", "value"],
              "description": "A soft round brush stroke: full 'value' within radius - f/2 "
                             "of its centre line, blended out to radius + f/2 "
                             "(f = max(1, radius / 2) pixels), later strokes on top.",
              "properties": {
                  "points": {"type": "array", "minItems": 1,
                             "items": {"type": "array", "minItems": 2, "maxItems": 2,
                                       "items": {"type": "number"}},
                             "description": "[x, y] image pixels, inside the image "
                                            "(x in [-0.5, width - 0.5]; else 422)."},
                  "radius": {"type": "number", "exclusiveMinimum": 0,
                             "description": "Image pixels, at most the image's longer side."},
                  "value": unit}}
    return {
        "PaintedStroke": stroke,
        "PaintedMap": {
            "type": "object", "additionalProperties": False,
            "anyOf": [{"required": ["strokes"]}, {"required": ["image_id"]}],
            "not": {"required": ["base", "image_id"]},
            "description": "An (H, W) map in [0, 1] painted with a brush over the photo, "
                           "rasterised at the painting's size: where no stroke is, 'base' "
                           "or the luminance of the image 'image_id' (1 white).",
            "properties": {"base": {**unit, "default": 1.0},
                           "image_id": {**ID, "description": "One of the owner's images, of "
                                                             "the photo's aspect (else 422; "
                                                             "unknown: 404), as the base map."},
                           "strokes": {"type": "array", "items": ref("PaintedStroke"),
                                       "default": []}}},
    }


def _design_parameter_properties():
    """The design inputs as a painting's ``parameters`` show them."""
    stored_styles = {"type": "object",
                     "additionalProperties": {
                         "type": "object", "required": ["preset", "style"],
                         "properties": {"preset": {"type": "string"},
                                        "style": ref("Style")}}}
    return {
        "regions": {"oneOf": [{"type": "null"},
                              {"type": "object", "required": ["segmentation_id", "styles"],
                               "properties": {"segmentation_id": ID,
                                              "styles": stored_styles,
                                              "feather": {"type": "integer",
                                                          "minimum": 1}}}]},
        "elements": {"type": "array", "items": ref("DesignElementStored")},
        "zero_field_regions": {"type": "array", "items": {"type": "integer"}},
        "image_weight": {"type": "number"},
        **{name: {"oneOf": [{"type": "null"}, ref("PaintedMap")],
                  "description": "The painted map (null when none was given)."}
           for name in ("weights", "density")},
    }
