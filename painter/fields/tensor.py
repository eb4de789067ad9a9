"""The tensor edge field: edge tensors of a reference, strong edges propagated.

The edge field follows Kagaya (seed 002, §4.2, eqs 4.15-4.18), itself after
Hays & Essa and Zhang et al.:

1. Sobel gradients ``(G_x, G_y)`` of the luminance of a blurred reference.
2. A symmetric, traceless tensor per pixel (eqs 4.15-4.17)::

       µ = |G| = sqrt(G_x² + G_y²)        (the extracted eq 4.15 lost its root;
                                             we use the gradient magnitude)
       θ = 2 (atan2(G_y, G_x) + π/2)
       T = µ [[cos θ, sin θ], [sin θ, -cos θ]]

   stored as its two independent components ``(µ cos θ, µ sin θ)``.  Its major
   eigenvector, at angle θ/2, is perpendicular to the gradient: along edges.
3. Strong edges (magnitude at or above a quantile) stay fixed and are
   propagated into weak areas by the discrete Laplace equation of eq 4.18,
   solved in bulk by a cascadic multigrid (coarse-to-fine Jacobi) with
   OpenCV filters, never per pixel in Python.

Tensor components diffuse smoothly where a vector field would create extra
singularities (seed 002, Fig 4.2): opposite vectors v and -v give the same
tensor.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .diffusion import diffuse
from .gradients import blur, edge_tensor, luminance, sobel_gradients

__all__ = ['EdgeField', 'edge_field']


def _group_quantile(values, labels, where, q):
    """Per-pixel map of the ``q`` quantile of ``values[where]`` within each label."""
    labels = np.asarray(labels)
    _, inverse = np.unique(labels, return_inverse=True)
    inverse = inverse.reshape(labels.shape)
    groups = inverse[where]
    vals = values[where]
    order = np.lexsort((vals, groups))
    counts = np.bincount(groups, minlength=inverse.max() + 1)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pick = starts + np.floor(q * np.maximum(counts - 1, 0)).astype(np.int64)
    level = np.full(len(counts), np.inf, np.float32)
    has = counts > 0
    level[has] = vals[order][pick[has]]
    return level[inverse]


@dataclass(frozen=True)
class EdgeField:
    """A tensor edge field over an image.

    Attributes
    ----------
    tensor : (H, W, 2) float32 ndarray
        ``(µ cos θ, µ sin θ)`` per pixel; the full tensor is
        ``[[a, b], [b, -a]]``.
    strong : (H, W) bool ndarray
        Pixels that were kept fixed during propagation.
    """

    tensor: np.ndarray
    strong: np.ndarray

    @property
    def shape(self):
        return self.tensor.shape[:2]

    def strength(self):
        """(H, W) float32: the tensor magnitude µ (0 at degenerate points)."""
        a, b = self.tensor[..., 0], self.tensor[..., 1]
        return np.sqrt(a * a + b * b)

    def angle(self):
        """(H, W) float32: angle θ/2 of the major eigenvector, degrees in (-90, 90]."""
        return np.degrees(0.5 * np.arctan2(self.tensor[..., 1], self.tensor[..., 0]))

    def directions(self):
        """Unit major eigenvectors, zero where the field vanishes.

        Returns
        -------
        (H, W, 2) float32 ndarray
            ``(dx, dy)`` per pixel (x along columns, y along rows).
        """
        a, b = self.tensor[..., 0], self.tensor[..., 1]
        mag = np.sqrt(a * a + b * b)
        # Half-angle formulas: cos(θ/2) = sqrt((1 + cos θ)/2), sign from sin θ.
        cos_t = np.divide(a, mag, out=np.ones_like(a), where=mag > 0)
        dx = np.sqrt(np.clip((1.0 + cos_t) * 0.5, 0.0, 1.0))
        dy = np.sqrt(np.clip((1.0 - cos_t) * 0.5, 0.0, 1.0)) * np.where(b < 0, -1.0, 1.0)
        out = np.stack([dx, dy], axis=-1).astype(np.float32)
        out[mag <= 1e-12] = 0.0
        return out


def edge_field(image, *, sigma=2.0, strong_quantile=0.75, min_strength=1e-3,
               iterations=25, propagate=True, scale=1.0, labels=None):
    """Tensor edge field of an image, with strong edges propagated.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB image in [0, 1].
    sigma : float, optional
        Gaussian blur applied before the gradients (0 for none).
    strong_quantile : float, optional
        Pixels whose gradient magnitude is at or above this quantile (and above
        ``min_strength``) are strong and stay fixed; the rest are filled by
        diffusion.  1.0 keeps only the maximum, 0.0 keeps every pixel with
        magnitude above ``min_strength`` (no propagation).
    min_strength : float, optional
        Gradient magnitude (intensity per pixel) below which a pixel never
        counts as strong; a flat image has no strong pixels and a zero field.
    iterations : int, optional
        Jacobi sweeps per multigrid level.
    propagate : bool, optional
        If false, return the raw local tensor field (Litwinowicz/Hertzmann).
    scale : float, optional
        Compute the field on the image resized by this factor (<= 1) and
        interpolate the tensor back to full size.  Fields of heavily blurred
        references lose nothing at a lower resolution; ``sigma`` is given in
        full-resolution pixels.
    labels : (H, W) int ndarray, optional
        Region map: the strong-edge quantile is taken within each region, so
        that a region's strong edges do not depend on its neighbours'
        contrast.

    Returns
    -------
    EdgeField
    """
    if not 0.0 <= strong_quantile <= 1.0:
        raise ValueError(f"strong_quantile must lie in [0, 1], got {strong_quantile!r}")
    if not 0.0 < scale <= 1.0:
        raise ValueError(f"scale must lie in (0, 1], got {scale!r}")
    image = np.asarray(image, np.float32)
    h, w = image.shape[:2]
    small = (max(1, round(w * scale)), max(1, round(h * scale)))
    if scale < 1.0 and small != (w, h):
        reduced = cv2.resize(image, small, interpolation=cv2.INTER_AREA)
        small_labels = None if labels is None else cv2.resize(
            np.asarray(labels, np.int32), small, interpolation=cv2.INTER_NEAREST)
        field = edge_field(reduced, sigma=sigma * small[0] / w, strong_quantile=strong_quantile,
                           min_strength=min_strength * w / small[0], iterations=iterations,
                           propagate=propagate, labels=small_labels)
        tensor = cv2.resize(field.tensor, (w, h), interpolation=cv2.INTER_LINEAR)
        strong = cv2.resize(field.strong.astype(np.uint8), (w, h),
                            interpolation=cv2.INTER_NEAREST).astype(bool)
        return EdgeField(tensor=tensor.astype(np.float32), strong=strong)
    gray = blur(luminance(image), sigma)
    gx, gy = sobel_gradients(gray)
    tensor = edge_tensor(gx, gy)
    mag = np.sqrt(gx * gx + gy * gy)
    candidates = mag > min_strength
    if not propagate:
        return EdgeField(tensor=np.where(candidates[..., None], tensor, 0).astype(np.float32),
                         strong=candidates)
    if not candidates.any():
        strong = candidates
    elif labels is None:
        strong = candidates & (mag >= np.quantile(mag[candidates], strong_quantile))
    else:
        strong = candidates & (mag >= _group_quantile(mag, labels, candidates, strong_quantile))
    filled = diffuse(tensor, strong, iterations=iterations)
    return EdgeField(tensor=filled.astype(np.float32), strong=strong)
