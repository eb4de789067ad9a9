"""The OpenAPI paths and schemas of :mod:`server.regions_api` (merged into
:func:`server.openapi.openapi_document`)."""

from __future__ import annotations

__all__ = ["openapi_paths", "openapi_schemas", "design_request_properties",
           "design_parameter_properties"]


def _common():
    from . import openapi as o

    return o


def _region_styles_schema():
    o = _common()
    return {"type": "object",
            "description": "Region id (decimal text) -> that region's preset and style "
                           "overrides. An entry without 'preset' starts from the painting's "
                           "own style (preset + overrides); regions without an entry get "
                           "their style by heat diffusion. At least one entry (else 422); an "
                           "unknown region id -> 422 naming it.",
            "propertyNames": {"pattern": "^(0|[1-9][0-9]{0,5})$"},
            "additionalProperties": o._ref("RegionStyle")}


def openapi_schemas():
    """Component schemas added by the regions API."""
    from painter.design import KINDS
    from painter.propagation import NUMERIC_FIELDS
    from painter.regions import SHAPE_TYPES
    from painter.segmentation import METHODS
    from painter.style import PRESETS

    o = _common()
    number = {"type": "number"}
    point = {"type": "array", "items": number, "minItems": 2, "maxItems": 2,
             "description": "[x, y] in image pixels (pixel centres at integers)."}
    return {
        "Region": {"type": "object", "required": ["id", "name", "color", "area"],
                   "properties": {"id": {"type": "integer", "minimum": 0},
                                  "name": {"type": "string"},
                                  "color": {"type": "array", "items": {"type": "number",
                                                                       "minimum": 0,
                                                                       "maximum": 1},
                                            "minItems": 3, "maxItems": 3,
                                            "description": "Display colour, RGB in [0, 1]."},
                                  "area": {"type": "integer", "minimum": 1,
                                           "description": "Pixels at the image's size."}}},
        "Segmentation": {
            "type": "object",
            "required": ["id", "image_id", "method", "granularity", "width", "height",
                         "regions", "url", "labels_url", "overlay_url", "created_at",
                         "updated_at"],
            "properties": {"id": o._ID, "image_id": o._ID,
                           "method": {"type": "string",
                                      "enum": [*METHODS, "shapes", "labels"],
                                      "description": "How the labels were last made: an "
                                                     "automatic method, drawn shapes or an "
                                                     "uploaded label PNG."},
                           "granularity": {"type": ["number", "null"]},
                           "width": {"type": "integer", "minimum": 1},
                           "height": {"type": "integer", "minimum": 1},
                           "regions": {"type": "array", "items": o._ref("Region")},
                           "url": {"type": "string"}, "labels_url": {"type": "string"},
                           "overlay_url": {"type": "string"},
                           "created_at": {"type": "string", "format": "date-time"},
                           "updated_at": {"type": "string", "format": "date-time"}}},
        "Shape": {
            "type": "object", "required": ["type", "points"], "additionalProperties": False,
            "description": "Replayed in order by painter.regions.RegionMap.from_shapes; a "
                           "point outside the image -> 422 naming the shape and point.",
            "properties": {"type": {"type": "string", "enum": list(SHAPE_TYPES)},
                           "points": {"type": "array", "items": point},
                           "radius": {"type": "number", "exclusiveMinimum": 0,
                                      "description": "Brush and eraser only."},
                           "name": {"type": "string", "minLength": 1},
                           "region": {"oneOf": [{"type": "string", "enum": ["new"]},
                                                {"type": "integer", "minimum": 0}]}}},
        "SegmentationRequest": {
            "type": "object", "additionalProperties": False,
            "description": "Either method (+ granularity) or shapes.",
            "properties": {"method": {"type": "string", "enum": list(METHODS),
                                      "default": "mean_shift"},
                           "granularity": {"type": "number", "minimum": 0, "maximum": 1,
                                           "default": 0.5,
                                           "description": "0 = few regions, 1 = many."},
                           "shapes": {"type": "array", "items": o._ref("Shape")}}},
        "ShapesRequest": {"type": "object", "required": ["shapes"],
                          "additionalProperties": False,
                          "properties": {"shapes": {"type": "array",
                                                    "items": o._ref("Shape")}}},
        "MergeRequest": {"type": "object", "required": ["regions"],
                         "additionalProperties": False,
                         "properties": {"regions": {"type": "array", "minItems": 1,
                                                    "items": {"type": "integer",
                                                              "minimum": 0}}}},
        "RegionStyle": {"type": "object", "additionalProperties": False,
                        "properties": {"preset": {"type": "string", "enum": list(PRESETS)},
                                       "style": o._ref("StyleOverrides")}},
        "RegionsSpec": {"type": "object", "required": ["segmentation_id", "styles"],
                        "additionalProperties": False,
                        "properties": {"segmentation_id": o._ID,
                                       "styles": _region_styles_schema()}},
        "DesignElement": {
            "type": "object", "required": ["kind", "x", "y"], "additionalProperties": False,
            "description": "painter.design.DesignElement: position in IMAGE pixels (inside "
                           "the image, else 422 naming e.g. elements[2].x); give radius or "
                           "decay, not both.",
            "properties": {"kind": {"type": "string", "enum": list(KINDS)},
                           "x": number, "y": number,
                           "rotation": {"type": "number", "default": 0,
                                        "description": "Degrees, clockwise on screen."},
                           "radius": {"type": "number", "exclusiveMinimum": 0,
                                      "description": "Pixels (default 40)."},
                           "decay": {"type": "number", "exclusiveMinimum": 0,
                                     "description": "1/pixel² (= 1/radius²)."},
                           "strength": {"type": "number", "exclusiveMinimum": 0,
                                        "default": 1},
                           "region": {"type": ["integer", "null"], "minimum": 0,
                                      "description": "Region it acts in; null = the region "
                                                     "under (x, y)."}}},
        "DesignElementStored": {
            "type": "object",
            "required": ["kind", "x", "y", "rotation", "decay", "strength", "region"],
            "properties": {"kind": {"type": "string", "enum": list(KINDS)}, "x": number,
                           "y": number, "rotation": number, "decay": number,
                           "strength": number, "region": {"type": ["integer", "null"]}}},
        "StyleMapRequest": {
            "type": "object", "required": ["segmentation_id", "styles", "param"],
            "additionalProperties": False,
            "properties": {"segmentation_id": o._ID, "styles": _region_styles_schema(),
                           "param": {"type": "string", "enum": list(NUMERIC_FIELDS)},
                           "preset": {"type": "string", "enum": list(PRESETS),
                                      "default": "impressionist"},
                           "style": o._ref("StyleOverrides"),
                           "max_size": {"type": "integer", "minimum": 16, "maximum": 2048,
                                        "default": 512}}},
        "FieldPreviewRequest": {
            "type": "object", "additionalProperties": False,
            "properties": {"elements": {"type": "array", "items": o._ref("DesignElement")},
                           "segmentation_id": {"oneOf": [o._ID, {"type": "null"}]},
                           "zero_field_regions": {"type": "array",
                                                  "items": {"type": "integer",
                                                            "minimum": 0}},
                           "max_size": {"type": "integer", "minimum": 16, "maximum": 2048,
                                        "default": 512}}},
        "Singularity": {"type": "object", "required": ["x", "y", "kind", "index"],
                        "properties": {"x": number, "y": number,
                                       "kind": {"type": "string",
                                                "enum": ["wedge", "trisector", "other"]},
                                       "index": number}},
        "FieldPreview": {
            "type": "object", "required": ["preview_url", "width", "height", "singularities"],
            "properties": {"preview_url": {"type": "string",
                                           "pattern": "^data:image/png;base64,"},
                           "width": {"type": "integer", "minimum": 1},
                           "height": {"type": "integer", "minimum": 1},
                           "singularities": {"type": "array",
                                             "items": o._ref("Singularity"),
                                             "description": "In IMAGE pixels."}}},
    }


