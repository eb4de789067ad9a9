"""Circular sampling of seed 000 §2.2.1 as linear filters.

Every pixel ``p`` is described by the colours sampled on rings of radius
:data:`RADII` (1 to 3 px in steps of 0.5) around it, at the angles
:data:`ANGLES` (every π/16), with bilinear interpolation: the signal
``x(ρ, θ; p)`` of 5 rings × 32 angles × RGB = 480 numbers.

Each sample is a fixed bilinear combination of the 9 × 9 window around
``p``, so any linear function of the signal (a projection on an eigenvector,
a Fourier coefficient of one ring) is a 9 × 9 convolution of the image.  The
salience measure never builds the 480-number signals of every pixel: it
builds such kernels once (:func:`signal_matrix`, :func:`harmonic_kernels`) and
runs them with OpenCV.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["RADII", "ANGLES", "WINDOW", "ring_offsets", "signal_matrix", "patches_at",
           "harmonic_kernels", "filter_channels"]

#: Ring radii in pixels: 1, 1.5, 2, 2.5, 3.
RADII = np.arange(1.0, 3.0 + 1e-9, 0.5)
#: Sample angles in radians: 0, π/16, ..., 31π/16.
ANGLES = np.arange(32) * (np.pi / 16)
#: Half-width of the window the samples fall in (9 x 9 pixels).
WINDOW = 4


def ring_offsets():
    """(5, 32, 2) float64 ndarray of the sample offsets ``(dx, dy)`` in pixels."""
    dx = RADII[:, None] * np.cos(ANGLES)[None, :]
    dy = RADII[:, None] * np.sin(ANGLES)[None, :]
    out = np.stack([dx, dy], axis=-1)
    return np.round(out, 9)          # exact integers stay exact (cos(π/2) * 3)


def _bilinear_kernels():
    """(5, 32, 9, 9) float64: the window weights of every sample."""
    off = ring_offsets()
    size = 2 * WINDOW + 1
    k = np.zeros(off.shape[:2] + (size, size))
    for r in range(off.shape[0]):
        for a in range(off.shape[1]):
            dx, dy = off[r, a]
            x0, y0 = int(np.floor(dx)), int(np.floor(dy))
            fx, fy = dx - x0, dy - y0
            for yy, wy in ((y0, 1 - fy), (y0 + 1, fy)):
                for xx, wx in ((x0, 1 - fx), (x0 + 1, fx)):
                    if wx * wy > 0:
                        k[r, a, WINDOW + yy, WINDOW + xx] += wx * wy
    return k


def signal_matrix():
    """The linear map from a pixel's window to its circular signal.

    Returns
    -------
    (480, 243) float64 ndarray
        Row ``(r * 32 + a) * 3 + c`` gives sample ``(RADII[r], ANGLES[a])`` of
        channel ``c`` from the window flattened as ``[row, col, channel]``
        (9 x 9 x 3).
    """
    k = _bilinear_kernels().reshape(len(RADII) * len(ANGLES), -1)     # (160, 81)
    m = np.zeros((k.shape[0], 3, k.shape[1], 3))
    for c in range(3):
        m[:, c, :, c] = k
    return m.reshape(k.shape[0] * 3, k.shape[1] * 3)


def patches_at(image, rows, cols):
    """The 9 x 9 x 3 windows at some pixels (reflected borders), flattened.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    rows, cols : (n,) int ndarray

    Returns
    -------
    (n, 243) float32 ndarray
    """
    pad = np.pad(image, ((WINDOW, WINDOW), (WINDOW, WINDOW), (0, 0)), mode="reflect")
    d = np.arange(-WINDOW, WINDOW + 1)
    rr = rows[:, None, None] + WINDOW + d[None, :, None]
    cc = cols[:, None, None] + WINDOW + d[None, None, :]
    return pad[rr, cc].reshape(len(rows), -1).astype(np.float32)


def harmonic_kernels(harmonics):
    """Kernels of the Fourier coefficients of every ring.

    Parameters
    ----------
    harmonics : int
        Number of harmonics ``k = 1..harmonics`` (the d.c. term is dropped,
        eq. 13).

    Returns
    -------
    (5, harmonics, 2, 9, 9) float32 ndarray
        Real and imaginary parts of ``Σ_θ x(ρ, θ) e^{-i k θ}`` as window
        weights (the same for each colour channel).
    """
    k = _bilinear_kernels()
    ks = np.arange(1, harmonics + 1)
    cos = np.cos(ks[:, None] * ANGLES[None, :])
    sin = -np.sin(ks[:, None] * ANGLES[None, :])
    re = np.einsum("ka,rayx->rkyx", cos, k)
    im = np.einsum("ka,rayx->rkyx", sin, k)
    return np.stack([re, im], axis=2).astype(np.float32)


def filter_channels(image, kernel):
    """Correlate ``image`` with a 9 x 9 kernel (reflected borders).

    Parameters
    ----------
    image : (H, W) or (H, W, 3) float32 ndarray
    kernel : (9, 9) float32 ndarray
        Weight ``kernel[WINDOW + dy, WINDOW + dx]`` multiplies the pixel at
        offset ``(dx, dy)``.  Only its smallest centred square that holds
        every non-zero weight is applied (a ring of radius 1 needs 5 x 5).

    Returns
    -------
    ndarray of the shape of ``image``, float32
    """
    rows, cols = np.nonzero(kernel)
    half = int(max(np.abs(rows - WINDOW).max(initial=0), np.abs(cols - WINDOW).max(initial=0)))
    kernel = np.ascontiguousarray(kernel[WINDOW - half:WINDOW + half + 1,
                                         WINDOW - half:WINDOW + half + 1])
    return cv2.filter2D(image, cv2.CV_32F, kernel, anchor=(half, half),
                        borderType=cv2.BORDER_REFLECT_101)
