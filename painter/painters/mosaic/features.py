"""What mosaic tiles follow: features (Canny edges, region borders) and the
orientation field from the distance to them (Hausner 2001).

The features are the Canny edges of the luminance blurred by ``sigma``
(OpenCV, L2 gradient; the high threshold is the quantile ``1 - 0.2 edges``
of the Sobel gradient magnitudes of the pixels that are not flat, at least
:data:`MIN_HIGH`, the low one 40 % of it, so ``edges`` in [0, 1] says how much
of the image counts as edge, 0 none), optionally with
the borders of a Felzenszwalb segmentation.  The tile orientation at a pixel
is the direction of the gradient of the distance transform ``D`` of the
features: a tile's sides run parallel and perpendicular to the nearest
feature, so rows of tiles echo the contours.  A square looks the same turned
by 90 degrees, so the field is averaged as the vector ``(cos 4 theta,
sin 4 theta)`` (Gaussian, ``smoothing`` px) and the orientation is a quarter
of its angle, in ``[-45, 45)`` degrees; where there is no feature it is 0.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.ndimage import distance_transform_edt

from ...fields.gradients import luminance
from ...imageio import to_uint8
from ...regions.segmentation import felzenszwalb

__all__ = ["feature_map", "orientation_field", "EDGE_FRACTION", "LOW_RATIO", "MIN_GRADIENT",
           "MIN_HIGH"]

#: At ``edges`` = 1 the high Canny threshold is the gradient magnitude's
#: ``1 - EDGE_FRACTION`` quantile.
EDGE_FRACTION = 0.2
#: Low Canny threshold, as a fraction of the high one.
LOW_RATIO = 0.4
#: Sobel magnitudes (of 8-bit luminance) at most this are flat, left out of the quantile.
MIN_GRADIENT = 8.0
#: The high threshold is at least this (so that noise in a flat photo is no edge).
MIN_HIGH = 24.0


def feature_map(image, *, sigma, edges, region_borders=False):
    """Edge and region-border pixels.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    sigma : float, keyword-only
        Gaussian blur (px) before edge detection.
    edges : float in [0, 1], keyword-only
        How much counts as edge (0: no Canny edges).
    region_borders : bool, keyword-only
        Also the borders between Felzenszwalb regions.

    Returns
    -------
    (H, W) bool ndarray
    """
    h, w = image.shape[:2]
    out = np.zeros((h, w), bool)
    if edges > 0:
        gray = to_uint8(np.clip(luminance(image), 0.0, 1.0))
        if sigma > 0:
            gray = cv2.GaussianBlur(gray, (0, 0), sigmaX=float(sigma), sigmaY=float(sigma),
                                    borderType=cv2.BORDER_REFLECT)
        gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3)
        gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3)
        magnitude = np.hypot(gx, gy)
        varying = magnitude[magnitude > MIN_GRADIENT]
        if varying.size:
            high = max(float(np.quantile(varying, 1.0 - EDGE_FRACTION * float(edges))),
                       MIN_HIGH)
            out |= cv2.Canny(gray, LOW_RATIO * high, high, L2gradient=True) > 0
    if region_borders:
        labels = felzenszwalb(image).labels
        border = np.zeros((h, w), bool)
        border[:, :-1] |= labels[:, :-1] != labels[:, 1:]
        border[:-1, :] |= labels[:-1, :] != labels[1:, :]
        out |= border
    return out


def orientation_field(features, *, smoothing):
    """Tile orientation from the gradient of the features' distance transform.

    Parameters
    ----------
    features : (H, W) bool ndarray
    smoothing : float
        Gaussian sigma (px) of the averaging of ``(cos 4θ, sin 4θ)``.

    Returns
    -------
    angle : (H, W) float32 ndarray
        Radians in ``[-π/4, π/4)``; 0 everywhere if there is no feature.
    distance : (H, W) float32 ndarray
        Euclidean distance (px) to the nearest feature (inf if none).
    """
    h, w = features.shape
    if not features.any():
        return np.zeros((h, w), np.float32), np.full((h, w), np.inf, np.float32)
    # scipy's exact transform: OpenCV's precise one is not the same to the
    # last bit from call to call (parallel rounding).
    distance = distance_transform_edt(~features).astype(np.float32)
    gx = cv2.Sobel(distance, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    gy = cv2.Sobel(distance, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    theta = np.arctan2(gy, gx)
    weight = np.hypot(gx, gy)
    c, s = weight * np.cos(4 * theta), weight * np.sin(4 * theta)
    if smoothing > 0:
        c = cv2.GaussianBlur(c, (0, 0), sigmaX=float(smoothing), borderType=cv2.BORDER_REFLECT)
        s = cv2.GaussianBlur(s, (0, 0), sigmaX=float(smoothing), borderType=cv2.BORDER_REFLECT)
    angle = np.arctan2(s, c) / 4.0
    angle = np.where(angle >= np.pi / 4, angle - np.pi / 2, angle)
    return angle.astype(np.float32), distance.astype(np.float32)
