"""The energy of a painting (Hertzmann's paint by relaxation; seed 000 §2.1 eqs 1-4).

Hertzmann ("Paint by relaxation", CGI 2001; the survey, seed 001) judges a
painting ``P`` of a source image ``G`` by a weighted sum::

    E_app  = ω1 · Σ_p w_app(p) · |P(p) - G(p)|        (eq 1; |·| the Euclidean
                                                       RGB distance, 0-255)
    E_area = ω2 · Σ_S Area(S)                          (eq 2: the paint used)
    E_nstr = ω3 · (number of strokes)                  (eq 3)
    E_cov  = ω4 · (number of unpainted pixels)         (eq 4)

``w_app`` in [0, 1] says how much detail each pixel deserves.  Hertzmann
starts it from a binary edge image; :func:`default_weights` makes it
``flat + (1 - flat) · edges`` from the Sobel magnitude of the lightly blurred
source, so flat areas may be painted loosely.  A pixel is unpainted where the
strokes over it have a combined opacity below one half.  A stroke's area is
its brush's footprint: ``π r² + 2 r · L`` for a centre line of length ``L``
(the control polygon's).

Everything here works on whole arrays or crops of them, so a change to one
stroke is scored on the pixels it can touch (:mod:`.relax`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import PainterError
from ...fields.gradients import blur, luminance, sobel_gradients

__all__ = ["EnergyWeights", "default_weights", "check_weights", "appearance_map",
           "uncovered", "stroke_area"]


@dataclass(frozen=True)
class EnergyWeights:
    """ω1..ω4 of eqs 1-4 (see the module docstring)."""

    appearance: float
    area: float
    strokes: float
    coverage: float


def default_weights(image, *, flat=0.2):
    """Hertzmann's w_app from the image's edges.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    flat : float
        Weight of a pixel far from any edge, in [0, 1].

    Returns
    -------
    (H, W) float32 ndarray in [flat, 1]
        ``flat + (1 - flat) · min(1, |∇Y| / m)`` with ``|∇Y|`` the Sobel
        magnitude of the luminance blurred by σ = 1 and ``m`` its 90th
        percentile, so about a tenth of the image counts as full edge.
    """
    gx, gy = sobel_gradients(luminance(blur(image, 1.0)))
    mag = np.hypot(gx, gy)
    top = float(np.percentile(mag, 90))
    edges = np.clip(mag / top, 0.0, 1.0) if top > 0 else np.zeros_like(mag)
    return (flat + (1.0 - flat) * edges).astype(np.float32)


def check_weights(weights, shape):
    """A user's weight image: (H, W) floats in [0, 1] of the image's size.

    Raises
    ------
    PainterError
        (a ValueError too) naming ``weights``.
    """
    arr = np.asarray(weights)
    if arr.shape != tuple(shape):
        raise _WeightsError(f"weights must have shape {tuple(shape)} (the image's), got "
                            f"{arr.shape}")
    if not np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.complexfloating):
        raise _WeightsError(f"weights must be numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float32)
    if not np.all(np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
        raise _WeightsError("weights must lie in [0, 1], got values in "
                            f"[{float(np.nanmin(arr))}, {float(np.nanmax(arr))}]")
    return arr


class _WeightsError(PainterError, ValueError):
    """A weight image that cannot be used."""

    field = "weights"


def appearance_map(canvas, target, weights):
    """Per-pixel ``w_app · |P - G|`` on the 0-255 scale (eq 1 before ω1 and the sum).

    Parameters
    ----------
    canvas, target : (h, w, 3) float32 ndarray
    weights : (h, w) float32 ndarray

    Returns
    -------
    (h, w) float64 ndarray
    """
    d = canvas.astype(np.float64) - target
    return 255.0 * weights * np.sqrt(np.einsum("...c,...c->...", d, d))


def uncovered(alpha):
    """Pixels with less than half a coat of paint (eq 4's unpainted pixels)."""
    return alpha < 0.5


def stroke_area(points, radius):
    """Footprint of one stroke: ``π r² + 2 r · (length of its control polygon)``."""
    if len(points) > 1:
        length = float(np.hypot(*np.diff(points.astype(np.float64), axis=0).T).sum())
    else:
        length = 0.0
    return float(np.pi * radius * radius + 2.0 * radius * length)
