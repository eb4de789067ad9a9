"""``GET /healthz``: is the database reachable, is the broker reachable, is the engine warm.

``engine`` is the warm-up of this process (:mod:`server.warmup`): ``warming``
while its kernels are being compiled or loaded (the server works, and
paintings asked for meanwhile are queued and finish), then ``ready`` (or
``failed``: the first paintings are merely slow).  It never makes the check
fail.
"""

from __future__ import annotations

import logging

from flask import Blueprint, current_app, jsonify
from sqlalchemy import text

from .db import database
from .warmup import warmup_state

__all__ = ["bp", "check_database", "check_broker"]

log = logging.getLogger(__name__)

bp = Blueprint("health", __name__)


def check_database(app):
    with database(app).engine.connect() as conn:
        conn.execute(text("SELECT 1"))


def check_broker(app):
    celery = app.extensions["celery"]
    with celery.connection_for_write() as conn:
        conn.ensure_connection(max_retries=1, timeout=3)


@bp.get("/healthz")
def healthz():
    app = current_app._get_current_object()
    report = {}
    for name, check in (("database", check_database), ("broker", check_broker)):
        try:
            check(app)
            report[name] = "ok"
        except Exception as exc:
            log.warning("health check of the %s failed: %s", name, exc)
            report[name] = "unavailable"
    healthy = all(value == "ok" for value in report.values())
    warmup = warmup_state(app)
    body = {"status": "ok" if healthy else "unavailable", **report, "engine": warmup["state"],
            "warmup": warmup}
    if not healthy:
        failing = ", ".join(k for k, v in report.items() if v != "ok")
        body["error"] = {"code": "unavailable", "message": f"Unavailable: {failing}."}
    response = jsonify(body)
    response.status_code = 200 if healthy else 503
    response.headers["Cache-Control"] = "no-store"
    return response
