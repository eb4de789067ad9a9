"""The candidate render task: thin, its delivery is a token of the fair scheduler
(:func:`server.scheduling.run_token`, which renders with
:func:`server.evolutions.render.render_candidate`'s parts)."""

from __future__ import annotations

from celery import shared_task

from ..scheduling import RENDER, run_token

__all__ = ["EVOLVE_TASK", "evolve_candidate_task"]

EVOLVE_TASK = "painterly.evolve_candidate"


@shared_task(bind=True, name=EVOLVE_TASK, acks_late=True, reject_on_worker_lost=True,
             ignore_result=True)
def evolve_candidate_task(self, candidate_id):
    """Run the fairest queued work, this candidate's render when its owner's turn came."""
    return run_token(RENDER, candidate_id, hostname=self.request.hostname)[2]
