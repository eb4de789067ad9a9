"""Stored clips: their frames, for the engine (the views' previews and the worker)."""

from __future__ import annotations

from ..db import get_db, read_blob
from .validation import video_limits

__all__ = ["load_clip"]


def load_clip(video, *, max_size=None):
    """The clip of a ``videos`` row, decoded (and shrunk to ``max_size``)."""
    from painter.video import load_video

    data, _, _ = read_blob(get_db(), video.blob_id)
    return load_video(data, limits=video_limits(), max_size=max_size, still_frames=1)
