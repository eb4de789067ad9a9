"""Painting jobs: the life of a row in ``jobs``, independent of Celery.

The jobs table is the source of truth; the broker only carries job ids.  An
attempt to run a job first *claims* it with a conditional update that stamps
a fresh ``claim`` id, and every later write of that attempt (progress, result,
failure) is conditional on that claim and on ``status = 'running'``.  So:

* a job delivered twice runs once: the second delivery finds it no longer
  queued (and a duplicate result write would find the claim gone);
* cancelling is one update of the row; the running attempt notices at its next
  progress write (at most ~10 per second) and stops the engine;
* an attempt beats (``heartbeat_at``) at every progress write and from a
  heartbeat thread; a job whose worker died (no beat for ``JOB_STALE_AFTER``
  seconds) is taken over by a redelivered message or by the watchdog, at most
  ``JOB_MAX_ATTEMPTS`` times, then failed; a job running past
  ``JOB_TIME_LIMIT`` is failed.

Functions here run inside a Flask application context (the Celery task and
the watchdog provide one) and can be tested as plain functions.
"""

from __future__ import annotations

import datetime as dt
import logging
import threading
import time

from flask import current_app
from sqlalchemy import delete, select, update
from sqlalchemy.exc import IntegrityError

from .db import get_db, new_id, read_blob
from .models import ACTIVE_STATUSES, Blob, Image, Job, Result, utcnow
from .results import encode_painting, store_results

__all__ = ["PAINT_TASK", "create_job", "enqueue", "cancel_job", "delete_job",
           "run_job", "check_jobs", "requeue_after_restart", "Outcome"]

log = logging.getLogger(__name__)

PAINT_TASK = "painterly.paint"

class Outcome:
    """What :func:`run_job` did with a delivery."""

    DONE = "done"          # painted and stored
    FAILED = "failed"      # the job is now failed
    STOPPED = "stopped"    # cancelled, or the claim was lost mid-way
    SKIPPED = "skipped"    # nothing to do (finished, cancelled or missing)
    BUSY = "busy"          # another live attempt holds it: try again later


