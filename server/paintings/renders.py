"""Exports that re-render a painting: PNG, JPEG or WebP at 1x, 2x or 4x, and its
time-lapse (animated WebP or MP4), with file names people can keep.

* **Formats at 1x** are the stored PNG re-encoded, in the request (in a decode
  slot: a done painting is at most ``MAX_IMAGE_PIXELS``), stored once.
* **Print sizes** (2x, 4x) re-render the stored stroke set at the larger size
  (:func:`painter.render.replay.render_scaled`: strokes are vectors, so the
  geometry, radii, texture and relief scale and the lighting is applied at
  the new size), refused with 422 above ``EXPORT_MAX_PIXELS``.
* **The time-lapse** draws the strokes in their order in one pass and keeps the
  canvas at ``TIMELAPSE_MAX_FRAMES`` checkpoints
  (:func:`painter.render.replay.replay_frames`), each frame reduced to
  ``TIMELAPSE_MAX_SIZE`` px, played at ``TIMELAPSE_FPS`` with the finished
  painting held for 1.5 s; an animated WebP (what the studio plays) or an MP4
  (H.264 where OpenCV's FFmpeg has it, else MPEG-4 Part 2).

Both re-renders hold a worker for seconds, so they go through the export task
of :mod:`.exports` (202 ``building`` with ``Retry-After``, one build per kind);
only painters whose strokes are drawn by one raster pass
(``PainterSpec.replayable``) and paintings with a stroke set have them.
The kinds are stored as result rows like the PNG, so a painting's deletion
takes them with it.

File names: ``painterly-<preset or painter>-<seed>[-2x].<ext>`` and
``...-timelapse.webp``, the names the studio offers.
"""

from __future__ import annotations

import os
import re
import tempfile

from flask import current_app

from ..errors import ApiError
from .kinds import (
    FORMATS,
    RENDER_KINDS,
    SCALES,
    TIMELAPSE_FORMATS,
    WORKER_KINDS,
    export_kind,
    timelapse_kind,
)

__all__ = ["FORMATS", "SCALES", "TIMELAPSE_FORMATS", "RENDER_KINDS", "WORKER_KINDS",
           "export_kind", "timelapse_kind", "file_name", "check_export", "convert_inline",
           "render_bytes"]

_HOLD_MS = 1500


def _scale_of(kind):
    match = re.fullmatch(r"[a-z]+@(\d)x", kind)
    return int(match.group(1)) if match else 1


def file_name(job, kind):
    """``painterly-<preset or painter>-<seed>[-<scale>x | -timelapse | -strokes].<ext>``."""
    from .results import RESULT_KINDS
    from .stored import stored_painting

    stored = stored_painting(job)
    slug = re.sub(r"[^a-z0-9]+", "-", (stored.preset or stored.painter or "painting").lower())
    stem = f"painterly-{slug.strip('-') or 'painting'}-{job.seed}"
    ext = RESULT_KINDS[kind][1].rsplit(".", 1)[1]
    if kind.startswith("timelapse."):
        return f"{stem}-timelapse.{ext}"
    scale = _scale_of(kind)
    return f"{stem}{'' if scale == 1 else f'-{scale}x'}.{ext}"


def check_export(job, kind):
    """Refuse (409 / 422 JSON) an export that cannot be made of ``job``, before any work."""
    from painter.painters.registry import available_painters

    from ..db import get_db
    from .results import result_blob_id
    from .stored import stored_painting

    if job.status != "done":
        raise ApiError(409, "not_ready", f"The painting is {job.status}, not done; its files "
                       "exist once its status is 'done'.")
    if kind not in WORKER_KINDS:
        return
    spec = available_painters().get(stored_painting(job).painter)
    if spec is not None and not spec.replayable:
        raise ApiError(422, "not_replayable", f"The {spec.label} painter draws its strokes its "
                       "own way, so its paintings have no re-rendered print sizes or "
                       "time-lapse; export it at 1x.")
    if result_blob_id(get_db(), job.id, "strokeset") is None:
        raise ApiError(422, "not_replayable", "This painting has no brush strokes to re-render "
                       "(its marks are shapes or pixels); export it at 1x.")
    scale = _scale_of(kind)
    pixels = (job.width or 0) * (job.height or 0) * scale * scale
    limit = current_app.config["EXPORT_MAX_PIXELS"]
    if pixels > limit:
        raise ApiError(422, "export_too_large", f"At {scale}x the painting would be "
                       f"{job.width * scale} x {job.height * scale} ({pixels:,} pixels), more "
                       f"than the limit of {limit:,}; choose a smaller size.", field="scale")


