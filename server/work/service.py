"""Deferring a request's work: the row, its message, and republishing lost messages."""

from __future__ import annotations

import datetime as dt
import logging

from flask import current_app
from sqlalchemy import or_, select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db, new_id
from ..http import queue_unavailable
from ..models import Work, utcnow

__all__ = ["WORK_TASK", "should_defer", "defer", "republish_stranded_work"]

log = logging.getLogger(__name__)

WORK_TASK = "painterly.work"


def should_defer(image):
    """Whether the work on ``image`` (an Image row) goes to a worker."""
    return image.width * image.height > int(current_app.config["SYNC_MAX_PIXELS"])


def _publish(work_id):
    celery_app().send_task(WORK_TASK, args=[work_id], queue=current_app.config["QUEUE_NAME"],
                           retry=True, retry_policy=PUBLISH_RETRY)


def defer(owner_id, kind, params):
    """Store the work and publish it; returns the row (503 if the broker refuses)."""
    db = get_db()
    work = Work(id=new_id(), owner_id=owner_id, kind=kind, params=params)
    db.add(work)
    db.commit()
    try:
        _publish(work.id)
    except Exception as exc:
        log.error("work %s could not be published: %s", work.id, exc)
        db.execute(update(Work).where(Work.id == work.id)
                   .values(status="failed", error_code="unavailable",
                           error_message="The work could not be handed to a worker.",
                           finished_at=utcnow()))
        db.commit()
        raise queue_unavailable() from None
    return work


def republish_stranded_work(*, now=None):
    """Publish again the work queued (or running, its worker lost: started longer
    than ``JOB_TIME_LIMIT`` ago) whose message is older than ``JOB_REPUBLISH_AFTER``;
    each by a conditional update of ``queued_at``, so one watchdog wins.  Returns the ids."""
    db = get_db()
    now = now or utcnow()
    cfg = current_app.config
    cutoff = now - dt.timedelta(seconds=cfg["JOB_REPUBLISH_AFTER"])
    lost = now - dt.timedelta(seconds=cfg["JOB_TIME_LIMIT"])
    rows = db.execute(select(Work.id, Work.queued_at).where(
        or_(Work.status == "queued", (Work.status == "running") & (Work.started_at < lost)),
        or_(Work.queued_at.is_(None), Work.queued_at < cutoff))).all()
    republished = []
    for work_id, queued_at in rows:
        seen = Work.queued_at == queued_at if queued_at is not None else Work.queued_at.is_(None)
        result = db.execute(update(Work).where(Work.id == work_id, seen).values(queued_at=now))
        db.commit()
        if result.rowcount != 1:
            continue
        try:
            _publish(work_id)
        except Exception as exc:
            log.error("work %s: could not be published again: %s", work_id, exc)
            continue
        republished.append(work_id)
    return republished
