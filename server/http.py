"""What every API view shares: ids, ownership, error answers, timestamps, file answers.

Views import their HTTP vocabulary from here; the error *format* and the
handlers that turn every exception into it live in :mod:`server.errors`.
"""

from __future__ import annotations

from flask import make_response, request

from .config import DOWNLOAD_CSP
from .db import ID_RE, get_db, is_id
from .errors import ApiError
from .identity import current_owner_id

__all__ = ["ApiError", "ID_RE", "ID_PATTERN", "is_id", "iso", "not_found", "owned",
           "bad_request", "bad_value", "conflict", "queue_unavailable", "blob_response",
           "file_response", "IMMUTABLE"]

#: Resource ids (:func:`server.db.new_id`) as a JSON Schema pattern.
ID_PATTERN = "^[0-9a-f]{32}$"
#: Cache-Control of content that never changes under its URL.
IMMUTABLE = "private, max-age=31536000, immutable"


def iso(value):
    """An aware datetime as ISO 8601 with ``Z``, or None."""
    return None if value is None else value.isoformat().replace("+00:00", "Z")


def not_found(kind, field=None):
    """404 ``not_found`` for a ``kind`` the owner has not (naming ``field`` if given)."""
    where = f" (field '{field}')" if field else ""
    return ApiError(404, "not_found", f"No such {kind} for this owner{where}.", field=field)


def owned(model, resource_id, kind, field=None):
    """The requesting owner's row of ``model`` with ``resource_id``.

    Raises
    ------
    ApiError
        404 for a malformed id, a missing row or another owner's row (which
        is simply not found).
    """
    if not is_id(resource_id):
        raise not_found(kind, field)
    row = get_db().get(model, resource_id)
    if row is None or row.owner_id != current_owner_id():
        raise not_found(kind, field)
    return row


def bad_request(message, field=None):
    """400 ``invalid_request``: the request has the wrong shape (unknown field, type)."""
    return ApiError(400, "invalid_request", message, field=field)


def bad_value(message, field):
    """422 ``invalid_value``: a value of the right type the engine cannot accept."""
    return ApiError(422, "invalid_value", message, field=field)


def conflict(code, message):
    """409 with ``code``: the resource is not in a state that allows the request."""
    return ApiError(409, code, message)


def queue_unavailable():
    """503 ``unavailable``: the broker did not take a job."""
    return ApiError(503, "unavailable", "The job queue is unavailable; try again.",
                    headers={"Retry-After": "5"})


def blob_response(data, media_type, *, etag=None, cache_control=IMMUTABLE, filename=None,
                  headers=None):
    """Answer stored bytes, conditional on ``etag`` (304 when it matches).

    Parameters
    ----------
    data : bytes
    media_type : str
    etag : str, optional
        Usually the blob's SHA-256.
    cache_control : str, optional
    filename : str, optional
        Sent as ``Content-Disposition: attachment`` (a browser saves it, an
        ``<img>`` still shows it); every download also gets a sandboxing CSP.
    headers : dict, optional
        Extra headers.
    """
    response = make_response(data)
    response.mimetype = media_type
    response.headers["Cache-Control"] = cache_control
    for key, value in (headers or {}).items():
        response.headers[key] = value
    response.headers["Content-Security-Policy"] = DOWNLOAD_CSP
    if filename:
        response.headers["Content-Disposition"] = f'attachment; filename="{filename}"'
    if etag is None:
        return response
    response.set_etag(etag)
    return response.make_conditional(request)


def file_response(path, media_type, *, etag, filename, cache_control=IMMUTABLE):
    """Stream a stored file as a download (conditional on ``etag``, as :func:`blob_response`)."""
    from flask import send_file

    response = send_file(path, mimetype=media_type, as_attachment=True, download_name=filename,
                         etag=etag, conditional=True, max_age=None)
    response.headers["Cache-Control"] = cache_control
    response.headers["Content-Security-Policy"] = DOWNLOAD_CSP
    return response
