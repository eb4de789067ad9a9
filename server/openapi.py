"""The OpenAPI 3.1 document of the HTTP API v1, served at ``/api/v1/openapi.json``.

Assembled from every feature's ``openapi`` module (``schemas()`` and
``paths()``, written with :mod:`server.schema`), plus what belongs to no
feature: the error body, the health check and this document itself.  Only
this module knows the list of features' documents; none of them imports it.
"""

from __future__ import annotations

from .evolutions import openapi as evolutions
from .field import openapi as field
from .images import openapi as images
from .painters import openapi as painters
from .paintings import openapi as paintings
from .presets import openapi as presets
from .previews import openapi as previews
from .projects import openapi as projects
from .regions import openapi as regions
from .salience import openapi as salience
from .schema import json_content, ref
from .tokens import openapi as tokens
from .videos import openapi as videos
from .work import openapi as work

__all__ = ["openapi_document", "FEATURES"]

#: The features' documents, in the order their operations are listed.
FEATURES = (tokens, images, presets, painters, paintings, previews, regions, field, evolutions,
            videos, salience, work, projects)


def _schemas():
    error_body = {
        "type": "object", "required": ["code", "message"],
        "properties": {"code": {"type": "string", "description": "snake_case error code."},
                       "message": {"type": "string"},
                       "field": {"type": "string",
                                 "description": "The request field at fault, if one is."}},
    }
    return {
        "Error": {"type": "object", "required": ["error"],
                  "properties": {"error": ref("ErrorBody")}},
        "ErrorBody": error_body,
        "Health": {"type": "object", "required": ["status", "database", "broker", "engine"],
                   "properties": {"status": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "database": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "broker": {"type": "string", "enum": ["ok", "unavailable"]},
                                  "engine": {"type": "string",
                                             "enum": ["warming", "ready", "failed"],
                                             "description": "The engine's warm-up in this "
                                                            "process: its kernels compiled or "
                                                            "loaded (ready) or not yet."},
                                  "warmup": {"type": "object", "required": ["state"],
                                             "properties": {
                                                 "state": {"type": "string"},
                                                 "done": {"type": "integer"},
                                                 "total": {"type": "integer"},
                                                 "seconds": {"type": ["number", "null"]}}},
                                  "error": ref("ErrorBody")}},
    }


def _paths():
    return {
        "/api/v1/openapi.json": {"get": {
            "operationId": "getOpenapi", "tags": ["meta"],
            "responses": {"200": {"description": "This document.",
                                  "content": json_content({"type": "object"})}}}},
        "/healthz": {"get": {
            "operationId": "health", "tags": ["meta"], "security": [],
            "responses": {"200": {"description": "Database and broker reachable.",
                                  "content": json_content(ref("Health"))},
                          "503": {"description": "The database or the broker is unreachable.",
                                  "content": json_content(ref("Health"))}}}},
    }


#: What any operation of a kind may answer besides its own responses.
_UNSAFE_ERRORS = {
    "403": "A cookie-authenticated request from another origin (server.csrf): "
           "cross_site_request.",
}


#: The operations that make jobs or store bytes, under the owner's quotas (server.quotas).
_QUOTA_OPERATIONS = {"uploadImage", "createPainting", "createSegmentation", "createEvolution",
                     "rateCandidate", "finishEvolution", "createProject", "importProject",
                     "duplicateProject"}
_QUOTA_ERROR = ("The owner is at a quota (too_many_jobs, too_many_renders, storage_quota); "
                "Retry-After says when to try again.")


def _add_shared_errors(paths):
    """Every POST/PUT/PATCH/DELETE may answer 403 ``cross_site_request``, and the
    operations under quotas 429."""
    def error(text):
        return {"description": text, "content": json_content(ref("Error")),
                "headers": {"Retry-After": {"schema": {"type": "integer"}}}}

    for operations in paths.values():
        for method, operation in operations.items():
            if method in ("post", "put", "patch", "delete"):
                for status, text in _UNSAFE_ERRORS.items():
                    operation["responses"].setdefault(
                        status, {"description": text, "content": json_content(ref("Error"))})
            if operation.get("operationId") in _QUOTA_OPERATIONS:
                operation["responses"].setdefault("429", error(_QUOTA_ERROR))


def openapi_document():
    """Return the OpenAPI 3.1 document as a dict."""
    paths, schemas = {}, dict(_schemas())
    for feature in FEATURES:
        paths.update(feature.paths())
        theirs = feature.schemas()
        clash = sorted(set(theirs) & set(schemas))
        if clash:       # e.g. a new painter whose schema names another's
            raise RuntimeError(f"{feature.__name__} redefines the schemas {clash}")
        schemas.update(theirs)
    paths.update(_paths())
    _add_shared_errors(paths)
    return {
        "openapi": "3.1.0",
        "info": {
            "title": "Painterly API", "version": "1.0.0",
            "description": "Turn photos into stroke-based paintings. Upload an image, pick "
                           "a painter (GET /api/v1/painters), start a painting with one of "
                           "its presets and optional parameters, poll it, download PNG, SVG "
                           "or the stroke list. Every error is "
                           "{\"error\": {\"code\", \"message\"}}.",
        },
        "security": [{}, {"bearerAuth": []}, {"sessionCookie": []}],
        "paths": paths,
        "components": {
            "schemas": schemas,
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
