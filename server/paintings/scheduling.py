"""Which queued job a delivery runs: fair across owners.

A paint message is a *token*: every queued job has published one, and a
worker that takes one runs the queued job chosen here, not necessarily the
one the message names.  The order is

1. the owner with the fewest jobs running,
2. then the owner whose last job started longest ago (never first),
3. then the oldest job,

so an owner with a backlog (up to ``MAX_ACTIVE_JOBS``) takes turns with every
other owner instead of making them wait behind all of it: a light user's job
runs on the next free worker.  Tokens still add up: a message whose own job
was run by an earlier token (or was cancelled, or is a duplicate) runs the
next fair job, or nothing when none is queued; a job is never without a
message (and the watchdog republishes any that is, :mod:`.recovery`).
"""

from __future__ import annotations

import datetime as dt

from sqlalchemy import func, select

from ..db import get_db
from ..models import Job

__all__ = ["fair_order", "fair_choice", "CANDIDATES"]

#: How many of the oldest queued jobs are weighed per delivery.
CANDIDATES = 500
_NEVER = dt.datetime(1970, 1, 1, tzinfo=dt.timezone.utc)


def fair_order(*, limit=CANDIDATES):
    """Ids of the queued jobs, the one to run first first."""
    db = get_db()
    queued = db.execute(select(Job.id, Job.owner_id, Job.created_at)
                        .where(Job.status == "queued")
                        .order_by(Job.created_at, Job.id).limit(limit)).all()
    if not queued:
        return []
    owners = sorted({owner for _, owner, _ in queued})
    running = dict(db.execute(select(Job.owner_id, func.count())
                              .where(Job.status == "running", Job.owner_id.in_(owners))
                              .group_by(Job.owner_id)).all())
    last_start = dict(db.execute(select(Job.owner_id, func.max(Job.started_at))
                                 .where(Job.owner_id.in_(owners))
                                 .group_by(Job.owner_id)).all())

    def key(row):
        job_id, owner, created_at = row
        return (running.get(owner, 0), last_start.get(owner) or _NEVER, created_at, job_id)

    return [job_id for job_id, _, _ in sorted(queued, key=key)]


def fair_choice(job_id):
    """The queued jobs a delivery of ``job_id`` should try to claim, in order, then
    ``job_id`` itself (which may be running, done or gone: the claim decides)."""
    order = fair_order()
    return order[:3] + ([job_id] if job_id not in order[:3] else [])
