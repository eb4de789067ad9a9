"""Operator 2 of seed 000 §2.2.1: the visibility of local change (eqs 9-11)."""

from __future__ import annotations

import math

import cv2
import numba
import numpy as np
from numba import prange

from ._sampling import WINDOW, ring_offsets

__all__ = ["visibility", "colour_gradient"]


def colour_gradient(image):
    """Magnitude of the RGB derivative, in colour units per pixel.

    ``sqrt(Σ_c (∂I_c/∂x)² + (∂I_c/∂y)²)`` with 3 x 3 Sobel derivatives
    scaled to per-pixel units; a step of contrast ``c`` gives ``c / 2`` at
    its edge.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray

    Returns
    -------
    (H, W) float32 ndarray
    """
    gx = cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=3, scale=0.125,
                   borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=3, scale=0.125,
                   borderType=cv2.BORDER_REFLECT_101)
    return np.sqrt((gx * gx + gy * gy).sum(axis=2)).astype(np.float32)


@numba.njit(cache=True, nogil=True, parallel=True)
def _visible(pad, ix, iy, fx, fy, jnd, spread, out):
    # pad: the gradient with a reflected border of WINDOW px; every sample of
    # ring r, angle a sits at integer offset (ix, iy) + fraction (fx, fy),
    # the same for every pixel.
    h, w = out.shape
    nr, na = ix.shape
    for row in prange(h):
        for col in range(w):
            total = 0.0
            for r in range(nr):
                best = 0.0
                for a in range(na):
                    y = row + iy[r, a]
                    x = col + ix[r, a]
                    gx = fx[r, a]
                    gy = fy[r, a]
                    top = pad[y, x] + gx * (pad[y, x + 1] - pad[y, x])
                    bot = pad[y + 1, x] + gx * (pad[y + 1, x + 1] - pad[y + 1, x])
                    v = top + gy * (bot - top)
                    if v > best:
                        best = v
                phi = math.erf((best - jnd) / spread)
                if phi > 0.0:
                    total += min(phi, 1.0)
            out[row, col] = total / nr


def visibility(image, *, jnd, jnd_spread):
    """Probability that the change around each pixel is visible.

    The differential magnitude of the circular signal (eq. 9) at a sample
    ``(ρ, θ)`` is the colour change per pixel there: the RGB gradient
    magnitude (:func:`colour_gradient`) at ``p + ρ (cos θ, sin θ)``, since
    ``|∂x/∂ρ|² + |∂x/(ρ ∂θ)|² = |∇I|²``.  It is visible with probability
    ``φ = erf((d - τ) / σ)`` (eq. 10), clipped to [0, 1], with ``τ`` the
    just noticeable difference and ``σ`` its spread; ``P_visible`` is the
    mean over the 5 rings of the largest ``φ`` on each ring (eq. 11,
    divided by the ring count so it is a probability): a change that only
    grazes the outer ring counts for a fifth.

    The JND is modelled as one radius ``τ`` in RGB for every colour (the
    calibration of [25] is not in the source).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    jnd : float
        ``τ``, in RGB units (0..1) per pixel.
    jnd_spread : float
        ``σ`` > 0.

    Returns
    -------
    (H, W) float32 ndarray in [0, 1]
    """
    grad = colour_gradient(image)
    h, w = grad.shape
    off = ring_offsets()
    base = np.floor(off)
    frac = (off - base).astype(np.float32)
    ix = (base[..., 0] + WINDOW).astype(np.int64)
    iy = (base[..., 1] + WINDOW).astype(np.int64)
    pad = cv2.copyMakeBorder(grad, WINDOW, WINDOW, WINDOW, WINDOW, cv2.BORDER_REFLECT_101)
    out = np.empty((h, w), np.float32)
    _visible(pad, ix, iy, frac[..., 0], frac[..., 1], float(jnd), float(jnd_spread), out)
    return out
