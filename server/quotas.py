"""Per-owner limits: active jobs, active candidate renders and storage.

One owner must not be able to fill the queue or the disk for everyone else.
Each check answers 429 with ``Retry-After`` and a JSON error when the owner is
at its limit:

``too_many_jobs``
    ``MAX_ACTIVE_JOBS`` painting jobs queued or running;
``too_many_renders``
    ``MAX_ACTIVE_RENDERS`` evolution candidates queued or running (a new
    generation is 9);
``storage_quota``
    ``MAX_STORAGE_BYTES`` of images, results, segmentations and previews
    (:func:`server.storage.storage_used`); deleting resources frees it.

The checks read, then the request writes: two requests racing at the limit
may both pass, so a limit may be exceeded by the requests in flight at once,
never by a flood of sequential ones.
"""

from __future__ import annotations

from flask import current_app
from sqlalchemy import func, select

from .db import get_db
from .errors import ApiError
from .models import ACTIVE_STATUSES, Evolution, EvolutionCandidate, Job
from .storage import storage_used

__all__ = ["check_job_quota", "check_render_quota", "check_storage_quota"]


def _too_many(code, message, retry_after):
    return ApiError(429, code, message, headers={"Retry-After": str(int(retry_after))})


def check_job_quota(owner_id):
    """429 ``too_many_jobs`` if ``owner_id`` has ``MAX_ACTIVE_JOBS`` jobs queued or running."""
    limit = current_app.config["MAX_ACTIVE_JOBS"]
    active = get_db().scalar(select(func.count()).select_from(Job).where(
        Job.owner_id == owner_id, Job.status.in_(ACTIVE_STATUSES)))
    if active >= limit:
        raise _too_many("too_many_jobs",
                        f"You have {active} paintings queued or running, the limit is "
                        f"{limit}; wait for one to finish (or cancel one) and try again.",
                        current_app.config["QUOTA_RETRY_AFTER"])


def check_render_quota(owner_id, adding):
    """429 ``too_many_renders`` if ``adding`` more candidate renders would pass
    ``MAX_ACTIVE_RENDERS`` queued or running."""
    limit = current_app.config["MAX_ACTIVE_RENDERS"]
    active = get_db().scalar(
        select(func.count()).select_from(EvolutionCandidate)
        .join(Evolution, Evolution.id == EvolutionCandidate.evolution_id)
        .where(Evolution.owner_id == owner_id, EvolutionCandidate.status.in_(ACTIVE_STATUSES)))
    if active + adding > limit:
        raise _too_many("too_many_renders",
                        f"You have {active} candidate previews rendering, the limit is "
                        f"{limit}; wait for them and try again.",
                        current_app.config["QUOTA_RETRY_AFTER"])


def check_storage_quota(owner_id, adding=0):
    """429 ``storage_quota`` if the owner's blobs plus ``adding`` bytes pass
    ``MAX_STORAGE_BYTES``."""
    limit = current_app.config["MAX_STORAGE_BYTES"]
    used = storage_used(get_db(), owner_id)
    if used + adding > limit:
        raise _too_many("storage_quota",
                        f"Your images and paintings use {used:,} bytes; with this one they "
                        f"would pass the limit of {limit:,} bytes. Delete some (DELETE "
                        "/api/v1/images/{id} removes an image with all made of it) and try "
                        "again.", current_app.config["STORAGE_RETRY_AFTER"])