class _Stop(Exception):
    """Raised from the progress callback to stop the engine."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


def _config(name):
    return current_app.config[name]


# --------------------------------------------------------------- web side
def create_job(owner_id, image_id, *, preset, style, seed, max_size, ordering, lighting,
               design=None):
    """Insert a queued job (committed) and return it; call :func:`enqueue` next.

    ``design``: the checked region styles and field design
    (:func:`server.regions_api.painting_design`), or None.
    """
    db = get_db()
    now = utcnow()
    job = Job(id=new_id(), owner_id=owner_id, image_id=image_id, status="queued",
              progress=0.0, created_at=now, queued_at=now, preset=preset, style=style,
              seed=seed, max_size=max_size, ordering=ordering, lighting=lighting,
              design=design)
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
    celery = current_app.extensions["celery"]
    celery.send_task(PAINT_TASK, args=[job_id], queue=_config("QUEUE_NAME"),
                     retry=True, retry_policy={"max_retries": 2, "interval_start": 0.1,
                                               "interval_step": 0.2, "interval_max": 0.5})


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
    db.execute(delete(Result).where(Result.job_id == job_id))
    if blob_ids:
        db.execute(delete(Blob).where(Blob.id.in_(blob_ids)))
    db.execute(delete(Job).where(Job.id == job_id))
    db.commit()


# ------------------------------------------------------------ worker side
def _claim(job_id, hostname):
    """Claim a job for this attempt; returns ``(claim, job)`` or ``(None, outcome)``."""
    db = get_db()
    claim = new_id()
    now = utcnow()
    values = dict(status="running", claim=claim, attempts=Job.attempts + 1, started_at=now,
                  heartbeat_at=now, progress=0.0, stage="starting", worker=hostname,
                  error_code=None, error_message=None)
    result = db.execute(update(Job).where(Job.id == job_id, Job.status == "queued")
                        .values(**values))
    db.commit()
    if result.rowcount != 1:
        job = db.get(Job, job_id)
        if job is None or job.status != "running":
            return None, Outcome.SKIPPED
        stale = now - dt.timedelta(seconds=_config("JOB_STALE_AFTER"))
        if job.heartbeat_at is not None and job.heartbeat_at >= stale:
            return None, Outcome.BUSY
        # The attempt holding it stopped beating: its worker died.  Take over.
        result = db.execute(update(Job).where(Job.id == job_id, Job.status == "running",
                                              Job.claim == job.claim).values(**values))
        db.commit()
        if result.rowcount != 1:
            return None, Outcome.BUSY
        log.warning("job %s: took over from a lost attempt on %s", job_id, job.worker)
    job = db.get(Job, job_id, populate_existing=True)
    if job.attempts > _config("JOB_MAX_ATTEMPTS"):
        _finish_failed(job_id, claim, "too_many_attempts",
                       f"The painting was attempted {job.attempts - 1} times without "
                       "finishing (its worker stopped each time).")
        return None, Outcome.FAILED
    return claim, job


def _finish_failed(job_id, claim, code, message):
    db = get_db()
    db.execute(update(Job).where(Job.id == job_id, Job.claim == claim,
                                 Job.status == "running")
               .values(status="failed", error_code=code, error_message=message,
                       finished_at=utcnow(), claim=None))
    db.commit()


class ProgressReporter:
    """The engine's progress callback for one attempt.

    Writes progress, stage and heartbeat at most once per ``interval``
    seconds, in one conditional update that also tells whether the attempt
    still owns the job; raises :class:`_Stop` when it does not (cancelled or
    taken over) or when the soft time limit has passed.
    """

    def __init__(self, job_id, claim, *, interval, soft_limit):
        self.job_id = job_id
        self.claim = claim
        self.interval = interval
        self.deadline = time.monotonic() + soft_limit
        self.last_write = float("-inf")
        self.fraction = 0.0
        self.stage = None
        self.writes = 0

    def __call__(self, fraction, stage):
        now = time.monotonic()
        if now > self.deadline:
            raise _Stop("timeout")
        self.fraction = max(self.fraction, min(max(float(fraction), 0.0), 1.0))
        self.stage = str(stage)[:64]
        if now - self.last_write < self.interval:
            return
        self.last_write = now
        self.writes += 1
        db = get_db()
        result = db.execute(update(Job).where(Job.id == self.job_id, Job.claim == self.claim,
                                              Job.status == "running")
                            .values(progress=self.fraction, stage=self.stage,
                                    heartbeat_at=utcnow()))
        db.commit()
        if result.rowcount != 1:
            raise _Stop("stopped")


class Heartbeat:
    """Beat for an attempt from a thread of its own while the engine works.

    The progress callback beats too, but only between engine stages; this
    thread keeps a long stage (a large render) from looking like a dead
    worker.  It uses its own database session.
    """

    def __init__(self, app, job_id, claim, *, interval):
        from .db import database

        self.database = database(app)
        self.job_id = job_id
        self.claim = claim
        self.interval = interval
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"heartbeat-{job_id[:8]}",
                                        daemon=True)

    def _run(self):
        while not self._stop.wait(self.interval):
            try:
                with self.database.session() as session:
                    result = session.execute(
                        update(Job).where(Job.id == self.job_id, Job.claim == self.claim,
                                          Job.status == "running")
                        .values(heartbeat_at=utcnow()))
                    session.commit()
                if result.rowcount != 1:
                    return          # cancelled or taken over: the reporter stops the engine
            except Exception as exc:
                log.warning("job %s: heartbeat failed: %s", self.job_id, exc)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc_info):
        self._stop.set()
        self._thread.join(self.interval + 5)


def _paint(job, reporter):
    """Decode the job's image and run the engine; returns the Painting."""
    from painter.imageio import load_image, resize_to_max
    from painter.painting import paint
    from painter.style import Style

    db = get_db()
    image = db.get(Image, job.image_id)
    data, _, _ = read_blob(db, image.blob_id)
    reporter(0.0, "loading")
    pixels = resize_to_max(load_image(data, max_pixels=_config("MAX_IMAGE_PIXELS")),
                           job.max_size)
    if job.segmentation is not None:      # finished from an evolution (issue 6)
        from painter.segpaint import SegmentationParams, paint_segmented, prepare

        reporter(0.05, "segmentation")
        return paint_segmented(prepare(pixels, max_size=job.max_size),
                               SegmentationParams.from_dict(job.segmentation), seed=job.seed,
                               ordering=job.ordering, lighting=job.lighting, progress=reporter)
    style = Style.from_dict(job.style)
    if job.design:
        return _paint_designed(job, image, pixels, style, reporter)
    return paint(pixels, style, seed=job.seed, ordering=job.ordering,
                 lighting=job.lighting, progress=reporter)


