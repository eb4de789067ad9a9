"""Splitting a long clip into chunks that workers paint in parallel.

Each frame depends on the previous frame's strokes, so a clip cannot be
painted frame-parallel; it can be cut into chunks, each started afresh
(its first frame painted as an image).  :func:`plan_chunks` cuts at scene
cuts (:func:`scene_cuts`), where nothing needs to carry over, and inside a
shot every ``chunk_frames`` frames, preferring a keyframe nearby; a chunk
that starts inside a shot starts ``overlap`` frames early, and those frames,
painted by both chunks, are cross-faded (:func:`blend_frames`) so the
restart does not pop.  :func:`paint_chunked` is the reference assembly (in
one process); a pool of workers paints :func:`painter.video.painter.paint_video`
with ``start=chunk.start, stop=chunk.stop`` per chunk and assembles the same
way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import VideoError

__all__ = ["Chunk", "plan_chunks", "scene_cuts", "blend_frames", "assemble_chunks",
           "paint_chunked"]


@dataclass(frozen=True)
class Chunk:
    """Frames ``start .. stop - 1``; the first ``blend`` overlap the previous chunk."""

    start: int
    stop: int
    blend: int = 0

    def to_dict(self):
        return {"start": self.start, "stop": self.stop, "blend": self.blend}


def scene_cuts(clip, *, threshold=0.25):
    """Frames that start a new shot.

    A cut is where the mean absolute difference of consecutive grey frames
    (on a 64-pixel-wide thumbnail, values in [0, 1]) exceeds ``threshold``
    and is more than three times the median difference of the clip.

    Returns
    -------
    list of int
    """
    if len(clip) < 2:
        return []
    h, w = clip.shape
    size = (64, max(1, round(64 * h / w)))
    small = np.stack([cv2.resize(cv2.cvtColor(f, cv2.COLOR_RGB2GRAY), size,
                                 interpolation=cv2.INTER_AREA) for f in clip.frames])
    diff = np.abs(np.diff(small.astype(np.float32) / 255, axis=0)).mean(axis=(1, 2))
    median = float(np.median(diff))
    return [int(k + 1) for k in np.nonzero((diff > threshold) & (diff > 3 * median))[0]]


def plan_chunks(n_frames, *, chunk_frames=48, overlap=6, cuts=(), keyframes=()):
    """Cut ``n_frames`` frames into chunks.

    Parameters
    ----------
    n_frames : int
    chunk_frames : int
        About how many frames a chunk holds (>= 2).
    overlap : int
        Frames a chunk inside a shot starts early, blended with the chunk
        before (< chunk_frames).
    cuts : iterable of int
        Frames that start a new shot (hard boundaries, no blend).
    keyframes : iterable of int
        Frames where splitting is preferred (within a quarter chunk).

    Returns
    -------
    list of Chunk
        In order, covering every frame; ``chunk.stop`` of one is where the
        next one's own frames begin.
    """
    if n_frames < 1:
        raise VideoError(f"a clip has at least one frame, got {n_frames}")
    if chunk_frames < 2 or not 0 <= overlap < chunk_frames:
        raise VideoError(f"chunk_frames must be >= 2 and 0 <= overlap < chunk_frames, got "
                         f"{chunk_frames} and {overlap}")
    hard = sorted({0, n_frames} | {int(c) for c in cuts if 0 < c < n_frames})
    keys = sorted(int(k) for k in keyframes)
    chunks = []
    for a, b in zip(hard[:-1], hard[1:]):
        pieces = max(1, math.ceil((b - a) / chunk_frames))
        splits = []
        for p in range(1, pieces):
            s = a + round(p * (b - a) / pieces)
            near = [k for k in keys if abs(k - s) <= chunk_frames // 4 and a + 1 < k < b]
            if near:
                s = min(near, key=lambda k: abs(k - s))
            if not splits or s > splits[-1] + 1:
                splits.append(s)
        edges = [a] + splits + [b]
        for i, (s, e) in enumerate(zip(edges[:-1], edges[1:])):
            start = s if i == 0 else max(a, s - overlap)
            chunks.append(Chunk(start, e, s - start))
    return chunks


def blend_frames(previous, current):
    """Cross-fade two paintings of the same frames.

    Parameters
    ----------
    previous, current : (B, H, W, 3) uint8 ndarray
        The previous chunk's last B frames and the current chunk's first B.

    Returns
    -------
    (B, H, W, 3) uint8 ndarray
        Frame j is ``(1 - w_j) previous + w_j current``, ``w_j = (j + 1) / (B + 1)``.
    """
    previous, current = np.asarray(previous), np.asarray(current)
    if previous.shape != current.shape:
        raise VideoError(f"blended frames differ in shape: {previous.shape}, {current.shape}")
    b = len(current)
    w = (np.arange(1, b + 1, dtype=np.float32) / (b + 1))[:, None, None, None]
    out = (1 - w) * previous.astype(np.float32) + w * current.astype(np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def assemble_chunks(chunks, paintings):
    """Join chunk paintings ((T_i, H, W, 3) uint8 each) into one frame sequence."""
    out = []
    for chunk, frames in zip(chunks, paintings):
        if len(frames) != chunk.stop - chunk.start:
            raise VideoError(f"chunk {chunk} has {len(frames)} painted frames")
        if chunk.blend and out:
            out[-chunk.blend:] = list(blend_frames(np.stack(out[-chunk.blend:]),
                                                   frames[:chunk.blend]))
        out.extend(frames[chunk.blend:])
    return np.stack(out)


def paint_chunked(clip, style=None, *, chunk_frames=48, overlap=6, cuts=None, **kwargs):
    """Paint a clip chunk by chunk (as a worker pool would) and assemble it.

    ``cuts`` default to :func:`scene_cuts`; other arguments go to
    :func:`painter.video.painter.paint_video` (pass ``flow`` to compute it once).

    Returns
    -------
    frames : (T, H, W, 3) uint8 ndarray
    chunks : list of Chunk
    """
    from .flow import compute_flow
    from .painter import VideoOptions, paint_video

    if kwargs.get("flow") is None and len(clip) > 1:
        opts = kwargs.get("options") or VideoOptions()
        kwargs["flow"] = compute_flow(clip, method=opts.flow_method)
    keyframes = kwargs.get("keyframes")
    keys = ({s.frame for s in keyframes.styles} | {e.frame for e in keyframes.elements}
            if keyframes is not None else ())
    cuts = scene_cuts(clip) if cuts is None else list(cuts)
    chunks = plan_chunks(len(clip), chunk_frames=chunk_frames, overlap=overlap, cuts=cuts,
                         keyframes=keys)
    paintings = [paint_video(clip, style, start=c.start, stop=c.stop, cuts=cuts,
                             **kwargs).frames for c in chunks]
    return assemble_chunks(chunks, paintings), chunks
