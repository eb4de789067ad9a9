"""Candidate renders whose message was lost: the watchdog publishes them again.

Like painting jobs (:func:`server.paintings.recovery.republish_stranded`): a
candidate still ``queued`` ``JOB_REPUBLISH_AFTER`` seconds after it was
published is published again, once per period (a conditional update of its
``queued_at``), in every mode; a duplicate render does nothing
(:func:`server.evolutions.render.render_candidate` is idempotent).
"""

from __future__ import annotations

import datetime as dt
import logging

from flask import current_app
from sqlalchemy import and_, or_, select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db
from ..models import EvolutionCandidate, utcnow
from .tasks import EVOLVE_TASK

__all__ = ["republish_stranded_renders"]

log = logging.getLogger(__name__)


def republish_stranded_renders(*, now=None):
    """Publish again the renders queued longer than ``JOB_REPUBLISH_AFTER``; returns their ids."""
    db = get_db()
    now = now or utcnow()
    cutoff = now - dt.timedelta(seconds=current_app.config["JOB_REPUBLISH_AFTER"])
    cand = EvolutionCandidate
    rows = db.execute(select(cand.id, cand.queued_at).where(
        cand.status == "queued",
        or_(cand.queued_at < cutoff, and_(cand.queued_at.is_(None), cand.created_at < cutoff)))
        .order_by(cand.created_at)).all()
    republished = []
    for cand_id, queued_at in rows:
        seen = cand.queued_at == queued_at if queued_at is not None else cand.queued_at.is_(None)
        result = db.execute(update(cand).where(cand.id == cand_id, cand.status == "queued", seen)
                            .values(queued_at=now))
        db.commit()
        if result.rowcount != 1:
            continue
        try:
            celery_app().send_task(EVOLVE_TASK, args=[cand_id],
                                   queue=current_app.config["QUEUE_NAME"], retry=True,
                                   retry_policy=PUBLISH_RETRY)
        except Exception as exc:
            log.error("candidate %s: could not be published again: %s", cand_id, exc)
            continue
        republished.append(cand_id)
    if republished:
        log.warning("republished %d candidate render(s) left queued", len(republished))
    return republished
