"""The worker body of deferred work: claim it, run its kind, store what the request
would have answered (or its error)."""

from __future__ import annotations

import datetime as dt
import logging

from flask import current_app
from sqlalchemy import and_, or_, update

from ..db import get_db
from ..errors import ApiError
from ..models import Work, utcnow

__all__ = ["run_work", "KINDS"]

log = logging.getLogger(__name__)


def _segmentation(work):
    from ..regions.service import create_segmentation

    return create_segmentation(work.params)


def _field_preview(work):
    from ..field.service import preview_body

    return preview_body(work.params)


#: Kind -> ``function(work) -> result dict`` (raising ApiError for a bad request).
KINDS = {"segmentation": _segmentation, "field_preview": _field_preview}


def run_work(work_id):
    """Run one delivery of a work row; returns ``"done"``, ``"failed"`` or ``"skipped"``
    (gone, finished, or running in a live attempt)."""
    db = get_db()
    now = utcnow()
    lost = now - dt.timedelta(seconds=current_app.config["JOB_TIME_LIMIT"])
    result = db.execute(update(Work).where(
        Work.id == work_id,
        or_(Work.status == "queued", and_(Work.status == "running", Work.started_at < lost)))
        .values(status="running", started_at=now, attempts=Work.attempts + 1))
    db.commit()
    if result.rowcount != 1:
        return "skipped"
    work = db.get(Work, work_id, populate_existing=True)
    if work.attempts > current_app.config["JOB_MAX_ATTEMPTS"]:
        values = dict(status="failed", error_code="too_many_attempts",
                      error_message="The work was attempted too often without finishing.")
    else:
        try:
            values = dict(status="done", result=KINDS[work.kind](work))
        except ApiError as exc:
            db.rollback()
            values = dict(status="failed", error_code=exc.code, error_message=exc.message,
                          error_field=exc.field)
    db.execute(update(Work).where(Work.id == work_id, Work.status == "running")
               .values(finished_at=utcnow(), **values))
    db.commit()
    return values["status"]
