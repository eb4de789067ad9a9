"""Video uploads and video painting jobs on the web side: store, create, hand to the
workers, cancel, delete; one painted frame as a preview."""

from __future__ import annotations

import logging

from flask import current_app
from sqlalchemy import delete, select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db, new_id, store_blob
from ..http import queue_unavailable
from ..models import (
    ACTIVE_STATUSES,
    Blob,
    Video,
    VideoChunk,
    VideoFrame,
    VideoPainting,
    utcnow,
)
from .clips import load_clip
from .tasks import VIDEO_TASK
from .validation import video_limits

__all__ = ["store_video", "load_clip", "create_painting", "submit", "cancel_painting",
           "delete_painting", "source_frame_png", "preview_png", "MEDIA_TYPES"]

log = logging.getLogger(__name__)

MEDIA_TYPES = {"video": "video/mp4", "gif": "image/gif", "frames": "application/zip",
               "still": "application/octet-stream"}


def store_video(owner_id, data):
    """Check an upload with the engine's guards and store it; returns the row.

    Raises
    ------
    painter.errors.VideoError
        For what is not a clip, or a bad or oversized one (the view answers 4xx).
    """
    from painter.video import load_video, scene_cuts

    clip = load_video(data, limits=video_limits(), still_frames=1)
    info = clip.info
    cuts = scene_cuts(clip)
    db = get_db()
    blob = store_blob(db, data, kind="video", media_type=MEDIA_TYPES.get(info.kind,
                                                                          "video/mp4"))
    h, w = clip.shape
    video = Video(id=new_id(), owner_id=owner_id, blob_id=blob.id,
                  media_type=blob.media_type, width=w, height=h, frames=len(clip),
                  fps=clip.fps, cuts=cuts)
    db.add(video)
    db.commit()
    return video


def source_frame_png(video, index, *, max_size=None):
    from painter.imageio import encode_png

    clip = load_clip(video, max_size=max_size)
    return encode_png(clip.frame(index))


def preview_png(video, request):
    """Frame ``request['frame']`` painted as an image (as the first frame of a chunk
    is), in the style its keyframes give it there."""
    from painter.imageio import encode_png
    from painter.video import Clip, VideoOptions, paint_video
    from painter.video.keyframes import keyframes_from_json

    clip = load_clip(video, max_size=request["max_size"])
    k = request["frame"]
    keyframes = None
    if request["keyframes"] is not None:
        keyframes = _keyframes_at(keyframes_from_json(request["keyframes"],
                                                      base=request["style"],
                                                      shape=clip.shape, files=False), k)
    one = Clip(clip.frames[k:k + 1], fps=clip.fps)
    painted = paint_video(one, request["style"], keyframes=keyframes,
                          seed=request["seed"] or 0, options=VideoOptions(field_window=1),
                          ordering=request["ordering"], lighting=request["lighting"])
    return encode_png(painted.frames[0].astype("float32") / 255)


def _keyframes_at(keyframes, k):
    """The keyframes as they stand at frame k, made the keyframes of a one-frame clip:
    each region's interpolated style, the elements keyed at k, the nearest region map."""
    from painter.video.keyframes import ElementKey, Keyframes, StyleKey

    regions = sorted({s.region for s in keyframes.styles})
    styles = tuple(StyleKey(0, r, keyframes.region_style(r, k)) for r in regions)
    elements = tuple(ElementKey(0, e.element) for e in keyframes.elements if e.frame == k)
    maps = {}
    if keyframes.region_maps:
        maps = {0: keyframes.region_maps[min(keyframes.region_maps, key=lambda j: abs(j - k))]}
    return Keyframes(base=keyframes.base, styles=styles, elements=elements, region_maps=maps,
                     zero_field_regions=keyframes.zero_field_regions)


def create_painting(owner_id, video, request, seed):
    """Insert a queued video painting and its chunks (committed); :func:`submit` next.

    A clip longer than ``VIDEO_CHUNK_FRAMES`` is cut at its scene cuts and about
    every ``VIDEO_CHUNK_FRAMES`` frames (preferring keyframes), with
    ``VIDEO_CHUNK_OVERLAP`` frames of overlap inside a shot
    (:func:`painter.video.chunks.plan_chunks`).
    """
    from painter.video import plan_chunks

    cfg = current_app.config
    keys = {int(item["frame"]) for kind in ("styles", "elements")
            for item in (request["keyframes"] or {}).get(kind, [])}
    chunks = plan_chunks(video.frames, chunk_frames=max(2, cfg["VIDEO_CHUNK_FRAMES"]),
                         overlap=min(cfg["VIDEO_CHUNK_OVERLAP"], cfg["VIDEO_CHUNK_FRAMES"] - 1),
                         cuts=video.cuts or (), keyframes=keys)
    db = get_db()
    job = VideoPainting(id=new_id(), owner_id=owner_id, video_id=video.id, status="queued",
                        progress=0.0, created_at=utcnow(), preset=request["preset"],
                        style=request["style"].to_dict(), keyframes=request["keyframes"],
                        options=request["options"], seed=seed, max_size=request["max_size"],
                        ordering=request["ordering"], lighting=request["lighting"],
                        strokes=request["strokes"], frames=video.frames, chunks=len(chunks),
                        frames_planned=sum(c.stop - c.start for c in chunks))
    db.add(job)
    db.flush()
    for number, c in enumerate(chunks):
        db.add(VideoChunk(painting_id=job.id, number=number, start=c.start, stop=c.stop,
                          blend=c.blend))
    db.commit()
    return job


def submit(job):
    """Publish one task per chunk (workers share them); a broker that refuses them
    fails the job and answers 503."""
    try:
        for number in range(job.chunks):
            celery_app().send_task(VIDEO_TASK, args=[job.id, number],
                                   queue=current_app.config["QUEUE_NAME"], retry=True,
                                   retry_policy=PUBLISH_RETRY)
    except Exception as exc:
        log.error("could not publish video painting %s: %s", job.id, exc)
        db = get_db()
        db.execute(update(VideoPainting).where(VideoPainting.id == job.id)
                   .values(status="failed", error_code="broker_unavailable",
                           error_message="The job could not be handed to a worker.",
                           finished_at=utcnow()))
        db.commit()
        raise queue_unavailable() from None


def cancel_painting(job_id):
    db = get_db()
    result = db.execute(update(VideoPainting)
                        .where(VideoPainting.id == job_id,
                               VideoPainting.status.in_(ACTIVE_STATUSES))
                        .values(status="cancelled", stage="cancelled", claim=None,
                                finished_at=utcnow()))
    db.commit()
    return result.rowcount == 1


def delete_painting(job_id):
    db = get_db()
    job = db.get(VideoPainting, job_id)
    frames = db.execute(select(VideoFrame.blob_id, VideoFrame.strokes_blob_id)
                        .where(VideoFrame.painting_id == job_id)).all()
    blob_ids = [b for row in frames for b in row if b]
    blob_ids += [b for b in (job.mp4_blob_id, job.webm_blob_id, job.zip_blob_id) if b]
    blob_ids += [b for b in db.scalars(select(VideoChunk.state_blob_id)
                                       .where(VideoChunk.painting_id == job_id)) if b]
    db.execute(delete(VideoFrame).where(VideoFrame.painting_id == job_id))
    db.execute(delete(VideoChunk).where(VideoChunk.painting_id == job_id))
    db.execute(delete(VideoPainting).where(VideoPainting.id == job_id))
    if blob_ids:
        db.execute(delete(Blob).where(Blob.id.in_(blob_ids)))
    db.commit()
