"""Analysis fields: gradients, the tensor edge field and its propagation.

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

from .imageio import resize_area

__all__ = ["EdgeField", "luminance", "sobel_gradients", "edge_tensor", "diffuse",
           "edge_field", "blur"]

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


_JACOBI = np.array([[0, 0.25, 0], [0.25, 0, 0.25], [0, 0.25, 0]], np.float32)


def _jacobi(values, fixed_values, fixed, iterations):
    for _ in range(iterations):
        values = cv2.filter2D(values, -1, _JACOBI, borderType=cv2.BORDER_REPLICATE)
        np.copyto(values, fixed_values, where=fixed)
    return values


def diffuse(values, fixed, *, iterations=40, min_size=16, full_sweeps=None,
            smooth_size=None):
    """Fill unfixed pixels by solving the discrete Laplace equation.

    Pixels where ``fixed`` is true keep their values (Dirichlet sources); the
    rest satisfy ``Δu = 0`` (the steady state of eq 4.18 / eq 4.4) with
    zero-flux image borders.  Solved by a cascadic multigrid: a pyramid of
    source-weighted averages (push-pull) gives the coarsest solution, which is
    refined level by level with Jacobi sweeps.

    Parameters
    ----------
    values : (H, W) or (H, W, C) float32 ndarray
        Values at the fixed pixels (others are ignored).
    fixed : (H, W) bool ndarray
    iterations : int, optional
        Jacobi sweeps per level up to 128 px; the coarsest level gets four
        times as many, and finer levels proportionally fewer (a cascadic
        multigrid needs fewer sweeps where the start is already smooth).
    min_size : int, optional
        Side length at which the pyramid stops.
    full_sweeps : int, optional
        Sweeps at every level regardless of size (for a close-to-exact
        solve, e.g. in tests against a direct sparse solution).
    smooth_size : int, optional
        Levels larger than this side length are only interpolated from the
        level below (sources re-imposed), without sweeps: for fields known
        to be smooth between large sources, such as propagated styles.

    Returns
    -------
    ndarray of the shape of ``values``, float32.  All zeros if nothing is
    fixed.
    """
    values = np.asarray(values, np.float32)
    fixed = np.asarray(fixed, bool)
    if fixed.shape != values.shape[:2]:
        raise ValueError(f"fixed has shape {fixed.shape}, expected {values.shape[:2]}")
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    squeeze = values.ndim == 2
    if squeeze:
        values = values[..., None]
    if not fixed.any():
        out = np.zeros_like(values)
        return out[..., 0] if squeeze else out
    weight = fixed.astype(np.float32)
    # Push: pyramid of source-weighted values and weights.
    levels = [(values * weight[..., None], weight)]
    while min(levels[-1][1].shape) > min_size:
        wv, w = levels[-1]
        h, wd = w.shape
        size = ((wd + 1) // 2, (h + 1) // 2)
        # An odd side halves inexactly, where OpenCV's area resampling takes
        # at most four channels: resize_area takes any number.
        levels.append((resize_area(wv, size), resize_area(w, size)))
    # Pull: solve coarse to fine, sources fixed at each level.
    solution = None
    finest = len(levels) - 1
    for depth, (wv, w) in enumerate(reversed(levels)):
        if depth == finest:
            known, src = fixed, values
        else:
            known = w > 1e-6
            src = wv / np.maximum(w, 1e-6)[..., None]
        if solution is None:
            mean = src[known].mean(axis=0)
            solution = np.broadcast_to(mean, src.shape).astype(np.float32).copy()
            sweeps = iterations * 4
        else:
            solution = cv2.resize(solution, (w.shape[1], w.shape[0]),
                                  interpolation=cv2.INTER_LINEAR)
            if solution.ndim == 2:
                solution = solution[..., None]
            side = max(w.shape)
            sweeps = iterations if side <= 128 else max(2, iterations * 128 // side)
            if smooth_size is not None and side > smooth_size:
                sweeps = 0
        if full_sweeps is not None:
            sweeps = full_sweeps
        np.copyto(solution, src, where=known[..., None])
        if sweeps:
            solution = _jacobi_channels(solution, src, known, sweeps)
    return solution[..., 0] if squeeze else solution


def _jacobi_channels(solution, src, known, sweeps):
    # cv2.filter2D handles up to 4 channels at once; keep a trailing axis.
    c = solution.shape[2]
    if c == 1:
        out = _jacobi(solution[..., 0], src[..., 0], known, sweeps)
        return out[..., None]
    if c <= 4:
        return _jacobi(solution, src, np.repeat(known[..., None], c, axis=2), sweeps)
    return np.concatenate([_jacobi_channels(solution[..., i:i + 4], src[..., i:i + 4], known,
                                            sweeps) for i in range(0, c, 4)], axis=2)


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
        """(H, W) float32: angle θ/2 of the major eigenvector, radians in (-π/2, π/2]."""
        return 0.5 * np.arctan2(self.tensor[..., 1], self.tensor[..., 0])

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
