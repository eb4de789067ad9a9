"""The candidate render task: thin, the work is
:func:`server.evolutions.render.render_candidate`."""

from __future__ import annotations

from celery import shared_task

from .render import render_candidate

__all__ = ["EVOLVE_TASK", "evolve_candidate_task"]

EVOLVE_TASK = "painterly.evolve_candidate"


@shared_task(name=EVOLVE_TASK, acks_late=True, reject_on_worker_lost=True, ignore_result=True)
def evolve_candidate_task(candidate_id):
    """Render one candidate."""
    return render_candidate(candidate_id)
