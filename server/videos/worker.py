"""A chunk of a video painting on a worker: claim, paint frame by frame, store; the
last chunk to finish assembles the painting.

Like :mod:`server.paintings.worker`, rows are the source of truth.  Every chunk
(``video_chunks``) is a task of its own, so the workers of a pool share one
clip.  An attempt claims its chunk with a conditional update (a queued chunk,
or a running one whose heartbeat is older than ``JOB_STALE_AFTER``: its worker
died).  After every frame it stores the frame's PNG (and stroke JSON on
request) and the living strokes after it, advancing the chunk (conditional on
its claim: its heartbeat) and the painting (conditional on it still running:
how it notices a cancellation).  A new attempt therefore resumes after the
chunk's last stored frame, from its stored strokes, and paints what an
uninterrupted attempt paints.  The chunk that finishes last (a guarded update
on ``chunks_done``) cross-fades the overlaps and writes the MP4, the WebM and the zip.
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
from ..models import Blob, Video, VideoChunk, VideoFrame, VideoPainting, utcnow
from .clips import load_clip

__all__ = ["run_video_chunk", "run_video_job", "after_frame"]

log = logging.getLogger(__name__)


def after_frame(job_id, index):
    """Called after every stored frame (a seam for fault-injection tests)."""


def _stale():
    return utcnow() - dt.timedelta(seconds=current_app.config["JOB_STALE_AFTER"])


def _claim(job_id, number, hostname):
    """Claim a chunk; returns ``(claim, chunk)`` or ``(None, outcome)``."""
    db = get_db()
    claim = new_id()
    now = utcnow()
    C, P = VideoChunk, VideoPainting
    job = db.get(P, job_id)
    if job is None or job.status not in ("queued", "running"):
        return None, "skipped"
    result = db.execute(
        update(C).where(C.painting_id == job_id, C.number == number,
                        or_(C.status == "queued",
                            and_(C.status == "running",
                                 or_(C.heartbeat_at.is_(None), C.heartbeat_at < _stale()))))
        .values(status="running", claim=claim, attempts=C.attempts + 1, heartbeat_at=now,
                worker=hostname))
    if result.rowcount != 1:
        db.commit()
        chunk = db.get(C, (job_id, number))
        if chunk is not None and chunk.status == "done":
            _maybe_assemble(job_id)            # its assembler may have died
        if chunk is None or chunk.status != "running":
            return None, "skipped"
        return None, "busy"
    db.execute(update(P).where(P.id == job_id, P.status == "queued")
               .values(status="running", started_at=now, stage="starting"))
    db.execute(update(P).where(P.id == job_id)
               .values(attempts=P.attempts + 1, worker=hostname, heartbeat_at=now))
    db.commit()
    return claim, db.get(C, (job_id, number))


def _fail(job_id, code, message):
    db = get_db()
    db.rollback()
    db.execute(update(VideoPainting)
               .where(VideoPainting.id == job_id, VideoPainting.status.in_(("queued",
                                                                            "running")))
               .values(status="failed", error_code=code, error_message=message[:2000],
                       finished_at=utcnow()))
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


def _advance(job, chunk, claim, frame):
    """Store a frame of the chunk and the state after it; False if it must stop."""
    from painter.imageio import encode_png

    db = get_db()
    index = frame.index
    png = store_blob(db, encode_png(frame.canvas), kind="video.frame", media_type="image/png")
    strokes = None
    if job.strokes:
        strokes = store_blob(db, frame.strokes.to_json().encode(), kind="video.strokes",
                             media_type="application/json")
    state = store_blob(db, frame.state.to_bytes(), kind="video.state",
                       media_type="application/x-npz")
    db.flush()
    db.execute(delete(VideoFrame).where(VideoFrame.painting_id == job.id,
                                        VideoFrame.chunk == chunk.number,
                                        VideoFrame.index == index))
    db.add(VideoFrame(painting_id=job.id, chunk=chunk.number, index=index, blob_id=png.id,
                      strokes_blob_id=strokes.id if strokes else None))
    C, P = VideoChunk, VideoPainting
    old_state = db.scalar(select(C.state_blob_id).where(C.painting_id == job.id,
                                                        C.number == chunk.number))
    now = utcnow()
    mine = db.execute(update(C).where(C.painting_id == job.id, C.number == chunk.number,
                                      C.claim == claim, C.status == "running")
                      .values(frames_done=index + 1 - chunk.start, state_blob_id=state.id,
                              heartbeat_at=now))
    planned = max(1, job.frames_planned or job.frames or 1)
    alive = db.execute(update(P).where(P.id == job.id, P.status == "running")
                       .values(frames_done=P.frames_done + 1,
                               progress=(P.frames_done + 1) * (0.95 / planned),
                               stage=f"frame {index + 1}/{job.frames}", heartbeat_at=now))
    if mine.rowcount != 1 or alive.rowcount != 1:
        db.rollback()
        return False
    if old_state:
        db.execute(delete(Blob).where(Blob.id == old_state))
    db.commit()
    return True


def _mix(earlier, later, weight):
    out = (1 - weight) * earlier.astype(np.float32) + weight * later.astype(np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def _assemble(job, fps):
    """Cross-fade the chunks' overlaps (into the earlier chunk's rows) and return the
    MP4 and the WebM (each as bytes and codec) and the PNG-zip bytes of the frames.

    The WebM (VP8) is what browsers play: the MP4 is H.264 only where the
    wheel's FFmpeg has an H.264 encoder, else MPEG-4 Part 2."""
    from painter.imageio import encode_png, load_image, to_uint8
    from painter.video.io import VideoSink, frames_zip

    db = get_db()
    chunks = db.scalars(select(VideoChunk).where(VideoChunk.painting_id == job.id)
                        .order_by(VideoChunk.number)).all()
    rows = {(r.chunk, r.index): r for r in db.scalars(
        select(VideoFrame).where(VideoFrame.painting_id == job.id))}

    def pixels(row):
        return to_uint8(load_image(read_blob(db, row.blob_id)[0]))

    for c in chunks[1:]:
        for index in range(c.start, c.start + c.blend):
            earlier = rows.get((c.number - 1, index))
            later = rows.get((c.number, index))
            if earlier is None or later is None:
                continue
            # frame j of the overlap: (1 - w) earlier + w later, w = (j + 1) / (blend + 1)
            mixed = _mix(pixels(earlier), pixels(later), (index - c.start + 1) / (c.blend + 1))
            blob = store_blob(db, encode_png(mixed.astype(np.float32) / 255),
                              kind="video.frame", media_type="image/png")
            db.flush()
            old = earlier.blob_id
            earlier.blob_id = blob.id
            db.execute(delete(Blob).where(Blob.id == old))
    db.flush()
    owner = {}
    for (chunk, index), row in sorted(rows.items()):
        owner.setdefault(index, row)
    pngs = [read_blob(db, owner[k].blob_id)[0] for k in sorted(owner)]
    paths = {}
    for suffix in (".mp4", ".webm"):
        fd, paths[suffix] = tempfile.mkstemp(suffix=suffix)
        os.close(fd)
    videos = {}
    try:
        sinks = {suffix: VideoSink(path, fps=fps) for suffix, path in paths.items()}
        try:
            for png in pngs:
                frame = to_uint8(load_image(png))       # decoded once for both files
                for sink in sinks.values():
                    sink.write(frame)
        finally:
            for sink in sinks.values():
                sink.close()
        for suffix, path in paths.items():
            with open(path, "rb") as fh:
                videos[suffix] = (fh.read(), sinks[suffix].codec)
    finally:
        for path in paths.values():
            os.unlink(path)
    return videos[".mp4"], videos[".webm"], frames_zip(pngs)


