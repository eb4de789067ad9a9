"""Building blocks of the OpenAPI document that every feature's ``openapi`` module uses.

Knows no feature: :mod:`server.openapi` assembles the document from the
features' ``schemas()`` and ``paths()``, which are written with these.
"""

from __future__ import annotations

import re

from .http import ID_PATTERN

__all__ = ["ID", "NULLABLE_TIME", "BINARY", "LOCATION", "ERROR_TEXT", "ref", "json_content",
           "errors", "ok", "file_response", "id_param", "painter_schema_name"]

ID = {"type": "string", "pattern": ID_PATTERN,
      "description": "Random 128-bit id, 32 lowercase hex digits."}
NULLABLE_TIME = {"type": ["string", "null"], "format": "date-time"}
BINARY = {"type": "string", "format": "binary"}
LOCATION = {"Location": {"description": "URL of the created resource.",
                         "schema": {"type": "string"}}}

#: What each error status means, unless a feature says it in its own words.
ERROR_TEXT = {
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


def ref(name):
    """A reference to the component schema ``name``."""
    return {"$ref": f"#/components/schemas/{name}"}


def json_content(schema):
    """A ``content`` object of one JSON ``schema``."""
    return {"application/json": {"schema": schema}}


def errors(*codes, texts=ERROR_TEXT):
    """Error responses of ``codes``, plus 401 and 503 which every operation may answer."""
    return {str(code): {"description": texts[code], "content": json_content(ref("Error"))}
            for code in sorted({*codes, 401, 503})}


def ok(description, schema, status=200, headers=None):
    """A success response with a JSON body."""
    out = {"description": description, "content": json_content(schema)}
    if headers:
        out["headers"] = headers
    return {str(status): out}


def file_response(description, media_type):
    """A file download: 200 with the bytes, 304 when the ETag matched."""
    return {"200": {"description": description, "content": {media_type: {"schema": BINARY}}},
            "304": {"description": "Not modified (ETag matched)."}}


def painter_schema_name(painter, suffix):
    """The name of a component schema of the registered painter ``painter``:
    ``painter_schema_name("segmentation", "Params") == "SegmentationParams"``."""
    camel = "".join(part[:1].upper() + part[1:] for part in re.split(r"[^A-Za-z0-9]+", painter))
    return f"{camel}{suffix}"


def id_param(name, description):
    """A path parameter holding a resource id."""
    return {"name": name, "in": "path", "required": True, "description": description,
            "schema": ID}
