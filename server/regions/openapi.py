"""OpenAPI of the regions feature: segmentations, region styles and style-map previews."""

from __future__ import annotations

from ..schema import (
    BINARY,
    ID,
    LOCATION,
    errors,
    file_response,
    id_param,
    json_content,
    ok,
    ref,
)
from ..work.openapi import deferred

__all__ = ["schemas", "paths"]


def _region_styles_schema():
    return {"type": "object",
            "description": "Region id (decimal text) -> that region's preset and style "
                           "overrides. An entry without 'preset' starts from the painting's "
                           "own style (preset + overrides); regions without an entry get "
                           "their style by heat diffusion. At least one entry (else 422); an "
                           "unknown region id -> 422 naming it.",
            "propertyNames": {"pattern": "^(0|[1-9][0-9]{0,5})$"},
            "additionalProperties": ref("RegionStyle")}


def schemas():
    from painter.regions import METHODS, SHAPE_TYPES
    from painter.regions.feather import MAX_FEATHER
    from painter.style import NUMERIC_FIELDS, PRESETS

    number = {"type": "number"}
    feather = {"type": "integer", "minimum": 0, "maximum": MAX_FEATHER, "default": 0,
               "description": "Feathered region borders: the width in pixels of the "
                              "painting of the band across each border over which the "
                              "regions' styles blend and both sides' strokes may paint "
                              "(painter.regions.feather). 0: hard borders."}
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
            "properties": {"id": ID, "image_id": ID,
                           "method": {"type": "string",
                                      "enum": [*METHODS, "shapes", "labels"],
                                      "description": "How the labels were last made: an "
                                                     "automatic method, drawn shapes or an "
                                                     "uploaded label PNG."},
                           "granularity": {"type": ["number", "null"]},
                           "width": {"type": "integer", "minimum": 1},
                           "height": {"type": "integer", "minimum": 1},
                           "regions": {"type": "array", "items": ref("Region")},
                           "url": {"type": "string"}, "labels_url": {"type": "string"},
                           "overlay_url": {"type": "string"},
                           "created_at": {"type": "string", "format": "date-time"},
                           "updated_at": {"type": "string", "format": "date-time"}}},
        "Shape": {
            "type": "object", "required": ["type", "points"], "additionalProperties": False,
            "description": "Replayed in order by painter.regions.maps.RegionMap.from_shapes; a "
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
            "description": "Either method (+ granularity) or shapes (+ base).",
            "properties": {"method": {"type": "string", "enum": list(METHODS),
                                      "default": "mean_shift"},
                           "granularity": {"type": "number", "minimum": 0, "maximum": 1,
                                           "default": 0.5,
                                           "description": "0 = few regions, 1 = many."},
                           "shapes": {"type": "array", "items": ref("Shape")},
                           "base": {**ID, "description": "A segmentation of the same image to draw "
                                   "over: its regions come first in the replay, new shapes are "
                                   "cut out of them, an eraser gives pixels back to them."}}},
        "ShapesRequest": {"type": "object", "required": ["shapes"],
                          "additionalProperties": False,
                          "properties": {"shapes": {"type": "array",
                                                    "items": ref("Shape")},
                                         "base": {**ID, "description": "A segmentation of the same image to draw "
                                   "over: its regions come first in the replay, new shapes are "
                                   "cut out of them, an eraser gives pixels back to them."}}},
        "MergeRequest": {"type": "object", "required": ["regions"],
                         "additionalProperties": False,
                         "properties": {"regions": {"type": "array", "minItems": 1,
                                                    "items": {"type": "integer",
                                                              "minimum": 0}}}},
        "RegionStyle": {"type": "object", "additionalProperties": False,
                        "properties": {"preset": {"type": "string", "enum": list(PRESETS)},
                                       "style": ref("StyleOverrides")}},
        "RegionsSpec": {"type": "object", "required": ["segmentation_id", "styles"],
                        "additionalProperties": False,
                        "properties": {"segmentation_id": ID,
                                       "styles": _region_styles_schema(),
                                       "feather": feather}},
        "StyleMapRequest": {
            "type": "object", "required": ["segmentation_id", "styles", "param"],
            "additionalProperties": False,
            "properties": {"segmentation_id": ID, "styles": _region_styles_schema(),
                           "param": {"type": "string", "enum": list(NUMERIC_FIELDS)},
                           "preset": {"type": "string", "enum": list(PRESETS),
                                      "default": "impressionist"},
                           "style": ref("StyleOverrides"),
                           "max_size": {"type": "integer", "minimum": 16, "maximum": 2048,
                                        "default": 512},
                           "feather": feather}},
    }


