"""A painting job on a worker: claim, paint, store, stop; independent of Celery.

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
from sqlalchemy import update
from sqlalchemy.exc import IntegrityError

from ..db import get_db, new_id
from ..images.service import image_pixels
from ..models import Image, Job, utcnow
from ..regions.service import stored_region_map
from ..salience.worker import SALIENCE, paint_salience
from .painted import MAP_FIELDS, base_map
from .results import encode_painting, store_results
from .scheduling import fair_choice
from .stored import LAYERED, stored_painting

__all__ = ["run_job", "Outcome", "ProgressReporter", "Heartbeat"]

log = logging.getLogger(__name__)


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
        from ..db import database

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
    """Decode the job's image and run its painter; returns the Painting.

    The layered painter paints through :func:`painter.studio.paint_designed`
    (region styles, designed field); every other painter through the
    registry, on the photo reduced to ``max_size``, with the designed field
    (:func:`painter.studio.designed_field`) when it takes one and the painted
    maps it takes (``weights``, ``density``) rasterised at that size.
    """
    from painter.imageio import resize_to_max
    from painter.painters.registry import get_painter, paint_with
    from painter.regions import paint_weight_map
    from painter.studio import IMAGE_WEIGHT, designed_field, paint_designed
    from painter.style import Style

    db = get_db()
    image = db.get(Image, job.image_id)
    stored = stored_painting(job)
    spec = get_painter(stored.painter)
    if spec.name == SALIENCE:
        painting = paint_salience(job, image, reporter, hostname=job.worker)
        if painting is not None:
            return painting
    reporter(0.0, "loading")
    pixels = image_pixels(image)
    if spec.name == LAYERED:
        return paint_designed(pixels, Style.from_dict(stored.params), seed=job.seed,
                              max_size=job.max_size, ordering=job.ordering,
                              lighting=job.lighting, progress=reporter,
                              **_design_inputs(db, job.design, image))
    options = {"ordering": job.ordering, "lighting": job.lighting}
    pixels = resize_to_max(pixels, job.max_size)
    if "field" in spec.options and job.design:
        reporter(0.02, "field design")
        field = designed_field(pixels, (image.height, image.width),
                               elements=job.design.get("elements") or [],
                               zero_field_regions=job.design.get("zero_field_regions") or [],
                               image_weight=job.design.get("image_weight", IMAGE_WEIGHT))
        if field is not None:
            options["field"] = field
    for name in MAP_FIELDS:
        painted = (job.design or {}).get(name)
        if name in spec.options and painted:
            options[name] = paint_weight_map(pixels.shape[:2], painted["strokes"],
                                             base=base_map(db, painted, pixels.shape[:2]),
                                             source_shape=(image.height, image.width))
    return paint_with(spec, pixels, stored.params, seed=job.seed, progress=reporter,
                      **{k: v for k, v in options.items() if k in spec.options})


def _design_inputs(db, design, image):
    """The stored region styles and field design of a job, as
    :func:`painter.studio.paint_designed` takes them (at the image's size)."""
    from painter.studio import IMAGE_WEIGHT
    from painter.style import Style

    if not design:
        return {}
    regions = region_styles = None
    if design.get("labels_blob_id"):
        regions = stored_region_map(db, design["labels_blob_id"], (image.height, image.width))
        if design.get("regions"):
            region_styles = {int(k): Style.from_dict(v["style"])
                             for k, v in design["regions"]["styles"].items()}
    return {"regions": regions, "region_styles": region_styles,
            "feather": (design.get("regions") or {}).get("feather", 0),
            "image_weight": design.get("image_weight", IMAGE_WEIGHT),
            "elements": design.get("elements") or [],
            "zero_field_regions": design.get("zero_field_regions") or []}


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
                                    stroke_count=painting.stroke_count, width=width,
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
    """Run one delivery of a job to its end: the fairest queued job
    (:func:`.scheduling.fair_choice`), which is ``job_id`` unless another owner's
    turn comes first.

    Returns
    -------
    str
        One of the :class:`Outcome` values.
    """
    from celery.exceptions import SoftTimeLimitExceeded

    from painter.errors import PainterError, PaintingCancelled

    # The message is a token for the fairest queued job (.scheduling).
    for candidate in fair_choice(job_id):
        claim, job = _claim(candidate, hostname)
        if claim is not None or candidate == job_id:
            break
    if claim is None:
        return job
    job_id = job.id
    reporter = ProgressReporter(job_id, claim, interval=_config("PROGRESS_INTERVAL"),
                                soft_limit=_config("JOB_SOFT_TIME_LIMIT"))
    heartbeat = Heartbeat(current_app._get_current_object(), job_id, claim,
                          interval=max(0.1, _config("JOB_STALE_AFTER") / 4))
    try:
        started = time.perf_counter()
        with heartbeat:
            painting = _paint(job, reporter)
        painted = time.perf_counter()
        count = 0 if painting.strokes is None else len(painting.strokes)
        if count > _config("MAX_STROKES"):
            _finish_failed(job_id, claim, "too_many_strokes",
                           f"The painting has {count:,} strokes, more than the limit of "
                           f"{_config('MAX_STROKES'):,}; paint it smaller or coarser.")
            return Outcome.FAILED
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
