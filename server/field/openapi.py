"""OpenAPI of the field feature: design elements and the field preview."""

from __future__ import annotations

from ..schema import ID, errors, id_param, json_content, ok, ref
from ..work.openapi import deferred

__all__ = ["schemas", "paths"]


def schemas():
    from painter.fields.design import KINDS

    number = {"type": "number"}
    return {
        "DesignElement": {
            "type": "object", "required": ["kind", "x", "y"], "additionalProperties": False,
            "description": "painter.fields.design.DesignElement: position in IMAGE pixels (inside "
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
        "FieldPreviewRequest": {
            "type": "object", "additionalProperties": False,
            "properties": {"elements": {"type": "array", "items": ref("DesignElement")},
                           "segmentation_id": {"oneOf": [ID, {"type": "null"}]},
                           "zero_field_regions": {"type": "array",
                                                  "items": {"type": "integer",
                                                            "minimum": 0}},
                           "max_size": {"type": "integer", "minimum": 16, "maximum": 2048,
                                        "default": 512},
                           "image_weight": {"type": "number", "minimum": 0.01, "maximum": 4, "default": 0.5,
                                            "description": "Weight of the photo's own "
                                                           "edge field against the elements' "
                                                           "(an element has 1 at its centre); "
                                                           "switch it off with "
                                                           "zero_field_regions."}}},
        "Singularity": {"type": "object", "required": ["x", "y", "kind", "index"],
                        "properties": {"x": number, "y": number,
                                       "kind": {"type": "string",
                                                "enum": ["wedge", "trisector", "other"]},
                                       "index": number,
                                       "source": {"type": "string",
                                                  "enum": ["design", "photo"],
                                                  "description": "photo: the photo's own "
                                                                 "field has one of the same "
                                                                 "kind there."}}},
        "FieldPreview": {
            "type": "object", "required": ["preview_url", "width", "height", "singularities"],
            "properties": {"preview_url": {"type": "string",
                                           "pattern": "^data:image/png;base64,"},
                           "width": {"type": "integer", "minimum": 1},
                           "height": {"type": "integer", "minimum": 1},
                           "singularities": {"type": "array",
                                             "items": ref("Singularity"),
                                             "description": "In IMAGE pixels."},
                           "changed": {"type": "number", "minimum": 0, "maximum": 1,
                                       "description": "Fraction of the picture whose stroke "
                                                      "direction the design turns by more "
                                                      "than 20 degrees."},
                           "image_weight": number}},
    }


def paths():
    image_id = id_param("image_id", "Id of the uploaded image.")
    return {
        "/api/v1/images/{image_id}/field-preview": {"post": {
            "operationId": "previewField", "tags": ["field design"],
            "summary": "The designed stroke field drawn over the photo (LIC) and its "
                       "singularities.",
            "parameters": [image_id],
            "requestBody": {"required": True,
                            "content": json_content(ref("FieldPreviewRequest"))},
            "responses": {**ok("The preview.", ref("FieldPreview")),
                          **deferred("preview"), **errors(400, 404, 413, 415, 422)}}},
    }
