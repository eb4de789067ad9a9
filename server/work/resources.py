"""The JSON of a work resource, and the 202 that defers a request to it."""

from __future__ import annotations

from flask import jsonify, url_for

from ..http import iso

__all__ = ["work_resource", "accepted"]


def work_resource(work, result=None):
    """``{"id", "kind", "status", "work_url", "created_at", "finished_at"}``, with
    ``result`` when done and ``error`` when failed."""
    body = {"id": work.id, "kind": work.kind, "status": work.status,
            "work_url": url_for("api.work.get_work", work_id=work.id),
            "created_at": iso(work.created_at), "finished_at": iso(work.finished_at)}
    if work.status == "done":
        body["result"] = result
    elif work.status == "failed":
        body["error"] = {"code": work.error_code, "message": work.error_message}
        if work.error_field:
            body["error"]["field"] = work.error_field
    return body


def accepted(work):
    """202 with the work resource, ``Location`` and ``Retry-After``."""
    response = jsonify(work_resource(work))
    response.status_code = 202
    response.headers["Location"] = response.get_json()["work_url"]
    response.headers["Retry-After"] = "1"
    return response