def design_request_properties():
    """Properties added to ``PaintingRequest``."""
    o = _common()
    return {
        "regions": {**o._ref("RegionsSpec"),
                    "description": "Per-region styles over a segmentation of this image "
                                   "(another image's -> 422, unknown -> 404)."},
        "elements": {"type": "array", "items": o._ref("DesignElement"),
                     "description": "Design elements editing the stroke orientation field."},
        "zero_field_regions": {"type": "array", "items": {"type": "integer", "minimum": 0},
                               "description": "Regions starting from the zero field instead "
                                              "of the image field (ids of the 'regions' "
                                              "segmentation; without it only 0, the whole "
                                              "image)."},
    }


def design_parameter_properties():
    """Properties added to a painting's ``parameters``."""
    o = _common()
    stored_styles = {"type": "object",
                     "additionalProperties": {
                         "type": "object", "required": ["preset", "style"],
                         "properties": {"preset": {"type": "string"},
                                        "style": o._ref("Style")}}}
    return {
        "regions": {"oneOf": [{"type": "null"},
                              {"type": "object", "required": ["segmentation_id", "styles"],
                               "properties": {"segmentation_id": o._ID,
                                              "styles": stored_styles}}]},
        "elements": {"type": "array", "items": o._ref("DesignElementStored")},
        "zero_field_regions": {"type": "array", "items": {"type": "integer"}},
    }


