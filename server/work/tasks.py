"""The deferred-work task: thin, the work is :func:`server.work.worker.run_work`."""

from __future__ import annotations

from celery import shared_task

from .service import WORK_TASK
from .worker import run_work

__all__ = ["WORK_TASK", "work_task"]


@shared_task(name=WORK_TASK, acks_late=True, reject_on_worker_lost=True, ignore_result=True)
def work_task(work_id):
    """Run one deferred request's work."""
    return run_work(work_id)