def _maybe_assemble(job_id):
    """Assemble the painting if every chunk is done and nobody (alive) is at it."""
    db = get_db()
    P = VideoPainting
    taken = db.execute(update(P).where(P.id == job_id, P.status == "running",
                                       P.chunks_done >= P.chunks,
                                       or_(P.stage != "assembling", P.heartbeat_at < _stale()))
                       .values(stage="assembling", heartbeat_at=utcnow()))
    db.commit()
    if taken.rowcount != 1:
        return "done"
    job = db.get(P, job_id)
    video = db.get(Video, job.video_id)
    (mp4, codec), (webm, webm_codec), zipped = _assemble(job, video.fps)
    mp4_blob = store_blob(db, mp4, kind="video.mp4", media_type="video/mp4")
    webm_blob = store_blob(db, webm, kind="video.webm", media_type="video/webm")
    zip_blob = store_blob(db, zipped, kind="video.zip", media_type="application/zip")
    db.flush()
    result = db.execute(update(P).where(P.id == job_id, P.status == "running")
                        .values(status="done", progress=1.0, stage="done", codec=codec,
                                mp4_blob_id=mp4_blob.id, webm_blob_id=webm_blob.id,
                                webm_codec=webm_codec, zip_blob_id=zip_blob.id,
                                finished_at=utcnow()))
    if result.rowcount != 1:
        db.rollback()
        return "stopped"
    db.commit()
    return "done"


