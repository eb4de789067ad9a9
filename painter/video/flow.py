"""Dense optical flow between consecutive frames, computed once per clip.

:func:`compute_flow` runs OpenCV's DIS optical flow
(:func:`cv2.DISOpticalFlow_create`, the default) or Farnebäck's on the grey
frames and returns a :class:`Flow`: ``forward[k]`` moves a point of frame
``k`` to frame ``k + 1`` (``x' = x + forward[k][row, col]``).  Flows are kept
as float16 (0.06 px at 100 px of motion) so a long clip's flow stays small;
:class:`FlowStore` saves them under the clip's digest so that every painting
of the same clip reuses them.
"""

from __future__ import annotations

import os

import cv2
import numpy as np

from ..errors import VideoError
from ..painters.result import Progress

__all__ = ["Flow", "FlowStore", "compute_flow", "sample_flow", "FLOW_METHODS"]

FLOW_METHODS = ("dis", "farneback")


class Flow:
    """Forward optical flow of a clip.

    Parameters
    ----------
    forward : (T - 1, H, W, 2) float16 or float32 ndarray
        ``forward[k][row, col] = (dx, dy)`` from frame ``k`` to ``k + 1``.
    method : str
    """

    def __init__(self, forward, *, method="dis"):
        forward = np.asarray(forward)
        if forward.ndim != 4 or forward.shape[-1] != 2:
            raise VideoError(f"flow must be a (T - 1, H, W, 2) array, got {forward.shape}")
        self.forward = forward
        self.method = method

    def __len__(self):
        return len(self.forward)

    @property
    def shape(self):
        return tuple(self.forward.shape[1:3])

    def at(self, k):
        """(H, W, 2) float32 flow from frame ``k`` to ``k + 1``."""
        return np.asarray(self.forward[k], np.float32)


def _grey(frame):
    return cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2GRAY)


def compute_flow(clip, *, method="dis", progress=None):
    """Dense forward flow between all consecutive frames of a clip.

    Parameters
    ----------
    clip : Clip
    method : {"dis", "farneback"}
    progress : callable, optional
        ``progress(fraction, stage)`` after every frame; raising cancels.

    Returns
    -------
    Flow
        ``len(clip) - 1`` flows (none for a one-frame clip).
    """
    if method not in FLOW_METHODS:
        raise VideoError(f"flow method must be one of {', '.join(FLOW_METHODS)}, got "
                         f"{method!r}")
    h, w = clip.shape
    n = len(clip)
    out = np.zeros((max(n - 1, 0), h, w, 2), np.float16)
    report = Progress(progress, max(n - 1, 1))
    if method == "dis":
        dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)
        if min(h, w) < 96:          # small frames: finer patches, more scales
            dis.setPatchSize(8)
            dis.setPatchStride(3)
    prev = _grey(clip.frames[0])
    for k in range(1, n):
        cur = _grey(clip.frames[k])
        if method == "dis":
            f = dis.calc(prev, cur, None)
        else:
            f = cv2.calcOpticalFlowFarneback(prev, cur, None, pyr_scale=0.5, levels=4,
                                             winsize=15, iterations=3, poly_n=5,
                                             poly_sigma=1.2, flags=0)
        out[k - 1] = np.nan_to_num(f, nan=0.0, posinf=0.0, neginf=0.0)
        prev = cur
        report(f"flow {k}/{n - 1}")
    return Flow(out, method=method)


def sample_flow(flow, points):
    """Bilinear flow at points.

    Parameters
    ----------
    flow : (H, W, 2) float32 ndarray
    points : (N, 2) float32 ndarray
        ``(x, y)`` in pixels; points outside are clamped to the border.

    Returns
    -------
    (N, 2) float32 ndarray
    """
    pts = np.asarray(points, np.float32).reshape(-1, 2)
    n = len(pts)
    if not n:
        return np.zeros((0, 2), np.float32)
    # cv2.remap takes maps below 32767 on a side: lay the points out in rows.
    cols = 1024
    padded = np.zeros((-(-n // cols) * cols, 2), np.float32)
    padded[:n] = pts
    grid = padded.reshape(-1, cols, 2)
    out = cv2.remap(np.ascontiguousarray(flow, np.float32), np.ascontiguousarray(grid[..., 0]),
                    np.ascontiguousarray(grid[..., 1]), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(-1, 2)[:n]


class FlowStore:
    """Flows saved in a folder, one file per clip digest and method, so that every
    painting of a clip computes its flow once."""

    def __init__(self, directory):
        self.directory = os.fspath(directory)

    def path(self, clip, method):
        return os.path.join(self.directory, f"flow-{clip.digest()}-{method}.npy")

    def get(self, clip, *, method="dis", progress=None):
        """The clip's flow, from the folder or computed and saved there."""
        path = self.path(clip, method)
        if os.path.exists(path):
            forward = np.load(path, mmap_mode="r")
            if forward.shape == (max(len(clip) - 1, 0),) + clip.shape + (2,):
                return Flow(forward, method=method)
        flow = compute_flow(clip, method=method, progress=progress)
        os.makedirs(self.directory, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            np.save(fh, flow.forward)
        os.replace(tmp, path)
        return flow
