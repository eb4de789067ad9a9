"""Video chunks whose message the broker lost are published again.

As for paintings (:mod:`server.paintings.recovery`), the database is the truth
and the broker carries ids: a video painting is one message per chunk, and a
broker restarted empty (or a purged queue, or a worker killed before it
claimed) would leave its chunks ``queued`` for ever.  So every watchdog pass
(:mod:`server.watchdog`, in every web server and worker, in every mode)
publishes again each chunk of a queued or running painting that is

* ``queued`` with its message older than ``JOB_REPUBLISH_AFTER``, or
* ``running`` without a heartbeat for ``JOB_STALE_AFTER`` (its worker died:
  a new delivery claims it and resumes after its last painted frame) and
  not republished within ``JOB_REPUBLISH_AFTER`` either,

moving its ``queued_at`` to now by an update conditional on the value seen,
so of several watchdogs one publishes, once per period.  A chunk whose
``attempts`` reached ``JOB_MAX_ATTEMPTS`` fails its painting ``worker_lost``
instead.  A duplicate message is harmless: the worker's claim is conditional.
"""

from __future__ import annotations

import datetime as dt
import logging

from flask import current_app
from sqlalchemy import and_, or_, select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db
from ..models import VideoChunk, VideoPainting, utcnow
from .tasks import VIDEO_TASK

__all__ = ["republish_stranded_chunks"]

log = logging.getLogger(__name__)


def _publish(job_id, number):
    celery_app().send_task(VIDEO_TASK, args=[job_id, number],
                           queue=current_app.config["QUEUE_NAME"], retry=True,
                           retry_policy=PUBLISH_RETRY)


def republish_stranded_chunks(*, now=None, older_than=None):
    """Publish again the chunks stranded by a lost message or a dead worker.

    Parameters
    ----------
    now : datetime, optional
    older_than : float, optional
        Seconds a message must be old to be published again (default
        ``JOB_REPUBLISH_AFTER``; 0 after the embedded queue was purged at start).

    Returns
    -------
    dict
        ``{"republished": [[painting_id, number], ...], "failed": [painting_id, ...]}``.
    """
    db = get_db()
    now = now or utcnow()
    cfg = current_app.config
    cutoff = now - dt.timedelta(seconds=cfg["JOB_REPUBLISH_AFTER"] if older_than is None
                                else older_than)
    stale = now - dt.timedelta(seconds=cfg["JOB_STALE_AFTER"])
    C, P = VideoChunk, VideoPainting
    old_message = or_(C.queued_at.is_(None), C.queued_at <= cutoff)
    rows = db.execute(
        select(C.painting_id, C.number, C.queued_at, C.status, C.attempts)
        .join(P, P.id == C.painting_id)
        .where(P.status.in_(("queued", "running")), old_message,
               or_(C.status == "queued",
                   and_(C.status == "running",
                        or_(C.heartbeat_at.is_(None), C.heartbeat_at < stale))))
        .order_by(P.created_at, C.number)).all()
    republished, failed = [], []
    for job_id, number, queued_at, status, attempts in rows:
        if status == "running" and attempts >= cfg["JOB_MAX_ATTEMPTS"]:
            result = db.execute(
                update(P).where(P.id == job_id, P.status.in_(("queued", "running")))
                .values(status="failed", error_code="worker_lost", finished_at=now,
                        error_message=f"The worker painting frames {number} of this stopped "
                                      f"responding ({attempts} attempts)."))
            db.commit()
            if result.rowcount == 1:
                failed.append(job_id)
            continue
        seen = C.queued_at == queued_at if queued_at is not None else C.queued_at.is_(None)
        result = db.execute(update(C).where(C.painting_id == job_id, C.number == number,
                                            C.status == status, seen)
                            .values(queued_at=now))
        db.commit()
        if result.rowcount != 1:
            continue
        try:
            _publish(job_id, number)
        except Exception as exc:          # the broker still down: the next pass tries again
            log.error("video painting %s chunk %d: could not be published again: %s",
                      job_id, number, exc)
            continue
        republished.append([job_id, number])
    if republished:
        log.warning("republished %d video chunk(s) stranded longer than %s s",
                    len(republished), cfg["JOB_REPUBLISH_AFTER"])
    return {"republished": republished, "failed": failed}