def _paint_designed(job, image, pixels, style, reporter):
    """Paint with region styles and/or a designed field (issues 4 and 5).

    The segmentation's labels (full image size) are resized nearest to the
    painting; regions with a style are the heat sources of
    :func:`painter.propagation.propagate_styles` (a region too small to
    survive the resize is left out); elements are scaled to the painting
    size and composed into the field by :func:`painter.design.design_field`.
    """
    import numpy as np
    from painter.design import DesignElement, design_field
    from painter.painting import paint
    from painter.propagation import StyleMap, propagate_styles
    from painter.regions import RegionMap
    from painter.style import Style

    from .regions_api import resize_labels

    design = job.design
    shape = pixels.shape[:2]
    labels = None
    style_map = style
    regions = design.get("regions")
    if design.get("labels_blob_id"):
        data, _, _ = read_blob(get_db(), design["labels_blob_id"])
        full = RegionMap.from_label_png(data, shape=(image.height, image.width)).labels
        labels = resize_labels(full, shape)
    if regions and labels is not None:
        styles = {int(k): Style.from_dict(v["style"]) for k, v in regions["styles"].items()}
        present = set(np.unique(labels).tolist())
        kept = {rid: s for rid, s in styles.items() if rid in present}
        style_map = (propagate_styles(labels, kept) if kept
                     else StyleMap.uniform(next(iter(styles.values())), shape))
    field = None
    elements = design.get("elements") or []
    zero = design.get("zero_field_regions") or []
    if elements or zero:
        reporter(0.02, "field design")
        factor = shape[1] / image.width
        scaled = [DesignElement.from_dict(e).scaled(factor) for e in elements]
        if labels is not None:
            top = int(labels.max())
            zero = [rid for rid in zero if rid <= top]
        field = design_field(pixels, elements=scaled, regions=labels, zero_field_regions=zero)
    return paint(pixels, style_map, seed=job.seed, ordering=job.ordering,
                 lighting=job.lighting, progress=reporter, regions=labels, field=field)


def _store_result(job_id, claim, painting, outputs, timings):
    """Store the results and mark the job done, once (idempotent).

    Returns False, storing nothing, when this attempt no longer owns the job
    or the job's results exist already.
    """
    height, width = painting.canvas.shape[:2]
    db = get_db()
    try:
        result = db.execute(update(Job).where(Job.id == job_id, Job.claim == claim,
                                              Job.status == "running")
                            .values(status="done", progress=1.0, stage="done",
                                    finished_at=utcnow(), timings=timings,
                                    stroke_count=len(painting.strokes), width=width,
                                    height=height, claim=None))
        if result.rowcount != 1:
            db.rollback()
            return False
        store_results(db, job_id, outputs)
        db.commit()
    except IntegrityError:
        # Results of this job exist already: a second delivery raced this one.
        db.rollback()
        return False
    return True


def run_job(job_id, *, hostname=None):
    """Run one delivery of a job to its end.

    Returns
    -------
    str
        One of the :class:`Outcome` values.
    """
    from celery.exceptions import SoftTimeLimitExceeded
    from painter.errors import PainterError, PaintingCancelled

    claim, job = _claim(job_id, hostname)
    if claim is None:
        return job
    reporter = ProgressReporter(job_id, claim, interval=_config("PROGRESS_INTERVAL"),
                                soft_limit=_config("JOB_SOFT_TIME_LIMIT"))
    heartbeat = Heartbeat(current_app._get_current_object(), job_id, claim,
                          interval=max(0.1, _config("JOB_STALE_AFTER") / 4))
    try:
        started = time.perf_counter()
        with heartbeat:
            painting = _paint(job, reporter)
        painted = time.perf_counter()
        outputs = encode_painting(painting)
        timings = {str(k): round(float(v), 6) for k, v in painting.timings.items()}
        # The server's own share: decoding + engine, then encoding the PNG and
        # the stroke set (SVG and JSON are derived on first download).
        timings["server_paint"] = round(painted - started, 6)
        timings["server_encode"] = round(time.perf_counter() - painted, 6)
        stored = _store_result(job_id, claim, painting, outputs, timings)
        return Outcome.DONE if stored else Outcome.STOPPED
    except (PaintingCancelled, _Stop, SoftTimeLimitExceeded) as exc:
        get_db().rollback()
        reason = _stop_reason(exc)
        if reason == "stopped":         # cancelled, or another attempt took over
            return Outcome.STOPPED
        if reason == "timeout":
            _finish_failed(job_id, claim, "timeout",
                           f"The painting took longer than the limit of "
                           f"{_config('JOB_SOFT_TIME_LIMIT')} s.")
        else:
            log.error("job %s: the progress callback failed: %s", job_id, exc.__cause__)
            _finish_failed(job_id, claim, "internal_error",
                           "The painting failed because of an unexpected error on the server.")
        return Outcome.FAILED
    except (PainterError, ValueError) as exc:
        get_db().rollback()
        _finish_failed(job_id, claim, "painting_failed", str(exc))
        return Outcome.FAILED
    except Exception:
        log.exception("job %s failed unexpectedly", job_id)
        get_db().rollback()
        _finish_failed(job_id, claim, "internal_error",
                       "The painting failed because of an unexpected error on the server.")
        return Outcome.FAILED


