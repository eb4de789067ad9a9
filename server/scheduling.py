"""Which queued work a delivery runs: fair across owners, paintings and renders alike.

A message is a *token*: every queued painting job and every queued candidate
render (an evolution's preview) has published one, and a worker that takes
one runs the queued work chosen here, of either kind, not necessarily the
one the message names.  Owners are ordered by

1. the fewest paintings and renders running,
2. then the longest since their last painting or render started (never first),
3. then the oldest queued work,

so an owner with a backlog (up to ``MAX_ACTIVE_JOBS`` paintings and
``MAX_ACTIVE_RENDERS`` renders) takes turns with every other owner instead of
making them wait behind all of it: a light user's painting or render runs on
the next free worker whatever the heavy user queued (90 renders of an
evolution ahead of it in the broker are 90 tokens, each of which serves the
fairest owner first).  When the message's own work belongs to the owner
whose turn it is, that runs (an owner's work keeps its own order).  Tokens
still add up: a message whose own work was run by an earlier token (or was
cancelled, or is a duplicate) runs the next fair work, or nothing when none is
queued; queued work is never without a message (and the watchdog republishes
any that is: :mod:`server.paintings.recovery`, :mod:`server.evolutions.recovery`).
"""

from __future__ import annotations

import datetime as dt

from flask import current_app
from sqlalchemy import func, select

from .db import get_db
from .models import Evolution, EvolutionCandidate, Job, utcnow

__all__ = ["JOB", "RENDER", "fair_order", "fair_choice", "run_token", "CANDIDATES"]

#: The kinds of work a token may run.
JOB, RENDER = "job", "render"
#: How many of the oldest queued items of each kind are weighed per delivery.
CANDIDATES = 500
_NEVER = dt.datetime(1970, 1, 1, tzinfo=dt.timezone.utc)


def _queued(limit):
    db = get_db()
    jobs = db.execute(select(Job.id, Job.owner_id, Job.created_at)
                      .where(Job.status == "queued")
                      .order_by(Job.created_at, Job.id).limit(limit)).all()
    C = EvolutionCandidate
    renders = db.execute(select(C.id, Evolution.owner_id, C.created_at)
                         .join(Evolution, Evolution.id == C.evolution_id)
                         .where(C.status == "queued")
                         .order_by(C.created_at, C.set_no, C.position).limit(limit)).all()
    # Candidates of one set share created_at: keep their set order.
    return ([(JOB, i, owner, created, n) for n, (i, owner, created) in enumerate(jobs)]
            + [(RENDER, i, owner, created, n) for n, (i, owner, created) in enumerate(renders)])


def _load(owners):
    """``(running, last_start)`` per owner over paintings and renders."""
    db = get_db()
    C = EvolutionCandidate
    live = utcnow() - dt.timedelta(seconds=current_app.config["JOB_STALE_AFTER"])
    running, last = {}, {}
    for owner, count in db.execute(select(Job.owner_id, func.count())
                                   .where(Job.status == "running", Job.owner_id.in_(owners))
                                   .group_by(Job.owner_id)).all():
        running[owner] = running.get(owner, 0) + count
    for owner, count in db.execute(select(Evolution.owner_id, func.count())
                                   .join(C, C.evolution_id == Evolution.id)
                                   .where(C.status == "running", C.started_at >= live,
                                          Evolution.owner_id.in_(owners))
                                   .group_by(Evolution.owner_id)).all():
        running[owner] = running.get(owner, 0) + count
    starts = db.execute(select(Job.owner_id, func.max(Job.started_at))
                        .where(Job.owner_id.in_(owners)).group_by(Job.owner_id)).all() + \
        db.execute(select(Evolution.owner_id, func.max(C.started_at))
                   .join(C, C.evolution_id == Evolution.id)
                   .where(Evolution.owner_id.in_(owners)).group_by(Evolution.owner_id)).all()
    for owner, started in starts:
        if started is not None and (owner not in last or started > last[owner]):
            last[owner] = started
    return running, last


def fair_order(*, limit=CANDIDATES):
    """The queued work, the one to run first first.

    Returns
    -------
    list of (str, str, str)
        ``(kind, id, owner_id)`` with ``kind`` :data:`JOB` or :data:`RENDER`.
    """
    queued = _queued(limit)
    if not queued:
        return []
    running, last = _load(sorted({row[2] for row in queued}))

    def key(row):
        kind, item, owner, created, n = row
        return (running.get(owner, 0), last.get(owner) or _NEVER, created, kind, n, item)

    return [(kind, item, owner) for kind, item, owner, _, _ in sorted(queued, key=key)]


def fair_choice(kind, item_id):
    """What a delivery of ``(kind, item_id)`` should try to claim, in order: its own
    work first when its owner's turn has come, else the fairest three; then its own
    work (which may be running, done or gone: the claim decides).

    Returns
    -------
    list of (str, str)
        ``(kind, id)`` pairs.
    """
    order = fair_order()
    own = next((row for row in order if row[:2] == (kind, item_id)), None)
    if own is not None and own[2] == order[0][2]:
        return [(kind, item_id)] + [row[:2] for row in order[:3] if row[:2] != (kind, item_id)]
    return [row[:2] for row in order[:3]] + [(kind, item_id)]


def run_token(kind, item_id, *, hostname=None):
    """One delivery of the message of ``(kind, item_id)``: run the fairest queued work
    (:func:`fair_choice`), a painting (:func:`server.paintings.worker.run_job`) or a
    candidate render (:func:`server.evolutions.render.claim_render`).

    Returns
    -------
    (str, str, str)
        ``(kind, id, outcome)`` of what ran: a :class:`~server.paintings.worker.Outcome`
        for a painting, ``"done"`` / ``"failed"`` / ``"skipped"`` for a render; the
        message's own work with its outcome (``busy``: a live attempt holds it)
        when nothing else could be claimed.
    """
    from .evolutions.render import claim_render, render_claimed
    from .paintings.worker import Outcome, run_job

    for other, item in fair_choice(kind, item_id):
        own = (other, item) == (kind, item_id)
        if other == JOB:
            outcome = run_job(item, hostname=hostname)
            if own or outcome not in (Outcome.SKIPPED, Outcome.BUSY):
                return JOB, item, outcome
        elif claim_render(item, redelivery=own):
            return RENDER, item, render_claimed(item)
    return kind, item_id, "skipped"
