"""Stroke colour: HSV shifts, random HSV jitter and RGB jitter.

Kagaya (seed 002, §5.2): the primary colour sampled from the reference is
shifted in HSV by ``(j_h, j_s, j_v)`` unless its hue is undefined, then each
RGB channel is jittered by ``j_rand · p`` with p uniform in [-1, 1].
Hertzmann (1998) adds random jitter per stroke in HSV (``j_h, j_s, j_v``); we
draw it uniformly in ``[-j/2, j/2]`` (hue as a fraction of the colour wheel).
All strokes are processed at once.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["rgb_to_hsv", "hsv_to_rgb", "stroke_colors", "color_noise"]


def color_noise(rng, n):
    """The (n, 6) float32 random numbers of n strokes' colour jitter, in [-0.5, 0.5)."""
    return rng.uniform(-0.5, 0.5, size=(n, 6)).astype(np.float32)


def rgb_to_hsv(rgb):
    """Convert colours to HSV.

    Parameters
    ----------
    rgb : (N, 3) float32 ndarray in [0, 1]

    Returns
    -------
    (N, 3) float32 ndarray
        Hue in [0, 1) turns, saturation and value in [0, 1].
    """
    rgb = np.clip(np.asarray(rgb, np.float32).reshape(-1, 1, 3), 0.0, 1.0)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV).reshape(-1, 3)
    hsv[:, 0] = (hsv[:, 0] / 360.0) % 1.0
    return hsv


def hsv_to_rgb(hsv):
    """Inverse of :func:`rgb_to_hsv`; returns (N, 3) float32 RGB in [0, 1]."""
    hsv = np.asarray(hsv, np.float32).reshape(-1, 3).copy()
    hsv[:, 0] = (hsv[:, 0] % 1.0) * 360.0
    hsv[:, 1:] = np.clip(hsv[:, 1:], 0.0, 1.0)
    return np.clip(cv2.cvtColor(hsv.reshape(-1, 1, 3), cv2.COLOR_HSV2RGB).reshape(-1, 3), 0, 1)


def stroke_colors(base, *, rng, shift_hue=0.0, shift_saturation=0.0, shift_value=0.0,
                  jitter_hue=0.0, jitter_saturation=0.0, jitter_value=0.0, jitter_rgb=0.0,
                  noise=None):
    """Apply colour shifts and jitter to the sampled colours of many strokes.

    Parameters
    ----------
    base : (N, 3) float32 ndarray
        Colours sampled from the reference, in [0, 1].
    rng : numpy.random.Generator
    shift_hue, shift_saturation, shift_value : float or (N,) ndarray
        Constant HSV shifts (hue in turns).  Achromatic colours keep their hue.
    jitter_hue, jitter_saturation, jitter_value : float or (N,) ndarray
        Random HSV jitter, uniform in ``[-j/2, j/2]``.
    jitter_rgb : float or (N,) ndarray
        Random RGB jitter, uniform in ``[-j, j]`` per channel.
    noise : (N, 6) float32 ndarray, optional
        The strokes' own random numbers in [-0.5, 0.5) (three HSV, three
        RGB), drawn from ``rng`` when not given.  A video stroke keeps its
        noise, so its colour is re-sampled with the same jitter every frame
        (seed 002 §5.2.2); ``rng`` may then be None.

    Returns
    -------
    (N, 3) float32 ndarray in [0, 1]
        The input is not modified.  Random numbers are drawn in a fixed
        amount per stroke, whatever the parameters, so that changing one
        parameter does not reshuffle the others.
    """
    base = np.asarray(base, np.float32).reshape(-1, 3)
    n = len(base)
    if noise is None:
        noise = color_noise(rng, n)
    else:
        noise = np.asarray(noise, np.float32).reshape(n, 6)
    shifts = (shift_hue, shift_saturation, shift_value)
    jitters = (jitter_hue, jitter_saturation, jitter_value)
    if any(np.any(np.asarray(v) != 0) for v in shifts + jitters):
        hsv = rgb_to_hsv(base)
        chromatic = hsv[:, 1] > 1e-6
        hsv[:, 0] += np.where(chromatic, shift_hue, 0.0) + jitter_hue * noise[:, 0]
        hsv[:, 1] += shift_saturation + jitter_saturation * noise[:, 1]
        hsv[:, 2] += shift_value + jitter_value * noise[:, 2]
        out = hsv_to_rgb(hsv)
    else:
        out = base.copy()
    jr = np.asarray(jitter_rgb, np.float32)
    if np.any(jr != 0):
        out = out + (2.0 * noise[:, 3:]) * (jr[:, None] if jr.ndim else jr)
    return np.clip(out, 0.0, 1.0).astype(np.float32)
