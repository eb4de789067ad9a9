"""OpenAPI of the videos feature: uploads, frame previews, video paintings, downloads."""

from __future__ import annotations

from ..schema import (
    BINARY,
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

__all__ = ["schemas", "paths"]

_TEXTS = {400: "Malformed request: unknown field, wrong type or invalid JSON.",
          404: "No such video, painting or frame for this owner.",
          409: "Not painted yet (a frame not reached, or the painting not done).",
          413: "The upload is too large.",
          415: "Not a clip: not MP4, WebM, MOV or GIF that FFmpeg can open, nor a zip of "
               "frames (the container or codec is unknown).",
          422: "A value the engine cannot accept: a truncated or empty clip, one over the "
               "limits (frames, duration, size, pixels per second), bad keyframes, style "
               "or options.",
          401: "The bearer token is malformed or unknown.",
          503: "The database or the broker is unavailable."}


def _errors(*codes):
    return errors(*codes, texts=_TEXTS)


def _options_schema():
    from painter.video import VideoOptions

    out = VideoOptions.schema()
    flow = out["properties"]["flow"]
    out["properties"]["flow"] = {"oneOf": [flow, {"type": "string", "enum": ["dis",
                                                                             "farneback"]}],
                                 "description": flow.get("description", "Optical flow.")}
    out["description"] = "How strokes live over time (painter.video.VideoOptions)."
    return out


def _common():
    from painter.style.presets import PRESETS

    from ..paintings.validation import VIDEO_ORDERING_PATTERN
    from ..validation import MAX_SIZE_RANGE, SEED_MAX

    return {"preset": {"type": "string", "enum": list(PRESETS), "default": "impressionist",
                       "description": "The layered painter's preset that 'params' override."},
            "params": {**ref(painter_schema_name("layered", "ParamsOverrides")),
                       "description": "Layered-painter parameters over the preset (also "
                                      "needed: min_length <= max_length, else 422)."},
            "seed": {"type": "integer", "minimum": 0, "maximum": SEED_MAX},
            "max_size": {"type": "integer", "minimum": MAX_SIZE_RANGE[0],
                         "maximum": MAX_SIZE_RANGE[1]},
            "ordering": {"type": "string", "pattern": VIDEO_ORDERING_PATTERN},
            "lighting": {"type": "boolean"}}


def schemas():
    nonneg = {"type": "integer", "minimum": 0}
    return {
        "Video": {"type": "object",
                  "required": ["id", "width", "height", "frames", "fps", "duration", "url",
                               "content_url", "frame_url", "created_at"],
                  "properties": {"id": ID, "width": {"type": "integer", "minimum": 1},
                                 "height": {"type": "integer", "minimum": 1},
                                 "frames": {"type": "integer", "minimum": 1},
                                 "fps": {"type": "number"}, "duration": {"type": "number"},
                                 "url": {"type": "string"}, "content_url": {"type": "string"},
                                 "frame_url": {"type": "string",
                                               "description": "Template: {index}.png"},
                                 "created_at": {"type": "string", "format": "date-time"}}},
        "VideoUpload": {"type": "object", "required": ["file"], "additionalProperties": False,
                        "properties": {"file": {**BINARY, "description":
                                                "MP4, WebM, MOV, GIF or a zip of frames."}}},
        "Keyframes": {"type": "object", "description":
                      "The keyframes JSON (README, 'Keyframes'); region maps as inline "
                      "2-D lists of labels at the working size.",
                      "properties": {"format": {"const": "painterly.keyframes"},
                                     "version": {"const": 1}, "preset": {"type": "string"},
                                     "params": {"type": "object"},
                                     "regions": {"type": "object"},
                                     "styles": {"type": "array", "items": {"type": "object"}},
                                     "elements": {"type": "array",
                                                  "items": {"type": "object"}},
                                     "zero_field_regions": {"type": "array",
                                                            "items": nonneg}}},
        "VideoOptions": _options_schema(),
        "VideoPaintingRequest": {
            "type": "object", "required": ["video_id"], "additionalProperties": False,
            "properties": {"video_id": ID, **_common(),
                           "keyframes": ref("Keyframes"), "options": ref("VideoOptions"),
                           "strokes": {"type": "boolean",
                                       "description": "Keep every frame's stroke JSON."}}},
        "VideoPreviewRequest": {
            "type": "object", "additionalProperties": False,
            "properties": {"frame": {**nonneg, "description": "Below the clip's frames."},
                           **_common(), "keyframes": ref("Keyframes")}},
        "VideoPainting": {
            "type": "object",
            "required": ["id", "status", "progress", "stage", "error", "created_at",
                         "started_at", "finished_at", "attempts", "video_id", "parameters",
                         "width", "height", "frames", "frames_done", "codec", "codec_name",
                         "links"],
            "properties": {
                "id": ID,
                "status": {"type": "string",
                           "enum": ["queued", "running", "done", "failed", "cancelled"]},
                "progress": {"type": "number", "minimum": 0, "maximum": 1},
                "stage": {"type": ["string", "null"]},
                "error": {"oneOf": [{"type": "null"}, ref("ErrorBody")]},
                "created_at": {"type": "string", "format": "date-time"},
                "started_at": NULLABLE_TIME, "finished_at": NULLABLE_TIME,
                "attempts": nonneg, "video_id": ID, "parameters": {"type": "object"},
                "width": {"type": ["integer", "null"]}, "height": {"type": ["integer", "null"]},
                "frames": {"type": ["integer", "null"]},
                "frames_done": {**nonneg, "description": "Painted frames of all chunks "
                                "(frames in an overlap count once per chunk)."},
                "frames_planned": {"type": ["integer", "null"]},
                "chunks": {"type": "integer", "minimum": 1, "description":
                           "Tasks the clip is painted in (shared by the workers)."},
                "chunks_done": nonneg,
                "codec": {"type": ["string", "null"], "enum": ["avc1", "mp4v", None]},
                "codec_name": {"type": ["string", "null"]},
                "webm_codec": {"type": ["string", "null"], "enum": ["VP80", "VP90", None],
                               "description": "Codec of the WebM (links.webm)."},
                "webm_codec_name": {"type": ["string", "null"]},
                "links": {"type": "object",
                          "additionalProperties": {"type": "string"}}}},
        "VideoPaintingList": {"type": "object", "required": ["video_paintings"],
                              "properties": {"video_paintings": {
                                  "type": "array", "items": ref("VideoPainting")}}},
    }


def paths():
    video_id = id_param("video_id", "Id of the uploaded video.")
    painting_id = id_param("painting_id", "Id of the video painting.")
    index = {"name": "index", "in": "path", "required": True,
             "schema": {"type": "integer", "minimum": 0}, "description": "Frame number."}
    tag = ["videos"]
    return {
        "/api/v1/videos": {"post": {
            "operationId": "uploadVideo", "tags": tag,
            "summary": "Upload a clip (limits checked before decoding and while decoding).",
            "requestBody": {"required": True, "content": {"multipart/form-data": {
                "schema": ref("VideoUpload")}}},
            "responses": {**ok("The stored clip.", ref("Video"), 201, LOCATION),
                          **_errors(400, 413, 415, 422)}}},
        "/api/v1/videos/{video_id}": {"get": {
            "operationId": "getVideo", "tags": tag, "parameters": [video_id],
            "responses": {**ok("The clip.", ref("Video")), **_errors(404)}}},
        "/api/v1/videos/{video_id}/content": {"get": {
            "operationId": "getVideoContent", "tags": tag, "parameters": [video_id],
            "responses": {**file_response("The clip as uploaded.", "video/mp4"),
                          **_errors(404)}}},
        "/api/v1/videos/{video_id}/frames/{index}.png": {"get": {
            "operationId": "getVideoFrame", "tags": tag, "parameters": [
                video_id, index, {"name": "max_size", "in": "query", "required": False,
                                  "schema": {"type": "integer", "minimum": 16,
                                             "maximum": 4096}}],
            "responses": {**file_response("A source frame.", "image/png"),
                          **_errors(404, 422)}}},
        "/api/v1/videos/{video_id}/preview": {"post": {
            "operationId": "previewVideoFrame", "tags": tag, "parameters": [video_id],
            "summary": "One frame painted as an image in the style its keyframes give it.",
            "requestBody": {"required": True,
                            "content": json_content(ref("VideoPreviewRequest"))},
            "responses": {**file_response("The painted frame.", "image/png"),
                          **_errors(400, 404, 422)}}},
        "/api/v1/video-paintings": {
            "post": {"operationId": "createVideoPainting", "tags": tag,
                     "requestBody": {"required": True,
                                     "content": json_content(ref("VideoPaintingRequest"))},
                     "responses": {**ok("Queued.", ref("VideoPainting"), 202, LOCATION),
                                   **_errors(400, 404, 422)}},
            "get": {"operationId": "listVideoPaintings", "tags": tag,
                    "responses": {**ok("The owner's video paintings.",
                                       ref("VideoPaintingList")), **_errors()}}},
        "/api/v1/video-paintings/{painting_id}": {
            "get": {"operationId": "getVideoPainting", "tags": tag,
                    "parameters": [painting_id],
                    "responses": {**ok("The job.", ref("VideoPainting")), **_errors(404)}},
            "delete": {"operationId": "deleteVideoPainting", "tags": tag,
                       "parameters": [painting_id],
                       "responses": {**ok("Cancelled.", ref("VideoPainting"), 202),
                                     "204": {"description": "Deleted."}, **_errors(404)}}},
        "/api/v1/video-paintings/{painting_id}/frames/{index}.png": {"get": {
            "operationId": "getVideoPaintingFrame", "tags": tag,
            "parameters": [painting_id, index],
            "responses": {**file_response("A painted frame.", "image/png"),
                          **_errors(404, 409)}}},
        "/api/v1/video-paintings/{painting_id}/frames/{index}/strokes.json": {"get": {
            "operationId": "getVideoPaintingStrokes", "tags": tag,
            "parameters": [painting_id, index],
            "responses": {**file_response("A frame's stroke JSON.", "application/json"),
                          **_errors(404, 409)}}},
        "/api/v1/video-paintings/{painting_id}/video.mp4": {"get": {
            "operationId": "getVideoPaintingMp4", "tags": tag, "parameters": [painting_id],
            "responses": {**file_response("The painted clip (H.264 or MPEG-4 Part 2).",
                                          "video/mp4"), **_errors(404, 409)}}},
        "/api/v1/video-paintings/{painting_id}/video.webm": {"get": {
            "operationId": "getVideoPaintingWebm", "tags": tag, "parameters": [painting_id],
            "responses": {**file_response("The painted clip as a WebM (VP8 or VP9), which "
                                          "browsers play.", "video/webm"),
                          **_errors(404, 409)}}},
        "/api/v1/video-paintings/{painting_id}/frames.zip": {"get": {
            "operationId": "getVideoPaintingZip", "tags": tag, "parameters": [painting_id],
            "responses": {**file_response("The painted frames as PNGs.", "application/zip"),
                          **_errors(404, 409)}}},
    }
