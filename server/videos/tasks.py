"""The video painting task: thin, the work is :func:`server.videos.worker.run_video_chunk`."""

from __future__ import annotations

from celery import shared_task

from .worker import run_video_chunk

__all__ = ["VIDEO_TASK", "paint_video_task"]

VIDEO_TASK = "painterly.paint_video"


@shared_task(bind=True, name=VIDEO_TASK, acks_late=True, reject_on_worker_lost=True,
             ignore_result=True, max_retries=None)
def paint_video_task(self, job_id, number=0):
    """Paint (or resume) chunk ``number`` of a video painting."""
    from flask import current_app

    outcome = run_video_chunk(job_id, number, hostname=self.request.hostname)
    if outcome == "busy":
        retries = self.request.retries or 0
        if retries < current_app.config["JOB_MAX_ATTEMPTS"]:
            raise self.retry(countdown=current_app.config["JOB_STALE_AFTER"] + 1)
    return outcome
