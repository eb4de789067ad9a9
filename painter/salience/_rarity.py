"""Operator 1 of seed 000 §2.2.1: the rarity of each pixel's circular signal (eqs 6-8)."""

from __future__ import annotations

import cv2
import numpy as np

from ._sampling import WINDOW, filter_channels, patches_at, signal_matrix

__all__ = ["rarity"]

#: Pixels whose signals estimate the eigenmodel (a random subset on big images).
MODEL_SAMPLES = 6000
#: Most eigenvectors kept; they explain at least :data:`EXPLAINED` of the variance.
MAX_COMPONENTS = 16
EXPLAINED = 0.995


def rarity(image, *, rng, samples=MODEL_SAMPLES):
    """Probability that each pixel's neighbourhood is rare in the image.

    An eigenmodel (mean ``µ``, eigenvectors ``U``, eigenvalues ``Λ``) of the
    circular signals ``x(p)`` of the whole image gives every pixel its
    Mahalanobis distance ``d(p)`` (eq. 6, with ``Λ^-1``); a pixel's rarity is
    the share of the total distance held by the pixels no rarer than it
    (eqs 7-8), so the rarest pixel has rarity 1 and a pixel of a texture
    that covers most of the image has a low one.

    The eigenmodel is estimated from ``samples`` random pixels (all of them
    on a small image) and keeps the leading eigenvectors that explain
    :data:`EXPLAINED` of the variance (at most :data:`MAX_COMPONENTS`);
    eigenvalues below 1e-3 of the largest are raised to it, so that
    directions of almost no variance (noise) do not dominate ``d``.  The
    projections of every pixel are 9 x 9 convolutions
    (:mod:`painter.salience._sampling`).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    rng : numpy.random.Generator
        Picks the sample pixels.
    samples : int, optional

    Returns
    -------
    rarity : (H, W) float32 ndarray in [0, 1]
    distance : (H, W) float32 ndarray
        The Mahalanobis distance ``d(p)``.
    """
    h, w = image.shape[:2]
    n = h * w
    if n <= samples:
        idx = np.arange(n)
    else:
        idx = np.sort(rng.choice(n, size=samples, replace=False))
    patches = patches_at(image, idx // w, idx % w).astype(np.float64)       # (s, 243)
    m = signal_matrix()                                                       # (480, 243)
    mean_p = patches.mean(axis=0)
    centred = patches - mean_p
    cov_p = centred.T @ centred / max(1, len(idx) - 1)                        # (243, 243)
    # The signals' covariance M C M^T has rank <= 243: with C + εI = L L^T, its
    # eigenvalues are those of L^T (M^T M) L and its eigenvectors u_k = M L v_k / s_k,
    # so the projection of a window on u_k has the weights M^T M L v_k / s_k.
    gram = m.T @ m
    scale = max(float(np.trace(cov_p)) / len(cov_p), 1e-12)
    chol = np.linalg.cholesky(cov_p + 1e-9 * scale * np.eye(len(cov_p)))
    vals, vecs = np.linalg.eigh(chol.T @ gram @ chol)
    vals, vecs = vals[::-1], vecs[:, ::-1]
    total = float(vals.clip(min=0).sum())
    if total <= 1e-12 or float(np.trace(cov_p)) <= 1e-12:   # flat: nothing is rare
        return np.zeros((h, w), np.float32), np.zeros((h, w), np.float32)
    keep = int(np.searchsorted(np.cumsum(vals.clip(min=0)) / total, EXPLAINED) + 1)
    keep = max(1, min(keep, MAX_COMPONENTS))
    lam = np.maximum(vals[:keep], 1e-3 * vals[0])
    weights = gram @ chol @ vecs[:, :keep] / np.sqrt(np.maximum(vals[:keep], 1e-300))
    weights = weights / np.sqrt(lam)                  # unit variance along each axis
    offsets = mean_p @ weights                                                # (k,)
    size = 2 * WINDOW + 1
    kernels = weights.T.reshape(keep, size, size, 3).astype(np.float32)
    channels = [np.ascontiguousarray(image[..., c]) for c in range(3)]
    d2 = np.zeros((h, w), np.float32)
    for k in range(keep):
        proj = filter_channels(channels[0], kernels[k, :, :, 0])
        cv2.add(proj, filter_channels(channels[1], kernels[k, :, :, 1]), dst=proj)
        cv2.add(proj, filter_channels(channels[2], kernels[k, :, :, 2]), dst=proj)
        cv2.subtract(proj, float(offsets[k]), dst=proj)
        cv2.accumulateSquare(proj, d2)
    d = np.sqrt(d2.astype(np.float64)).ravel()
    order = np.argsort(d, kind="stable")
    cum = np.cumsum(d[order])
    total_d = cum[-1]
    if total_d <= 0:
        return np.zeros((h, w), np.float32), d.reshape(h, w).astype(np.float32)
    # Ties share the cumulative sum of their last member (eq. 7 uses <=).
    sorted_d = d[order]
    last = np.searchsorted(sorted_d, sorted_d, side="right") - 1
    out = np.empty(n, np.float64)
    out[order] = cum[last] / total_d
    return out.reshape(h, w).astype(np.float32), d.reshape(h, w).astype(np.float32)