def _encode(image, fmt):
    from painter.imageio import encode_jpeg, encode_png, encode_webp

    if fmt == "png":
        return encode_png(image, compress_level=6)
    if fmt == "jpeg":
        return encode_jpeg(image, quality=92)
    return encode_webp(image, quality=92)


def convert_inline(job, kind):
    """Store and return the blob id of a 1x still in another format, made from the
    stored PNG (in a decode slot)."""
    from sqlalchemy.exc import IntegrityError

    from painter.imageio import load_image

    from ..db import get_db, read_blob, store_blob
    from ..limits import decode_slot
    from ..models import Result
    from .results import RESULT_KINDS, result_blob_id

    db = get_db()
    with decode_slot():
        png, _, _ = read_blob(db, result_blob_id(db, job.id, "png"))
        data = _encode(load_image(png, max_pixels=current_app.config["MAX_IMAGE_PIXELS"]),
                       kind)
    blob = store_blob(db, data, kind=f"result.{kind}", media_type=RESULT_KINDS[kind][0])
    try:
        db.flush()
        db.add(Result(job_id=job.id, kind=kind, blob_id=blob.id))
        db.commit()
        return blob.id
    except IntegrityError:            # made meanwhile by another request
        db.rollback()
        return result_blob_id(db, job.id, kind)


def _render_options(job):
    from painter.render.replay import replay_options

    from .stored import stored_painting

    return {**replay_options(stored_painting(job).params), "lighting": job.lighting is not False}


def _timelapse_frames(strokes, background, options, cfg):
    from painter.imageio import resize_to_max, to_uint8
    from painter.render.replay import checkpoints_for, replay_frames

    counts = checkpoints_for(len(strokes), int(cfg["TIMELAPSE_MAX_FRAMES"]))
    for frame in replay_frames(strokes, checkpoints=counts, background=background, **options):
        yield to_uint8(resize_to_max(frame, int(cfg["TIMELAPSE_MAX_SIZE"])))


def _mp4(frames, fps):
    from painter.video.io import write_video

    fd, path = tempfile.mkstemp(suffix=".mp4")
    os.close(fd)
    try:
        write_video(frames, path, fps=fps)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


def render_bytes(db, job_id, kind):
    """The export task's body for a kind of :data:`WORKER_KINDS`: the re-rendered
    still or the time-lapse, as bytes (None when the job or its strokes are gone)."""
    from painter.imageio import encode_animated_webp

    from ..models import Job
    from .results import stored_strokeset

    job = db.get(Job, job_id)
    loaded = None if job is None else stored_strokeset(db, job_id)
    if loaded is None:
        return None
    strokes, background = loaded
    options = _render_options(job)
    cfg = current_app.config
    if kind.startswith("timelapse."):
        frames = list(_timelapse_frames(strokes, background, options, cfg))
        fps = int(cfg["TIMELAPSE_FPS"])
        if kind == timelapse_kind("mp4"):
            hold = max(1, round(_HOLD_MS * fps / 1000))
            return _mp4(frames + [frames[-1]] * hold, fps)
        durations = [round(1000 / fps)] * (len(frames) - 1) + [_HOLD_MS]
        return encode_animated_webp(frames, durations=durations, quality=80, method=1)
    from painter.render.replay import render_scaled

    fmt = kind.split("@", 1)[0]
    return _encode(render_scaled(strokes, scale=_scale_of(kind), background=background,
                                 **options), fmt)
