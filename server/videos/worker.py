"""A video painting on a worker: claim, paint frame by frame, store, assemble.

Like :mod:`server.paintings.worker`, the row is the source of truth and an
attempt claims it with a conditional update (a queued job, or a running one
whose heartbeat is older than ``JOB_STALE_AFTER``: its worker died).  After
every frame the attempt stores the frame's PNG (and stroke JSON on request)
and the living strokes after it, and advances ``frames_done`` with an update
conditional on its claim, which is also its heartbeat and how it notices a
cancellation.  A new attempt therefore resumes after the last stored frame,
from the stored strokes, and paints what an uninterrupted attempt paints.
"""

from __future__ import annotations

import datetime as dt
import io
import logging
import os
import tempfile

import numpy as np
from flask import current_app
from sqlalchemy import and_, delete, or_, select, update

from ..db import get_db, new_id, read_blob, store_blob
from ..models import Blob, Video, VideoFrame, VideoPainting, utcnow
from .clips import load_clip

__all__ = ["run_video_job", "after_frame"]

log = logging.getLogger(__name__)


def after_frame(job_id, index):
    """Called after every stored frame (a seam for fault-injection tests)."""


def _claim(job_id, hostname):
    db = get_db()
    claim = new_id()
    now = utcnow()
    stale = now - dt.timedelta(seconds=current_app.config["JOB_STALE_AFTER"])
    P = VideoPainting
    result = db.execute(
        update(P).where(P.id == job_id, or_(P.status == "queued",
                                            and_(P.status == "running",
                                                 or_(P.heartbeat_at.is_(None),
                                                     P.heartbeat_at < stale))))
        .values(status="running", claim=claim, attempts=P.attempts + 1, heartbeat_at=now,
                started_at=now, stage="starting", worker=hostname, error_code=None,
                error_message=None))
    db.commit()
    if result.rowcount != 1:
        job = db.get(P, job_id)
        if job is None or job.status != "running":
            return None, "skipped"
        return None, "busy"
    return claim, db.get(P, job_id)


def _fail(job_id, claim, code, message):
    db = get_db()
    db.rollback()
    db.execute(update(VideoPainting)
               .where(VideoPainting.id == job_id, VideoPainting.claim == claim,
                      VideoPainting.status == "running")
               .values(status="failed", error_code=code, error_message=message[:2000],
                       finished_at=utcnow(), claim=None))
    db.commit()
    return "failed"


def _flow(video, clip, method):
    """The clip's optical flow at this working size: a cached blob, computed once."""
    from painter.video import Flow, compute_flow

    db = get_db()
    h, w = clip.shape
    key = f"video-flow:{video.id}:{w}x{h}:{method}"
    blob_id = db.scalar(select(Blob.id).where(Blob.cache_key == key))
    if blob_id is not None:
        data, _, _ = read_blob(db, blob_id)
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            return Flow(z["forward"], method=method)
    flow = compute_flow(clip, method=method)
    buf = io.BytesIO()
    np.savez_compressed(buf, forward=flow.forward)
    try:
        store_blob(db, buf.getvalue(), kind="video.flow", media_type="application/x-npz",
                   cache_key=key)
        db.commit()
    except Exception:               # another worker stored it first
        db.rollback()
    return flow


def _advance(job, claim, index, frame, n):
    """Store frame ``index`` and the state after it; False if the claim is gone."""
    from painter.imageio import encode_png

    db = get_db()
    png = store_blob(db, encode_png(frame.canvas), kind="video.frame", media_type="image/png")
    strokes = None
    if job.strokes:
        strokes = store_blob(db, frame.strokes.to_json().encode(), kind="video.strokes",
                             media_type="application/json")
    state = store_blob(db, frame.state.to_bytes(), kind="video.state",
                       media_type="application/x-npz")
    db.flush()
    db.execute(delete(VideoFrame).where(VideoFrame.painting_id == job.id,
                                        VideoFrame.index == index))
    db.add(VideoFrame(painting_id=job.id, index=index, blob_id=png.id,
                      strokes_blob_id=strokes.id if strokes else None))
    old_state = db.scalar(select(VideoPainting.state_blob_id).where(VideoPainting.id == job.id))
    result = db.execute(update(VideoPainting)
                        .where(VideoPainting.id == job.id, VideoPainting.claim == claim,
                               VideoPainting.status == "running")
                        .values(frames_done=index + 1, state_blob_id=state.id,
                                progress=round(0.95 * (index + 1) / n, 4),
                                stage=f"frame {index + 1}/{n}", heartbeat_at=utcnow()))
    if result.rowcount != 1:
        db.rollback()
        return False
    if old_state:
        db.execute(delete(Blob).where(Blob.id == old_state))
    db.commit()
    return True


