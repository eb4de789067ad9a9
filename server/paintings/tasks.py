"""The painting task: thin, its delivery is a token of the fair scheduler
(:func:`server.scheduling.run_token`, which paints with
:func:`server.paintings.worker.run_job`)."""

from __future__ import annotations

from celery import shared_task

from ..scheduling import JOB, run_token
from .exports import EXPORT_TASK, build_export
from .worker import Outcome

__all__ = ["PAINT_TASK", "paint_task", "EXPORT_TASK", "export_task"]

PAINT_TASK = "painterly.paint"


@shared_task(bind=True, name=PAINT_TASK, acks_late=True, reject_on_worker_lost=True,
             ignore_result=True, max_retries=None)
def paint_task(self, job_id):
    """Paint one job."""
    from flask import current_app

    kind, item, outcome = run_token(JOB, job_id, hostname=self.request.hostname)
    if (kind, item, outcome) == (JOB, job_id, Outcome.BUSY):
        # Delivered again while the row says running: a redelivery after the
        # worker died (or a duplicate).  Look again once a live attempt would
        # have beaten; the attempt counter caps how often a job is redone.
        retries = self.request.retries or 0
        if retries < current_app.config["JOB_MAX_ATTEMPTS"]:
            raise self.retry(countdown=current_app.config["JOB_STALE_AFTER"] + 1)
    return outcome


@shared_task(name=EXPORT_TASK, acks_late=True, reject_on_worker_lost=True, ignore_result=True)
def export_task(job_id, kind):
    """Build and store one large export (SVG or stroke JSON) of a done painting."""
    return build_export(job_id, kind)
