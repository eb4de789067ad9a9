"""Large exports (SVG, stroke JSON) built once, by a worker, written as they are built.

A painting's SVG and stroke JSON are derived from its stored stroke set
(:mod:`.results`).  For a small painting that happens on its first download;
for one of more than ``EXPORT_INLINE_STROKES`` strokes it would hold a
request thread for minutes and gigabytes, and every concurrent first download
would build it again.  So its download answers 202 ``{"status": "building",
"progress": ...}`` with ``Retry-After`` at once, and one export task
(deduplicated by a marker row, republished when older than
``JOB_TIME_LIMIT``) builds it in a worker.

The builder writes the engine's pieces (:func:`painter.render.svg.iter_svg`,
:meth:`StrokeSet.iter_json`, ``EXPORT_CHUNK`` strokes each) to a file of the
blob folder as they come, hashing as it goes, so its memory is the stroke
set's arrays plus one piece, whatever the size of the text (measured by
``bench/bench_exports.py``: the 432 MB SVG of 1M strokes peaks 130 MiB above
the process's footprint, against 3.9 GiB when built whole).  After each
piece the marker row's ``size`` counts the strokes written: the 202 body's
``progress`` (0..1) is that over the painting's stroke count.  The file is
then a file-backed blob (or, when no larger than ``BLOB_INLINE_MAX``, read
back into a row) and later downloads stream it.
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
from .results import RESULT_KINDS, result_blob_id, stored_strokeset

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
    started, written = db.execute(select(Blob.created_at, Blob.size)
                                  .where(Blob.cache_key == key)).first() or (None, 0)
    total = job.stroke_count or 0
    return {"status": "building", "kind": kind, "painting_id": job.id,
            "stroke_count": job.stroke_count,
            "strokes_written": int(written or 0),
            "progress": round(min(1.0, (written or 0) / total), 4) if total else 0.0,
            "started_at": None if started is None else started.isoformat().replace(
                "+00:00", "Z"),
            "retry_after": int(current_app.config["EXPORT_RETRY_AFTER"])}


def _pieces(strokes, background, kind, chunk):
    from painter.render.svg import iter_svg

    if kind == "svg":
        return iter_svg(strokes, background=background, chunk=chunk)
    return strokes.iter_json(chunk=chunk)


def _write(db, job_id, kind, strokes, background):
    """Write the export to a temporary file of the blob folder, piece by piece, and
    count the strokes written in the marker row; returns ``(path, sha256, size)``."""
    chunk = int(current_app.config["EXPORT_CHUNK"])
    folder = blob_folder()
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".export-")
    digest, size, key = hashlib.sha256(), 0, _marker(job_id, kind)
    try:
        with os.fdopen(fd, "wb") as fh:
            for index, piece in enumerate(_pieces(strokes, background, kind, chunk)):
                data = piece.encode("utf-8")
                fh.write(data)
                digest.update(data)
                size += len(data)
                if index >= 1:               # piece 0 is the head, then one piece a chunk
                    done = min(len(strokes), index * chunk)
                    db.execute(update(Blob).where(Blob.cache_key == key).values(size=done))
                    db.commit()
    except BaseException:
        os.unlink(tmp)
        raise
    return tmp, digest.hexdigest(), size


def _write_bytes(data):
    """Write ``data`` to a temporary file of the blob folder; ``(path, sha256, size)``."""
    folder = blob_folder()
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".export-")
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    return tmp, hashlib.sha256(data).hexdigest(), len(data)


def _store(db, kind, tmp, sha256, size):
    """The blob of a written export: its file moved into the blob folder, or its
    bytes in the row when small."""
    media_type = RESULT_KINDS[kind][0]
    if size <= current_app.config["BLOB_INLINE_MAX"]:
        with open(tmp, "rb") as fh:
            data = fh.read()
        os.unlink(tmp)
        return store_blob(db, data, kind=f"result.{kind}", media_type=media_type), None
    blob = store_blob_file(db, tmp, kind=f"result.{kind}", media_type=media_type,
                           sha256=sha256, size=size)
    return blob, blob.path


def build_export(job_id, kind):
    """The export task's body: build and store ``kind`` of a done job, once.

    Returns ``"done"``, or ``"skipped"`` when it was stored already or the job
    (or its stroke set) is gone.
    """
    db = get_db()
    try:
        if result_blob_id(db, job_id, kind) is not None or (
                kind not in EXPORT_KINDS and kind not in WORKER_KINDS):
            return "skipped"
        if kind in WORKER_KINDS:
            # A re-render (print size, time-lapse): made whole, then stored alike.
            data = render_bytes(db, job_id, kind)
            if data is None:
                return "skipped"
            tmp, sha256, size = _write_bytes(data)
            del data
        else:
            source = stored_strokeset(db, job_id)
            if source is None:
                return "skipped"
            strokes, background = source
            tmp, sha256, size = _write(db, job_id, kind, strokes, background)
            del strokes, background, source
        blob, path = _store(db, kind, tmp, sha256, size)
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
