"""Painting jobs on the web side: create, hand to the workers, cancel, delete.

The jobs table is the source of truth; the broker only carries job ids (see
:mod:`server.paintings.worker` for a job's life on a worker).
"""

from __future__ import annotations

import logging

from flask import current_app
from sqlalchemy import delete, select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db, new_id, remove_blob_files
from ..http import queue_unavailable
from ..models import ACTIVE_STATUSES, Blob, Job, Result, utcnow
from ..quotas import check_job_quota, check_storage_quota
from .stored import columns
from .tasks import PAINT_TASK

__all__ = ["create_job", "enqueue", "submit", "fail_unqueued", "cancel_job", "delete_job"]

log = logging.getLogger(__name__)


def create_job(owner_id, image_id, *, painter, params, preset, seed, max_size, ordering,
               lighting, design=None, job_id=None):
    """Insert a queued job (committed) and return it; call :func:`submit` next.

    429 (:mod:`server.quotas`) when the owner has its limit of active jobs or
    of storage.

    Parameters
    ----------
    owner_id, image_id : str
    painter : str
        A registered painter's name.
    params : dict
        Its full parameters (validated).
    preset : str or None
        The preset they started from.
    seed, max_size : int
    ordering : str
    lighting : bool
        Stored for every painter; the worker passes them to those that take them.
    design : dict, optional
        The checked region styles (layered painter) and field design (any
        painter taking ``field``) of the painting
        (:func:`server.paintings.design.painting_design`).
    job_id : str, optional
        The new job's id (default: a fresh one), for a caller that claimed it first.
    """
    check_job_quota(owner_id)
    check_storage_quota(owner_id)
    db = get_db()
    now = utcnow()
    job = Job(id=job_id or new_id(), owner_id=owner_id, image_id=image_id, status="queued",
              progress=0.0, created_at=now, queued_at=now, seed=seed, max_size=max_size,
              ordering=ordering, lighting=lighting, design=design,
              **columns(painter, params, preset))
    db.add(job)
    db.commit()
    return job


def enqueue(job_id):
    """Publish the job id on the broker.

    Raises
    ------
    Exception
        Whatever the broker connection raises; the caller decides.
    """
    celery_app().send_task(PAINT_TASK, args=[job_id], queue=current_app.config["QUEUE_NAME"],
                           retry=True, retry_policy=PUBLISH_RETRY)


def submit(job):
    """Hand a new job to the workers.

    A broker that cannot take the job fails it at once, so no job waits
    forever in ``queued``.

    Raises
    ------
    ApiError
        503 when the broker is unavailable.
    """
    try:
        enqueue(job.id)
    except Exception as exc:
        log.error("could not publish job %s: %s", job.id, exc)
        fail_unqueued(job.id, "The job could not be handed to a worker: the broker is "
                              "unavailable.")
        raise queue_unavailable() from None


def fail_unqueued(job_id, message):
    """Mark a job that could not be published as failed."""
    db = get_db()
    db.execute(update(Job).where(Job.id == job_id, Job.status == "queued")
               .values(status="failed", error_code="broker_unavailable",
                       error_message=message, finished_at=utcnow()))
    db.commit()


def cancel_job(job_id):
    """Cancel a queued or running job; returns True if it was active."""
    db = get_db()
    result = db.execute(update(Job).where(Job.id == job_id, Job.status.in_(ACTIVE_STATUSES))
                        .values(status="cancelled", stage="cancelled", claim=None,
                                finished_at=utcnow()))
    db.commit()
    return result.rowcount == 1


def delete_job(job_id):
    """Delete a finished job and its result blobs (committed)."""
    db = get_db()
    blob_ids = db.scalars(select(Result.blob_id).where(Result.job_id == job_id)).all()
    paths = db.scalars(select(Blob.path).where(Blob.id.in_(blob_ids),
                                               Blob.path.is_not(None))).all()
    db.execute(delete(Result).where(Result.job_id == job_id))
    if blob_ids:
        db.execute(delete(Blob).where(Blob.id.in_(blob_ids)))
    db.execute(delete(Job).where(Job.id == job_id))
    db.commit()
    remove_blob_files(paths)
