"""A video painting that survives being killed: frames and state on disk.

:func:`paint_to_directory` paints a clip (or a chunk of it) into a folder::

    DIR/frames/frame_000000.png   every painted frame
    DIR/strokes/frame_000000.json its strokes (with ``strokes=True``)
    DIR/state/state_000012.npz    the living strokes after the last finished frame
    DIR/painting.json             a digest of the clip and settings

The state is written after the frame's PNG, by an atomic rename, and the
older state is removed, so the folder always holds the state of its last
finished frame.  Called again on the same folder it resumes at the next
frame, and since every frame draws from its own generator the result equals
an uninterrupted run's, byte for byte.  A folder holding a painting of
another clip or with other settings is refused rather than mixed in.  :func:`assemble_video` then writes
the MP4 and the PNG zip.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from dataclasses import dataclass

import numpy as np

from ..errors import VideoError
from ..imageio import encode_png, load_image, to_uint8
from .io import VideoSink, frames_zip
from .living import StrokeState
from .painter import paint_frames

__all__ = ["paint_to_directory", "assemble_video", "finished_frames", "VideoJobResult"]

_STATE = re.compile(r"state_(\d{6})\.npz$")


@dataclass
class VideoJobResult:
    """``frames`` painted in total, ``resumed_from`` (first frame painted by this
    call, or None if all were done), ``seconds`` of this call, ``painted`` by it."""

    frames: int
    resumed_from: int | None
    painted: int
    seconds: float


def _atomic_write(path, data):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "wb") as fh:
        fh.write(data)
    os.replace(tmp, path)


def frame_path(directory, k):
    return os.path.join(directory, "frames", f"frame_{k:06d}.png")


def finished_frames(directory, start=0):
    """The last finished frame in ``directory`` and its state (None, None if none)."""
    state_dir = os.path.join(directory, "state")
    if not os.path.isdir(state_dir):
        return None, None
    done = sorted(int(m.group(1)) for m in map(_STATE.match, os.listdir(state_dir)) if m)
    for k in reversed(done):
        if k < start or not all(os.path.exists(frame_path(directory, j))
                                for j in range(start, k + 1)):
            continue
        with open(os.path.join(state_dir, f"state_{k:06d}.npz"), "rb") as fh:
            return k, StrokeState.from_bytes(fh.read())
    return None, None


def _settings(clip, style, kwargs):
    """What decides the frames: a painting resumed with other settings would mix two."""
    keyframes = kwargs.get("keyframes")
    options = kwargs.get("options")
    return {"clip": clip.digest(), "seed": int(kwargs.get("seed", 0)),
            "style": None if style is None else style.to_dict(),
            "keyframes": None if keyframes is None else repr(keyframes),
            "options": None if options is None else options.to_dict(),
            "ordering": str(kwargs.get("ordering", "random")),
            "lighting": bool(kwargs.get("lighting", True))}


def _check_manifest(directory, clip, style, kwargs):
    path = os.path.join(directory, "painting.json")
    digest = hashlib.sha256(json.dumps(_settings(clip, style, kwargs), sort_keys=True,
                                       default=str).encode()).hexdigest()
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            try:
                stored = json.load(fh).get("settings")
            except ValueError:
                stored = None
        if stored != digest:
            raise VideoError(f"{directory!r} holds a painting of another clip or with other "
                             "settings; use another folder to paint this one")
        return
    _atomic_write(path, json.dumps({"settings": digest}).encode())


def paint_to_directory(clip, directory, style=None, *, start=0, stop=None, strokes=False,
                       progress=None, **kwargs):
    """Paint frames ``start .. stop - 1`` into ``directory``, resuming if it holds some.

    Parameters
    ----------
    clip : Clip
    directory : str
    style, **kwargs
        As for :func:`painter.video.painter.paint_frames` (``seed``,
        ``keyframes``, ``flow``, ``options``, ``ordering``, ``lighting``).
    strokes : bool
        Also write every frame's stroke JSON.
    progress : callable, optional
        ``progress(fraction, stage)`` over the whole range; raising cancels,
        leaving the finished frames for a later resume.

    Returns
    -------
    VideoJobResult
    """
    t0 = time.perf_counter()
    stop = len(clip) if stop is None else stop
    for sub in ("frames", "state") + (("strokes",) if strokes else ()):
        os.makedirs(os.path.join(directory, sub), exist_ok=True)
    _check_manifest(directory, clip, style, kwargs)
    last, state = finished_frames(directory, start)
    first = start if last is None else last + 1
    if first >= stop:
        return VideoJobResult(stop - start, None, 0, time.perf_counter() - t0)
    total = stop - start

    def report(fraction, stage):
        if progress is not None:
            progress(((first - start) + fraction * (stop - first)) / total, stage)

    state_dir = os.path.join(directory, "state")
    painted = 0
    for frame in paint_frames(clip, style, start=first, stop=stop, state=state,
                              progress=report, **kwargs):
        k = frame.index
        _atomic_write(frame_path(directory, k), encode_png(frame.canvas))
        if strokes:
            _atomic_write(os.path.join(directory, "strokes", f"frame_{k:06d}.json"),
                          frame.strokes.to_json().encode())
        _atomic_write(os.path.join(state_dir, f"state_{k:06d}.npz"), frame.state.to_bytes())
        old = os.path.join(state_dir, f"state_{k - 1:06d}.npz")
        if os.path.exists(old):
            os.unlink(old)
        painted += 1
    return VideoJobResult(stop - start, first, painted, time.perf_counter() - t0)


def read_frames(directory, start, stop):
    """The painted frames ``start .. stop - 1`` of a folder, (T, H, W, 3) uint8."""
    frames = []
    for k in range(start, stop):
        path = frame_path(directory, k)
        if not os.path.exists(path):
            raise VideoError(f"frame {k} has not been painted in {directory!r}")
        frames.append(to_uint8(load_image(path)))
    return np.stack(frames)


def assemble_video(frames, *, fps, mp4=None, zip_path=None):
    """Write painted frames ((T, H, W, 3) uint8) as a video and/or a PNG zip.

    ``mp4`` is the video's path: a WebM when it ends in ``.webm``, else an MP4
    (see :class:`painter.video.io.VideoSink`).

    Returns
    -------
    str or None
        The video's codec (``"avc1"``, ``"mp4v"``, ``"VP80"`` or ``"VP90"``), None
        without ``mp4``.
    """
    codec = None
    if mp4 is not None:
        with VideoSink(mp4, fps=fps) as sink:
            for f in frames:
                sink.write(f)
        codec = sink.codec
    if zip_path is not None:
        _atomic_write(zip_path, frames_zip(f.astype(np.float32) / 255 for f in frames))
    return codec
