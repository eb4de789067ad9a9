"""The rotation-invariant features of operator 3 (seed 000 §2.2.1, eqs 12-13)."""

from __future__ import annotations

import cv2
import numba
import numpy as np
from numba import prange

from ._sampling import RADII, filter_channels, harmonic_kernels

__all__ = ["HARMONICS", "FEATURE_EPS", "ring_features", "feature_size"]

#: Harmonics kept per ring (1..HARMONICS; the d.c. term is dropped, eq. 13).
HARMONICS = 6
#: Floor of the normalising power (in units of ``|Y_k|``, a sum over the 32
#: samples of a ring): neighbourhoods that vary by less than about one JND
#: (a ramp of 0.02 per pixel gives ``|Y_1| ≈ 1`` at radius 2) give features
#: near 0, so that weak shading is not mistaken for an edge of low contrast.
FEATURE_EPS = 1.0


def feature_size(harmonics=HARMONICS):
    """Length of a pixel's feature vector: rings × harmonics."""
    return len(RADII) * harmonics


def ring_features(image, *, harmonics=HARMONICS, eps=FEATURE_EPS):
    """Per-pixel feature vectors ``f(ω)`` of every ring, concatenated.

    For each ring ``ρ`` the circular signal ``y(θ)`` (RGB) is Fourier
    transformed over ``θ``; the magnitude of harmonic ``k`` is
    ``|Y_k| = sqrt(Σ_c |Y_{k,c}|²)`` (the colour channels pooled), which
    disregards phase and so is invariant to rotation (eq. 12).  The d.c.
    term is dropped (eq. 13) and the kept magnitudes are normalised to unit
    power, ``f_k = |Y_k| / sqrt(Σ_j |Y_j|² + eps²)``: invariant to
    brightness and (above ``eps``) contrast, and near 0 where the
    neighbourhood is flat or only shaded.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    harmonics : int, optional
    eps : float, optional

    Returns
    -------
    (H, W, 5 * harmonics) float32 ndarray
        Ring ``r``'s harmonics at ``[..., r * harmonics : (r + 1) * harmonics]``.
    """
    kernels = harmonic_kernels(harmonics)
    h, w = image.shape[:2]
    channels = [np.ascontiguousarray(image[..., c], np.float32) for c in range(3)]
    planes = np.zeros((len(RADII) * harmonics, h, w), np.float32)
    for r in range(len(RADII)):
        for k in range(harmonics):
            acc = planes[r * harmonics + k]         # Σ_c Re² + Im², then its root
            for chan in channels:
                cv2.accumulateSquare(filter_channels(chan, kernels[r, k, 0]), acc)
                cv2.accumulateSquare(filter_channels(chan, kernels[r, k, 1]), acc)
            cv2.sqrt(acc, acc)
    out = np.empty((h, w, len(RADII) * harmonics), np.float32)
    _normalise(planes, harmonics, np.float32(eps * eps), out)
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def _normalise(planes, count, eps2, out):
    n, h, w = planes.shape
    for row in prange(h):
        for col in range(w):
            for start in range(0, n, count):
                s = eps2
                for j in range(start, start + count):
                    s += planes[j, row, col] * planes[j, row, col]
                inv = 1.0 / np.sqrt(s)
                for j in range(start, start + count):
                    out[row, col, j] = planes[j, row, col] * inv
