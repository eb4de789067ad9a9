"""OpenAPI of deferred work: ``GET /api/v1/work/{work_id}`` and the 202 that points there."""

from __future__ import annotations

from ..schema import (
    ID,
    LOCATION,
    NULLABLE_TIME,
    errors,
    id_param,
    ok,
    ref,
)

__all__ = ["schemas", "paths", "deferred"]


def schemas():
    return {"Work": {
        "type": "object", "required": ["id", "kind", "status", "work_url", "created_at"],
        "description": "Work of a request on a large image (over SYNC_MAX_PIXELS) done by a "
                       "worker: poll work_url until status is done (result: what the request "
                       "answers for a small image) or failed (error: its error).",
        "properties": {"id": ID, "kind": {"type": "string",
                                          "enum": ["segmentation", "field_preview"]},
                       "status": {"type": "string",
                                  "enum": ["queued", "running", "done", "failed"]},
                       "work_url": {"type": "string"},
                       "created_at": {"type": "string", "format": "date-time"},
                       "finished_at": NULLABLE_TIME,
                       "result": {"type": "object"},
                       "error": ref("ErrorBody")}}}


def deferred(what):
    """The 202 of an endpoint whose work on a large image a worker does."""
    return ok(f"The image is large: a worker makes the {what}; poll the work (Location) "
              "until it is done.", ref("Work"), 202,
              {**LOCATION, "Retry-After": {"schema": {"type": "integer"}}})


def paths():
    return {"/api/v1/work/{work_id}": {"get": {
        "operationId": "getWork", "tags": ["work"],
        "summary": "A deferred request: its status, then its answer or its error.",
        "parameters": [id_param("work_id", "Id of the work (from a 202's Location).")],
        "responses": {**ok("The work.", ref("Work"),
                           headers={"Retry-After": {"schema": {"type": "integer"}}}),
                      **errors(404)}}}}
