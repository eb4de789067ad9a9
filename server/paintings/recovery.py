"""Jobs whose worker is gone or whose message was lost: the watchdog's checks, and
republishing after a restart.

Every change is a conditional update on the claim seen, so any number of
watchdogs (one per web server and worker, :mod:`server.watchdog`) can run at
once.
"""

from __future__ import annotations

import datetime as dt
import logging

from flask import current_app
from sqlalchemy import and_, or_, select, update

from ..db import get_db
from ..models import Job, utcnow
from .service import enqueue, fail_unqueued

__all__ = ["check_jobs", "republish_stranded", "requeue_after_restart"]

log = logging.getLogger(__name__)


def check_jobs(*, now=None):
    """Fail or requeue running jobs stuck past their limits.

    * running longer than ``JOB_TIME_LIMIT`` (plus the stale margin) -> failed
      ``timeout``;
    * no heartbeat for ``JOB_STALE_AFTER`` seconds -> queued again and
      republished, or failed ``worker_lost`` once ``JOB_MAX_ATTEMPTS`` attempts
      were made.

    Every change is conditional on the claim seen, so several watchdogs (one
    per web server and worker) can run at once.  Then the queued jobs whose
    message may be lost are published again (:func:`republish_stranded`).

    Returns
    -------
    dict
        ``{"failed": [...ids], "requeued": [...ids], "republished": [...ids]}``.
    """
    db = get_db()
    now = now or utcnow()
    stale_after = dt.timedelta(seconds=current_app.config["JOB_STALE_AFTER"])
    hard_cutoff = now - dt.timedelta(seconds=current_app.config["JOB_TIME_LIMIT"]) - stale_after
    stale_cutoff = now - stale_after
    failed, requeued = [], []
    rows = db.execute(select(Job.id, Job.claim, Job.started_at, Job.heartbeat_at, Job.attempts)
                      .where(Job.status == "running")).all()
    for job_id, claim, started_at, heartbeat_at, attempts in rows:
        guard = (Job.id == job_id, Job.status == "running",
                 Job.claim == claim if claim is not None else Job.claim.is_(None))
        if started_at is not None and started_at < hard_cutoff:
            values = dict(status="failed", error_code="timeout", claim=None, finished_at=now,
                          error_message=f"The painting ran longer than the limit of "
                                        f"{current_app.config['JOB_TIME_LIMIT']} s.")
            bucket = failed
        elif heartbeat_at is None or heartbeat_at < stale_cutoff:
            if attempts >= current_app.config["JOB_MAX_ATTEMPTS"]:
                values = dict(status="failed", error_code="worker_lost", claim=None,
                              finished_at=now,
                              error_message=f"The worker painting this stopped responding "
                                            f"({attempts} attempts).")
                bucket = failed
            else:
                values = dict(status="queued", claim=None, stage="requeued", queued_at=now)
                bucket = requeued
        else:
            continue
        result = db.execute(update(Job).where(*guard).values(**values))
        db.commit()
        if result.rowcount == 1:
            bucket.append(job_id)
    for job_id in requeued:
        log.warning("job %s: worker lost, requeued", job_id)
        _publish_or_fail(job_id)
    for job_id in failed:
        log.warning("job %s: failed by the watchdog", job_id)
    return {"failed": failed, "requeued": requeued, "republished": republish_stranded(now=now)}


def republish_stranded(*, now=None):
    """Publish again every job queued for longer than ``JOB_REPUBLISH_AFTER`` seconds.

    The jobs table is the truth, the broker only carries ids: a broker that
    lost its messages (Redis restarted empty, a queue purged) must not strand
    a job in ``queued``, in any mode.  Each job's ``queued_at`` is moved to
    ``now`` by a conditional update on the value seen, so of several watchdogs
    one republishes it, once per period; the extra message a job may get is
    harmless (a delivery of a job no longer queued does nothing).  A broker
    still down leaves the job queued, for the next pass.

    Returns
    -------
    list of str
        The ids published again.
    """
    db = get_db()
    now = now or utcnow()
    cutoff = now - dt.timedelta(seconds=current_app.config["JOB_REPUBLISH_AFTER"])
    rows = db.execute(select(Job.id, Job.queued_at).where(
        Job.status == "queued",
        or_(Job.queued_at < cutoff, and_(Job.queued_at.is_(None), Job.created_at < cutoff)))
        .order_by(Job.created_at)).all()
    republished = []
    for job_id, queued_at in rows:
        seen = Job.queued_at == queued_at if queued_at is not None else Job.queued_at.is_(None)
        result = db.execute(update(Job).where(Job.id == job_id, Job.status == "queued", seen)
                            .values(queued_at=now))
        db.commit()
        if result.rowcount != 1:
            continue
        try:
            enqueue(job_id)
        except Exception as exc:
            log.error("job %s: could not be published again: %s", job_id, exc)
            continue
        republished.append(job_id)
    if republished:
        log.warning("republished %d job(s) queued longer than %s s", len(republished),
                    current_app.config["JOB_REPUBLISH_AFTER"])
    return republished


def _publish_or_fail(job_id):
    try:
        enqueue(job_id)
    except Exception as exc:
        log.error("job %s: could not be published: %s", job_id, exc)
        fail_unqueued(job_id, "The job could not be handed to a worker: the broker is "
                              "unavailable.")


def requeue_after_restart():
    """Republish every queued job (embedded mode, after a restart).

    The embedded filesystem queue loses a message the moment a worker takes
    it, and a restart may lose messages still in memory; the jobs table is the
    truth, so every queued job is published again (duplicates are harmless:
    a delivery of a job that is no longer queued does nothing).

    Returns
    -------
    list of str
        The ids republished.
    """
    db = get_db()
    ids = db.scalars(select(Job.id).where(Job.status == "queued")
                     .order_by(Job.created_at)).all()
    for job_id in ids:
        _publish_or_fail(job_id)
    return list(ids)
