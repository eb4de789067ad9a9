"""Tiny synthetic clips for the video tests: pans over a photo, a static noisy camera."""

import cv2
import numpy as np
from skimage import data


def photo(size=(96, 128)):
    """astronaut as (H, W, 3) uint8 RGB at ``size`` (H, W)."""
    h, w = size
    return cv2.resize(data.astronaut(), (w, h), interpolation=cv2.INTER_AREA)


def pan_frames(shape=(48, 64), n=8, *, dx=2.0, dy=1.0, source=None):
    """(n, H, W, 3) uint8 frames of a camera panning over a photo: the content moves
    by ``(-dx, -dy)`` pixels per frame."""
    h, w = shape
    src = photo((h + 40 + int(abs(dy) * n), w + 40 + int(abs(dx) * n))) if source is None \
        else source
    frames = [cv2.warpAffine(src, np.float32([[1, 0, -dx * k - 10], [0, 1, -dy * k - 10]]),
                             (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
              for k in range(n)]
    return np.stack(frames)


def noisy_static_frames(shape=(48, 64), n=8, *, sigma=4.0, seed=0):
    """(n, H, W, 3) uint8 frames of a static camera with sensor noise of ``sigma`` levels."""
    rng = np.random.default_rng(seed)
    base = photo(shape).astype(np.float32)
    return np.stack([np.clip(base + rng.normal(0, sigma, base.shape), 0, 255).astype(np.uint8)
                     for _ in range(n)])


def write_mp4(path, frames, fps=10.0, fourcc="mp4v"):
    """Write RGB uint8 frames with cv2.VideoWriter."""
    h, w = frames.shape[1:3]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def mean_change(frames):
    """Mean absolute change between consecutive frames ((T, H, W, 3) uint8), in [0, 1]."""
    f = np.asarray(frames, np.float32) / 255
    return float(np.abs(np.diff(f, axis=0)).mean())