def _stop_reason(exc):
    """Why the engine stopped: ``"stopped"``, ``"timeout"`` or ``"error"``.

    The engine wraps whatever the progress callback raised into
    :class:`~painter.errors.PaintingCancelled`; the cause tells.
    """
    from celery.exceptions import SoftTimeLimitExceeded

    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, _Stop):
            return exc.reason
        if isinstance(exc, SoftTimeLimitExceeded):
            return "timeout"
        exc = exc.__cause__ or exc.__context__
    return "error"


# -------------------------------------------------------------- watchdog
def check_jobs(*, now=None):
    """Fail or requeue running jobs stuck past their limits.

    * running longer than ``JOB_TIME_LIMIT`` (plus the stale margin) -> failed
      ``timeout``;
    * no heartbeat for ``JOB_STALE_AFTER`` seconds -> queued again and
      republished, or failed ``worker_lost`` once ``JOB_MAX_ATTEMPTS`` attempts
      were made.

    Every change is conditional on the claim seen, so several watchdogs (one
    per web server and worker) can run at once.

    Returns
    -------
    dict
        ``{"failed": [...ids], "requeued": [...ids]}``.
    """
    db = get_db()
    now = now or utcnow()
    stale_after = dt.timedelta(seconds=_config("JOB_STALE_AFTER"))
    hard_cutoff = now - dt.timedelta(seconds=_config("JOB_TIME_LIMIT")) - stale_after
    stale_cutoff = now - stale_after
    failed, requeued = [], []
    rows = db.execute(select(Job.id, Job.claim, Job.started_at, Job.heartbeat_at, Job.attempts)
                      .where(Job.status == "running")).all()
    for job_id, claim, started_at, heartbeat_at, attempts in rows:
        guard = (Job.id == job_id, Job.status == "running",
                 Job.claim == claim if claim is not None else Job.claim.is_(None))
        if started_at is not None and started_at < hard_cutoff:
            values = dict(status="failed", error_code="timeout", claim=None, finished_at=now,
                          error_message=f"The painting ran longer than the limit of "
                                        f"{_config('JOB_TIME_LIMIT')} s.")
            bucket = failed
        elif heartbeat_at is None or heartbeat_at < stale_cutoff:
            if attempts >= _config("JOB_MAX_ATTEMPTS"):
                values = dict(status="failed", error_code="worker_lost", claim=None,
                              finished_at=now,
                              error_message=f"The worker painting this stopped responding "
                                            f"({attempts} attempts).")
                bucket = failed
            else:
                values = dict(status="queued", claim=None, stage="requeued", queued_at=now)
                bucket = requeued
        else:
            continue
        result = db.execute(update(Job).where(*guard).values(**values))
        db.commit()
        if result.rowcount == 1:
            bucket.append(job_id)
    for job_id in requeued:
        log.warning("job %s: worker lost, requeued", job_id)
        _publish_or_fail(job_id)
    for job_id in failed:
        log.warning("job %s: failed by the watchdog", job_id)
    return {"failed": failed, "requeued": requeued}


def _publish_or_fail(job_id):
    try:
        enqueue(job_id)
    except Exception as exc:
        log.error("job %s: could not be published: %s", job_id, exc)
        fail_unqueued(job_id, "The job could not be handed to a worker: the broker is "
                              "unavailable.")


def requeue_after_restart():
    """Republish every queued job (embedded mode, after a restart).

    The embedded filesystem queue loses a message the moment a worker takes
    it, and a restart may lose messages still in memory; the jobs table is the
    truth, so every queued job is published again (duplicates are harmless:
    a delivery of a job that is no longer queued does nothing).

    Returns
    -------
    list of str
        The ids republished.
    """
    db = get_db()
    ids = db.scalars(select(Job.id).where(Job.status == "queued")
                     .order_by(Job.created_at)).all()
    for job_id in ids:
        _publish_or_fail(job_id)
    return list(ids)