def openapi_paths():
    """Paths of the regions API."""
    o = _common()
    image_id = o._id_param("image_id", "Id of the uploaded image.")
    seg_id = o._id_param("seg_id", "Id of the segmentation.")
    painting_id = o._id_param("painting_id", "Id of the painting job.")
    seg = o._ref("Segmentation")
    base = "/api/v1/images/{image_id}/segmentations"
    range_headers = {name: {"description": f"{label} of the value range shown.",
                            "schema": {"type": "string"}}
                     for name, label in (("X-Range-Min", "Lowest"),
                                         ("X-Range-Max", "Highest"))}
    png_with_range = {"200": {"description": "Colour-mapped (viridis) preview of the "
                                             "parameter.",
                              "headers": range_headers,
                              "content": {"image/png": {"schema": o._BINARY}}}}
    return {
        base: {"post": {
            "operationId": "createSegmentation", "tags": ["regions"],
            "summary": "Segment the image (mean_shift, slic or felzenszwalb at a granularity, "
                       "computed at most 512 px) or make regions from drawn shapes; labels "
                       "are kept at the image's size.",
            "parameters": [image_id],
            "requestBody": {"required": True, "content": o._json(o._ref("SegmentationRequest"))},
            "responses": {**o._ok("The segmentation.", seg, 201, o._LOCATION),
                          **o._errors(400, 404, 413, 415, 422)}}},
        base + "/{seg_id}": {
            "get": {"operationId": "getSegmentation", "tags": ["regions"],
                    "parameters": [image_id, seg_id],
                    "responses": {**o._ok("The segmentation.", seg), **o._errors(404)}},
            "put": {"operationId": "replaceSegmentation", "tags": ["regions"],
                    "summary": "Replace the labels: a label PNG of the image's size "
                               "(grayscale: value = region; colour: one region per colour) "
                               "or drawn shapes.",
                    "parameters": [image_id, seg_id],
                    "requestBody": {"required": True, "content": {
                        "image/png": {"schema": o._BINARY},
                        **o._json(o._ref("ShapesRequest"))}},
                    "responses": {**o._ok("The segmentation.", seg),
                                  **o._errors(400, 404, 413, 415, 422)}}},
        base + "/{seg_id}/merge": {"post": {
            "operationId": "mergeRegions", "tags": ["regions"],
            "summary": "Merge regions into the smallest of their ids; ids are renumbered.",
            "parameters": [image_id, seg_id],
            "requestBody": {"required": True, "content": o._json(o._ref("MergeRequest"))},
            "responses": {**o._ok("The segmentation (same id).", seg),
                          **o._errors(400, 404, 413, 415, 422)}}},
        base + "/{seg_id}/labels.png": {"get": {
            "operationId": "getSegmentationLabels", "tags": ["regions"],
            "parameters": [image_id, seg_id],
            "responses": {**o._file("16-bit grayscale PNG, value = region id.", "image/png"),
                          **o._errors(404)}}},
        base + "/{seg_id}/overlay.png": {"get": {
            "operationId": "getSegmentationOverlay", "tags": ["regions"],
            "parameters": [image_id, seg_id],
            "responses": {**o._file("RGBA PNG: region colours at alpha 0.45, boundaries "
                                    "opaque.", "image/png"), **o._errors(404)}}},
        "/api/v1/images/{image_id}/style-map": {"post": {
            "operationId": "previewStyleMap", "tags": ["regions"],
            "summary": "Propagate region styles over a segmentation and show one parameter.",
            "parameters": [image_id],
            "requestBody": {"required": True, "content": o._json(o._ref("StyleMapRequest"))},
            "responses": {**png_with_range, **o._errors(400, 404, 413, 415, 422)}}},
        "/api/v1/paintings/{painting_id}/style-map": {"get": {
            "operationId": "getPaintingStyleMap", "tags": ["regions"],
            "summary": "One propagated parameter of a painting, at the painting's size "
                       "(constant for a single-style painting).",
            "parameters": [painting_id,
                           {"name": "param", "in": "query", "required": True,
                            "schema": {"type": "string",
                                       "enum": list(_numeric_fields())}}],
            "responses": {**png_with_range, **o._errors(400, 404, 422)}}},
        "/api/v1/images/{image_id}/field-preview": {"post": {
            "operationId": "previewField", "tags": ["field design"],
            "summary": "The designed stroke field drawn over the photo (LIC) and its "
                       "singularities.",
            "parameters": [image_id],
            "requestBody": {"required": True,
                            "content": o._json(o._ref("FieldPreviewRequest"))},
            "responses": {**o._ok("The preview.", o._ref("FieldPreview")),
                          **o._errors(400, 404, 413, 415, 422)}}},
    }


def _numeric_fields():
    from painter.propagation import NUMERIC_FIELDS

    return NUMERIC_FIELDS
