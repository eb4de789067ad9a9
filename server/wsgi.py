"""The production HTTP server of ``painterly serve``: waitress, answering its own
errors in the API's JSON shape.

waitress refuses some requests before the app sees them (a body over its
``max_request_body_size``, headers too large, malformed requests) with a
plain-text page; here they are ``{"error": {"code", "message"}}`` like every
other error.  Its body limit is the app's ``MAX_CONTENT_LENGTH``: a request
declaring more is refused from its headers, before its body is buffered.
"""

from __future__ import annotations

import json

from waitress import create_server
from waitress.channel import HTTPChannel
from waitress.task import ErrorTask

from .errors import http_error_code

__all__ = ["make_server", "JsonErrorTask"]


class JsonErrorTask(ErrorTask):
    """waitress's error answer, as JSON."""

    def execute(self):
        error = self.request.error
        limit = self.channel.server.adj.max_request_body_size
        if error.code == 413:
            message = (f"The request body is larger than the server accepts ({limit:,} bytes "
                       "at most).")
        else:
            message = f"{error.reason}: {str(error.body).strip()[:300]}".rstrip(": ")
        body = json.dumps({"error": {"code": http_error_code(error.code),
                                     "message": message}}).encode("utf-8")
        self.status = f"{error.code} {error.reason}"
        self.response_headers.extend([("Content-Type", "application/json"),
                                      ("Cache-Control", "no-store")])
        self.set_close_on_finish()
        self.content_length = len(body)
        self.write(body)


class _JsonErrorChannel(HTTPChannel):
    error_task_class = JsonErrorTask


def make_server(app, *, host, port, threads):
    """A waitress server of ``app`` on ``host:port`` with JSON errors (not started).

    Returns
    -------
    waitress.server.BaseWSGIServer
        Call ``run()``; ``effective_port`` is the bound port.
    """
    server = create_server(app, host=host, port=port, threads=threads, ident="painterly",
                           max_request_body_size=int(app.config["MAX_CONTENT_LENGTH"]))
    server.channel_class = _JsonErrorChannel
    return server