def _assemble(job, fps):
    """MP4 and PNG-zip bytes of the stored frames, and the MP4's codec."""
    from painter.imageio import load_image, to_uint8
    from painter.video.io import VideoSink, frames_zip

    db = get_db()
    rows = db.execute(select(VideoFrame.blob_id).where(VideoFrame.painting_id == job.id)
                      .order_by(VideoFrame.index)).scalars().all()
    pngs = [read_blob(db, b)[0] for b in rows]
    fd, path = tempfile.mkstemp(suffix=".mp4")
    os.close(fd)
    try:
        with VideoSink(path, fps=fps) as sink:
            for png in pngs:
                sink.write(to_uint8(load_image(png)))
        with open(path, "rb") as fh:
            mp4 = fh.read()
    finally:
        os.unlink(path)
    return mp4, frames_zip(pngs), sink.codec


def run_video_job(job_id, *, hostname=None):
    """Paint (or resume) one video painting.

    Returns
    -------
    str
        ``"done"``, ``"failed"``, ``"stopped"`` (cancelled or claim lost),
        ``"skipped"`` (nothing to do) or ``"busy"`` (a live attempt holds it).
    """
    from painter.errors import PainterError
    from painter.style import Style
    from painter.video import StrokeState, VideoOptions, paint_frames
    from painter.video.keyframes import keyframes_from_json

    claim, job = _claim(job_id, hostname)
    if claim is None:
        return job
    db = get_db()
    if job.attempts > current_app.config["JOB_MAX_ATTEMPTS"]:
        return _fail(job_id, claim, "too_many_attempts",
                     f"The job was attempted {job.attempts - 1} times without finishing.")
    video = db.get(Video, job.video_id)
    if video is None:
        return _fail(job_id, claim, "video_missing", "The video was deleted.")
    try:
        clip = load_clip(video, max_size=job.max_size)
        style = Style.from_dict(job.style)
        options = VideoOptions.from_dict(job.options)
        keyframes = None
        if job.keyframes:
            keyframes = keyframes_from_json(job.keyframes, base=style, shape=clip.shape,
                                            files=False)
        n = len(clip)
        h, w = clip.shape
        db.execute(update(VideoPainting).where(VideoPainting.id == job_id)
                   .values(width=w, height=h, frames=n, stage="optical flow"))
        db.commit()
        flow = _flow(video, clip, options.flow_method) if n > 1 else None
        start, state = job.frames_done, None
        if start and job.state_blob_id:
            state = StrokeState.from_bytes(read_blob(db, job.state_blob_id)[0])
        elif start:
            start = 0
        for frame in paint_frames(clip, style, keyframes=keyframes, flow=flow,
                                  options=options, seed=job.seed, ordering=job.ordering,
                                  lighting=job.lighting, start=start, state=state):
            if not _advance(job, claim, frame.index, frame, n):
                return "stopped"
            after_frame(job_id, frame.index)
        if start < n or job.mp4_blob_id is None:
            mp4, zipped, codec = _assemble(job, clip.fps)
            mp4_blob = store_blob(db, mp4, kind="video.mp4", media_type="video/mp4")
            zip_blob = store_blob(db, zipped, kind="video.zip", media_type="application/zip")
            db.flush()
            result = db.execute(update(VideoPainting)
                                .where(VideoPainting.id == job_id,
                                       VideoPainting.claim == claim,
                                       VideoPainting.status == "running")
                                .values(status="done", progress=1.0, stage="done",
                                        codec=codec, mp4_blob_id=mp4_blob.id,
                                        zip_blob_id=zip_blob.id, finished_at=utcnow(),
                                        claim=None))
            if result.rowcount != 1:
                db.rollback()
                return "stopped"
            db.commit()
        return "done"
    except PainterError as exc:
        return _fail(job_id, claim, "invalid_value", str(exc))
    except Exception as exc:                          # a bug: fail the job, keep the worker
        log.exception("video painting %s failed", job_id)
        return _fail(job_id, claim, "internal_error", f"{type(exc).__name__}: {exc}")
