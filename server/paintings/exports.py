"""Large exports (SVG, stroke JSON) built once, by a worker, and stored as files.

A painting's SVG and stroke JSON are derived from its stored stroke set
(:mod:`.results`).  For a small painting that happens on its first download;
for one of more than ``EXPORT_INLINE_STROKES`` strokes it would hold a
request thread for minutes and gigabytes, and every concurrent first download
would build it again.  So its download answers 202 ``{"status": "building"}``
with ``Retry-After`` at once, and one export task (deduplicated by a marker
row, republished when older than ``JOB_TIME_LIMIT``) builds it in a worker;
the file is stored once (in the blob folder, outside the database row, when
larger than ``BLOB_INLINE_MAX``) and later downloads stream it.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import logging
import os
import tempfile

from flask import current_app
from sqlalchemy import delete, select, update
from sqlalchemy.exc import IntegrityError

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import blob_folder, get_db, new_id, store_blob, store_blob_file
from ..models import Blob, Result, utcnow
from .kinds import WORKER_KINDS
from .renders import render_bytes
from .results import RESULT_KINDS, derived_bytes, result_blob_id

__all__ = ["EXPORT_TASK", "EXPORT_KINDS", "built_by_worker", "request_export", "build_export"]

log = logging.getLogger(__name__)

EXPORT_TASK = "painterly.export"
#: The kinds derived from the stroke set.
EXPORT_KINDS = ("svg", "strokes")


def _marker(job_id, kind):
    return f"export:{job_id}:{kind}"


def built_by_worker(job, kind):
    """Whether ``kind`` of ``job`` is built by an export task (else on first download):
    a large SVG or stroke JSON, and every re-render (:data:`.renders.WORKER_KINDS`)."""
    return kind in WORKER_KINDS or (kind in EXPORT_KINDS and (job.stroke_count or 0) >
                                    current_app.config["EXPORT_INLINE_STROKES"])


def _publish(job_id, kind):
    celery_app().send_task(EXPORT_TASK, args=[job_id, kind],
                           queue=current_app.config["QUEUE_NAME"], retry=True,
                           retry_policy=PUBLISH_RETRY)


def request_export(job, kind):
    """Make sure one export task builds ``kind`` of ``job``; returns the 202 body.

    The first request inserts the marker row and publishes the task; later
    ones find the marker and publish nothing, unless it is older than
    ``JOB_TIME_LIMIT`` (its worker died), when it is renewed and republished.
    """
    db = get_db()
    key, now = _marker(job.id, kind), utcnow()
    db.add(Blob(id=new_id(), kind="export.pending", media_type=RESULT_KINDS[kind][0], size=0,
                sha256="", cache_key=key, data=b"", created_at=now))
    try:
        db.commit()
        publish = True
    except IntegrityError:
        db.rollback()
        stale = now - dt.timedelta(seconds=current_app.config["JOB_TIME_LIMIT"])
        renewed = db.execute(update(Blob).where(Blob.cache_key == key, Blob.created_at < stale)
                             .values(created_at=now))
        db.commit()
        publish = renewed.rowcount == 1
    if publish:
        try:
            _publish(job.id, kind)
        except Exception as exc:
            log.error("export %s of %s could not be published: %s", kind, job.id, exc)
            db.execute(delete(Blob).where(Blob.cache_key == key))
            db.commit()
            raise
    started = db.scalar(select(Blob.created_at).where(Blob.cache_key == key))
    return {"status": "building", "kind": kind, "painting_id": job.id,
            "stroke_count": job.stroke_count,
            "started_at": None if started is None else started.isoformat().replace(
                "+00:00", "Z"),
            "retry_after": int(current_app.config["EXPORT_RETRY_AFTER"])}


def _store(db, job_id, kind, data):
    media_type = RESULT_KINDS[kind][0]
    if len(data) <= current_app.config["BLOB_INLINE_MAX"]:
        return store_blob(db, data, kind=f"result.{kind}", media_type=media_type), None
    folder = blob_folder()
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".export-")
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    blob = store_blob_file(db, tmp, kind=f"result.{kind}", media_type=media_type,
                           sha256=hashlib.sha256(data).hexdigest(), size=len(data))
    return blob, blob.path


def build_export(job_id, kind):
    """The export task's body: build and store ``kind`` of a done job, once.

    Returns ``"done"``, or ``"skipped"`` when it was stored already or the job
    (or its stroke set) is gone.
    """
    db = get_db()
    try:
        if result_blob_id(db, job_id, kind) is not None:
            return "skipped"
        data = (render_bytes(db, job_id, kind) if kind in WORKER_KINDS
                else derived_bytes(db, job_id, kind))
        if data is None:
            return "skipped"
        blob, path = _store(db, job_id, kind, data)
        del data
        try:
            db.flush()
            db.add(Result(job_id=job_id, kind=kind, blob_id=blob.id))
            db.commit()
        except IntegrityError:            # stored meanwhile (or the job was deleted)
            db.rollback()
            if path:
                os.unlink(os.path.join(blob_folder(), path))
            return "skipped"
        return "done"
    finally:
        db.execute(delete(Blob).where(Blob.cache_key == _marker(job_id, kind)))
        db.commit()
