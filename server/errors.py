"""JSON errors: every error response is ``{"error": {"code", "message"}}``.

:class:`ApiError` is raised by views; the handlers registered by
:func:`init_app` turn it, every :class:`~werkzeug.exceptions.HTTPException`
and any unexpected exception into JSON, so no HTML error page or traceback
ever leaves the server.  Errors about one request field also carry
``"field"``.
"""

from __future__ import annotations

import logging
import re

from flask import jsonify
from sqlalchemy.exc import OperationalError
from werkzeug.exceptions import HTTPException

__all__ = ["ApiError", "error_response", "http_error_code", "init_app"]

log = logging.getLogger(__name__)

# Codes of the HTTP errors Werkzeug raises by itself (routing, body limits).
_HTTP_CODES = {
    400: "invalid_request",
    401: "unauthorized",
    403: "forbidden",
    404: "not_found",
    405: "method_not_allowed",
    406: "not_acceptable",
    409: "conflict",
    413: "too_large",
    414: "uri_too_long",
    415: "unsupported_media_type",
    422: "invalid_value",
    429: "too_many_requests",
    431: "headers_too_large",
    500: "internal_error",
    501: "not_implemented",
    503: "unavailable",
}


class ApiError(Exception):
    """An error answered as JSON.

    Parameters
    ----------
    status : int
        HTTP status (4xx or 503).
    code : str
        snake_case machine-readable code.
    message : str
        Human-readable explanation.
    field : str, optional
        The request field at fault (``"style.opacity"``, ``"file"``).
    headers : dict, optional
        Extra response headers.
    """

    def __init__(self, status, code, message, *, field=None, headers=None):
        super().__init__(message)
        self.status = status
        self.code = code
        self.message = message
        self.field = field
        self.headers = headers or {}


def http_error_code(status):
    """The ``code`` of the error body for a bare HTTP status (413 -> ``too_large``)."""
    return _HTTP_CODES.get(status, "http_error")


def error_response(status, code, message, *, field=None, headers=None):
    body = {"code": code, "message": message}
    if field is not None:
        body["field"] = field
    response = jsonify({"error": body})
    response.status_code = status
    for key, value in (headers or {}).items():
        response.headers[key] = value
    return response


def _strip_html(text):
    return re.sub(r"<[^>]+>", "", text or "").strip()


def _too_large_message():
    """Which limit a 413 is about: the body's length, or (a body within it) the parts
    of a multipart form."""
    from flask import has_request_context, request

    limit = request.max_content_length if has_request_context() else None
    length = request.content_length if has_request_context() else None
    if (limit is not None and length is not None and length <= limit
            and request.mimetype == "multipart/form-data"):
        return (f"The multipart body has more than {request.max_form_parts:,} parts or a "
                f"non-file field over {request.max_form_memory_size:,} bytes; an upload is "
                "one part, 'file'.")
    message = "The request body is larger than the server accepts"
    return message + (f" ({limit:,} bytes at most)." if limit else ".")


def _api_error(exc):
    return error_response(exc.status, exc.code, exc.message, field=exc.field,
                          headers=exc.headers)


def _http_error(exc):
    status = exc.code or 500
    code = _HTTP_CODES.get(status, "http_error")
    if status == 413:
        message = _too_large_message()
    else:
        message = _strip_html(exc.description) or exc.name
    headers = {}
    if status == 405 and exc.response is None:
        allowed = exc.get_headers()
        headers = {k: v for k, v in allowed if k.lower() == "allow"}
    return error_response(status, code, message, headers=headers)


def _unexpected_error(exc):
    if isinstance(exc, HTTPException):
        return _http_error(exc)
    if isinstance(exc, OperationalError):
        log.exception("database unavailable")
        return error_response(503, "unavailable", "The database is unavailable; try again.",
                              headers={"Retry-After": "5"})
    log.exception("unexpected error")
    return error_response(500, "internal_error", "An unexpected error occurred on the server.")


def init_app(app):
    app.register_error_handler(ApiError, _api_error)
    app.register_error_handler(HTTPException, _http_error)
    app.register_error_handler(Exception, _unexpected_error)
