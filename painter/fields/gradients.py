"""Image gradients: luminance, Gaussian blur and Sobel derivatives.

The first stage of every field: the layer's reference is blurred
(:func:`blur`), reduced to Rec. 601 luminance (:func:`luminance`) and
differentiated with 3x3 Sobel kernels (:func:`sobel_gradients`).
:func:`edge_tensor` turns a gradient into the symmetric, traceless tensor of
Kagaya's eqs 4.15-4.17, whose major eigenvector runs along edges; the same
tensor of the raw gradient gives Hertzmann's stroke directions.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ['luminance', 'blur', 'sobel_gradients', 'edge_tensor']


_LUMA = np.array([0.299, 0.587, 0.114], np.float32)


def luminance(image):
    """Rec. 601 luminance of an RGB image.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray

    Returns
    -------
    (H, W) float32 ndarray
    """
    image = np.asarray(image, dtype=np.float32)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image must have shape (H, W, 3), got {image.shape}")
    return image @ _LUMA


def blur(image, sigma):
    """Gaussian blur with standard deviation ``sigma`` pixels (0 = copy).

    Parameters
    ----------
    image : (H, W) or (H, W, C) float32 ndarray
    sigma : float

    Returns
    -------
    ndarray of the same shape and dtype float32.
    """
    image = np.asarray(image, dtype=np.float32)
    if sigma < 0 or not np.isfinite(sigma):
        raise ValueError(f"sigma must be a non-negative number, got {sigma!r}")
    if sigma == 0:
        return image.copy()
    return cv2.GaussianBlur(image, (0, 0), sigmaX=float(sigma), sigmaY=float(sigma),
                            borderType=cv2.BORDER_REFLECT)


def sobel_gradients(gray):
    """3x3 Sobel derivatives, scaled to units of intensity per pixel.

    Parameters
    ----------
    gray : (H, W) float32 ndarray

    Returns
    -------
    gx, gy : (H, W) float32 ndarray
        Derivatives along x (columns) and y (rows).
    """
    gray = np.asarray(gray, dtype=np.float32)
    gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3, scale=0.125, borderType=cv2.BORDER_REFLECT)
    gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3, scale=0.125, borderType=cv2.BORDER_REFLECT)
    return gx, gy


def edge_tensor(gx, gy):
    """Edge tensor of eqs 4.15-4.17 as its components ``(µ cos θ, µ sin θ)``.

    Computed without trigonometry: with α = atan2(G_y, G_x),
    cos θ = -cos 2α = (G_y² - G_x²)/|G|² and sin θ = -sin 2α = -2 G_x G_y/|G|².

    Parameters
    ----------
    gx, gy : (H, W) float32 ndarray

    Returns
    -------
    (H, W, 2) float32 ndarray
    """
    gx = np.asarray(gx, np.float32)
    gy = np.asarray(gy, np.float32)
    mag = np.sqrt(gx * gx + gy * gy)
    inv = np.divide(1.0, mag, out=np.zeros_like(mag), where=mag > 0)
    return np.stack([(gy * gy - gx * gx) * inv, -2.0 * gx * gy * inv], axis=-1)
