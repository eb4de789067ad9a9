"""The evaluation task of a salience search: thin, the work is
:func:`server.salience.worker.evaluate_one`."""

from __future__ import annotations

from celery import shared_task

from .worker import EVALUATE_TASK, evaluate_one

__all__ = ["EVALUATE_TASK", "evaluate_task"]


@shared_task(bind=True, name=EVALUATE_TASK, acks_late=True, reject_on_worker_lost=True,
             ignore_result=True)
def evaluate_task(self, eval_id):
    """Render and score one painting of a generation."""
    return evaluate_one(eval_id, hostname=self.request.hostname)
