"""OpenAPI of the images feature (uploads)."""

from __future__ import annotations

from ..schema import BINARY, ID, LOCATION, errors, file_response, id_param, ok, ref

__all__ = ["schemas", "paths"]


def schemas():
    return {
        "Image": {"type": "object",
                  "required": ["id", "width", "height", "url", "content_url", "display_url",
                               "thumbnail_url", "created_at"],
                  "properties": {"id": ID, "width": {"type": "integer", "minimum": 1},
                                 "height": {"type": "integer", "minimum": 1},
                                 "url": {"type": "string"}, "content_url": {"type": "string"},
                                 "display_url": {"type": "string"},
                                 "thumbnail_url": {"type": "string"},
                                 "created_at": {"type": "string", "format": "date-time"}}},
        "Upload": {"type": "object", "required": ["file"], "additionalProperties": False,
                   "properties": {"file": {**BINARY, "description":
                                           "PNG, JPEG, WebP, BMP, TIFF or GIF (first frame)."}}},
    }


def paths():
    image_id = id_param("image_id", "Id of the uploaded image.")
    return {
        "/api/v1/images": {"post": {
            "operationId": "uploadImage", "tags": ["images"],
            "summary": "Upload a photo; its bytes are stored as uploaded after one guarded "
                       "decode (pixel and frame caps) that checks them and makes a thumbnail; "
                       "width and height are after the EXIF orientation.",
            "requestBody": {"required": True,
                            "content": {"multipart/form-data": {"schema": ref("Upload")}}},
            "responses": {**ok("The stored image.", ref("Image"), 201, LOCATION),
                          **errors(400, 413, 415, 422)}}},
        "/api/v1/images/{image_id}": {
            "get": {"operationId": "getImage", "tags": ["images"], "parameters": [image_id],
                    "responses": {**ok("The image.", ref("Image")), **errors(404)}},
            "delete": {"operationId": "deleteImage", "tags": ["images"],
                       "parameters": [image_id],
                       "summary": "Delete the image with its paintings (running ones are "
                                  "cancelled), segmentations, evolutions and their files.",
                       "responses": {"204": {"description": "Deleted."}, **errors(404)}}},
        "/api/v1/images/{image_id}/content": {"get": {
            "operationId": "getImageContent", "tags": ["images"], "parameters": [image_id],
            "responses": {**file_response("The original bytes as uploaded (PNG, JPEG, WebP, "
                                          "BMP, TIFF or GIF).", "image/*"),
                          **errors(404)}}},
        "/api/v1/images/{image_id}/display": {"get": {
            "operationId": "getImageDisplay", "tags": ["images"], "parameters": [image_id],
            "summary": "The photo as a browser shows it the way the engine sees it: the "
                       "original (a JPEG, or a web format without a rotating EXIF tag), else "
                       "an RGB PNG with the orientation applied, made once.",
            "responses": {**file_response("The display image.", "image/*"),
                          **errors(404, 422, 503)}}},
        "/api/v1/images/{image_id}/thumbnail": {"get": {
            "operationId": "getImageThumbnail", "tags": ["images"], "parameters": [image_id],
            "responses": {**file_response("JPEG thumbnail, at most IMAGE_THUMBNAIL_SIZE px "
                                          "(512) on its longest side.", "image/jpeg"),
                          **errors(404, 422, 503)}}},
    }