def run_video_chunk(job_id, number=0, *, hostname=None):
    """Paint (or resume) chunk ``number`` of a video painting; assemble it if last.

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

    claim, chunk = _claim(job_id, number, hostname)
    if claim is None:
        return chunk
    db = get_db()
    job = db.get(VideoPainting, job_id)
    if chunk.attempts > current_app.config["JOB_MAX_ATTEMPTS"]:
        return _fail(job_id, "too_many_attempts",
                     f"Chunk {number} was attempted {chunk.attempts - 1} times without "
                     "finishing.")
    video = db.get(Video, job.video_id)
    if video is None:
        return _fail(job_id, "video_missing", "The video was deleted.")
    try:
        clip = load_clip(video, max_size=job.max_size)
        style = Style.from_dict(job.style)
        options = VideoOptions.from_dict(job.options)
        keyframes = None
        if job.keyframes:
            keyframes = keyframes_from_json(job.keyframes, base=style, shape=clip.shape,
                                            files=False)
        h, w = clip.shape
        db.execute(update(VideoPainting).where(VideoPainting.id == job_id)
                   .values(width=w, height=h, frames=len(clip)))
        db.commit()
        flow = _flow(video, clip, options.flow_method) if len(clip) > 1 else None
        start, state = chunk.start + chunk.frames_done, None
        if chunk.frames_done and chunk.state_blob_id:
            state = StrokeState.from_bytes(read_blob(db, chunk.state_blob_id)[0])
        elif chunk.frames_done:
            start = chunk.start
        if start < chunk.stop:
            for frame in paint_frames(clip, style, keyframes=keyframes, flow=flow,
                                      options=options, seed=job.seed, ordering=job.ordering,
                                      lighting=job.lighting, start=start, stop=chunk.stop,
                                      state=state, cuts=video.cuts or ()):
                if not _advance(job, chunk, claim, frame):
                    return "stopped"
                after_frame(job_id, frame.index)
        C, P = VideoChunk, VideoPainting
        finished = db.execute(update(C).where(C.painting_id == job_id, C.number == number,
                                              C.claim == claim, C.status == "running")
                              .values(status="done", claim=None))
        if finished.rowcount != 1:
            db.rollback()
            return "stopped"
        db.execute(update(P).where(P.id == job_id).values(chunks_done=P.chunks_done + 1))
        db.commit()
        return _maybe_assemble(job_id)
    except PainterError as exc:
        return _fail(job_id, "invalid_value", str(exc))
    except Exception as exc:                          # a bug: fail the job, keep the worker
        log.exception("video painting %s failed", job_id)
        return _fail(job_id, "internal_error", f"{type(exc).__name__}: {exc}")


def run_video_job(job_id, *, hostname=None):
    """Paint every chunk of a video painting in turn, here (tests, one-process use)."""
    job = get_db().get(VideoPainting, job_id)
    if job is None:
        return "skipped"
    outcome = "skipped"
    for number in range(job.chunks):
        outcome = run_video_chunk(job_id, number, hostname=hostname)
        if outcome in ("failed", "stopped"):
            return outcome
    return outcome