def paths():
    image_id = id_param("image_id", "Id of the uploaded image.")
    seg_id = id_param("seg_id", "Id of the segmentation.")
    painting_id = id_param("painting_id", "Id of the painting job.")
    seg = ref("Segmentation")
    base = "/api/v1/images/{image_id}/segmentations"
    range_headers = {name: {"description": f"{label} of the value range shown.",
                            "schema": {"type": "string"}}
                     for name, label in (("X-Range-Min", "Lowest"),
                                         ("X-Range-Max", "Highest"))}
    png_with_range = {"200": {"description": "Colour-mapped (viridis) preview of the "
                                             "parameter.",
                              "headers": range_headers,
                              "content": {"image/png": {"schema": BINARY}}}}
    return {
        base: {"post": {
            "operationId": "createSegmentation", "tags": ["regions"],
            "summary": "Segment the image (mean_shift, slic or felzenszwalb at a granularity, "
                       "computed at most 512 px) or make regions from drawn shapes; labels "
                       "are kept at the image's size.",
            "parameters": [image_id],
            "requestBody": {"required": True, "content": json_content(ref("SegmentationRequest"))},
            "responses": {**ok("The segmentation.", seg, 201, LOCATION),
                          **deferred("segmentation (by method)"),
                          **errors(400, 404, 413, 415, 422)}}},
        base + "/{seg_id}": {
            "get": {"operationId": "getSegmentation", "tags": ["regions"],
                    "parameters": [image_id, seg_id],
                    "responses": {**ok("The segmentation.", seg), **errors(404)}},
            "put": {"operationId": "replaceSegmentation", "tags": ["regions"],
                    "summary": "Replace the labels: a label PNG of the image's size "
                               "(grayscale: value = region; colour: one region per colour) "
                               "or drawn shapes.",
                    "parameters": [image_id, seg_id],
                    "requestBody": {"required": True, "content": {
                        "image/png": {"schema": BINARY},
                        **json_content(ref("ShapesRequest"))}},
                    "responses": {**ok("The segmentation.", seg),
                                  **errors(400, 404, 413, 415, 422)}},
            "delete": {"operationId": "deleteSegmentation", "tags": ["regions"],
                       "summary": "Delete the segmentation and its labels.",
                       "parameters": [image_id, seg_id],
                       "responses": {"204": {"description": "Deleted."}, **errors(404)}}},
        base + "/{seg_id}/merge": {"post": {
            "operationId": "mergeRegions", "tags": ["regions"],
            "summary": "Merge regions into the smallest of their ids; ids are renumbered.",
            "parameters": [image_id, seg_id],
            "requestBody": {"required": True, "content": json_content(ref("MergeRequest"))},
            "responses": {**ok("The segmentation (same id).", seg),
                          **errors(400, 404, 413, 415, 422)}}},
        base + "/{seg_id}/labels.png": {"get": {
            "operationId": "getSegmentationLabels", "tags": ["regions"],
            "parameters": [image_id, seg_id],
            "responses": {**file_response("16-bit grayscale PNG, value = region id.", "image/png"),
                          **errors(404)}}},
        base + "/{seg_id}/overlay.png": {"get": {
            "operationId": "getSegmentationOverlay", "tags": ["regions"],
            "parameters": [image_id, seg_id],
            "responses": {**file_response("RGBA PNG: region colours at alpha 0.45, boundaries "
                                          "opaque.", "image/png"), **errors(404)}}},
        "/api/v1/images/{image_id}/style-map": {"post": {
            "operationId": "previewStyleMap", "tags": ["regions"],
            "summary": "Propagate region styles over a segmentation and show one parameter.",
            "parameters": [image_id],
            "requestBody": {"required": True, "content": json_content(ref("StyleMapRequest"))},
            "responses": {**png_with_range, **errors(400, 404, 413, 415, 422)}}},
        "/api/v1/paintings/{painting_id}/style-map": {"get": {
            "operationId": "getPaintingStyleMap", "tags": ["regions"],
            "summary": "One propagated parameter of a painting, at the painting's size "
                       "(constant for a single-style painting).",
            "parameters": [painting_id,
                           {"name": "param", "in": "query", "required": True,
                            "schema": {"type": "string",
                                       "enum": list(_numeric_fields())}}],
            "responses": {**png_with_range, **errors(400, 404, 422)}}},
    }


def _numeric_fields():
    from painter.style import NUMERIC_FIELDS

    return NUMERIC_FIELDS
