"""OpenAPI of the previews feature: a painting request painted small, and preset
thumbnails painted from the user's photo."""

from __future__ import annotations

from ..schema import ERROR_TEXT, errors, file_response, id_param, json_content, ref

__all__ = ["schemas", "paths"]


def schemas():
    return {
        "PreviewRequest": {
            "type": "object", "required": ["image_id"],
            "description": "A PaintingRequest of any painter (the same fields, checked the "
                           "same way), with two more: 'session', the stream a newer preview "
                           "supersedes (409 superseded for the older one), and 'size', the "
                           "preview's longest side. max_size is the painting the preview "
                           "stands for: sizes in pixels are scaled by size / max_size. "
                           "Without a seed the server's PREVIEW_SEED paints it, so the same "
                           "request gives the same bytes.",
            "properties": {
                "session": {"type": "string", "pattern": "^[A-Za-z0-9_-]{1,64}$",
                            "default": "default"},
                "size": {"type": "integer", "minimum": 16, "maximum": 512, "default": 320,
                         "description": "Longest side in px (at most the server's "
                                        "PREVIEW_MAX_SIZE, and max_size)."},
            },
            "additionalProperties": True,
        },
    }


#: What a preview's errors mean (the gate of server.previews.gate).
_TEXTS = {**ERROR_TEXT,
          409: "superseded: a newer preview of the same session was asked for first.",
          422: "A value the engine cannot accept (names the field), or too_slow: the preview "
               "would take longer than PREVIEW_TIME_LIMIT.",
          429: "too_many_previews: the owner has PREVIEW_PER_OWNER previews waiting or painting "
               "(Retry-After).",
          503: "busy: no preview slot freed within PREVIEW_WAIT (Retry-After)."}


def paths():
    painter = {"name": "painter", "in": "path", "required": True, "schema": {"type": "string"}}
    preset = {"name": "preset", "in": "path", "required": True, "schema": {"type": "string"}}
    max_size = {"name": "max_size", "in": "query", "required": False,
                "schema": {"type": "integer", "minimum": 16, "maximum": 4096, "default": 1024},
                "description": "The painting the thumbnail stands for (sizes in px scaled)."}
    return {
        "/api/v1/previews": {"post": {
            "operationId": "createPreview", "tags": ["previews"],
            "summary": "Paint a painting request small, now (on the request thread, a few "
                       "at a time, fairly across users).",
            "requestBody": {"required": True, "content": json_content(ref("PreviewRequest"))},
            "responses": {**file_response("The preview.", "image/png"),
                          **errors(400, 404, 409, 422, 429, texts=_TEXTS)}}},
        "/api/v1/images/{image_id}/thumbnails/{painter}/{preset}.png": {"get": {
            "operationId": "getImageThumbnail", "tags": ["previews"],
            "summary": "A preset of a painter painted from this photo (cached per photo, "
                       "painter, preset and size).",
            "parameters": [id_param("image_id", "The photo."), painter, preset, max_size],
            "responses": {**file_response("The thumbnail.", "image/png"),
                          **errors(404, 422, 429, texts=_TEXTS)}}},
    }
