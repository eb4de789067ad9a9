"""Line integral convolution of tensor edge fields, for field previews.

Line integral convolution (Cabral & Leedom 1993) smears a white-noise
texture along the streamlines of a field, so the result is streaky along the
flow and noisy across it.  A tensor field's major eigenvectors have no
orientation (v and -v are the same eigenvector); each streamline therefore
picks the sign that continues its previous step, as Zhang et al. (2007) do
for tensor field visualisation.

The kernel is a numba loop (rows in parallel): from each pixel a streamline
is followed ``length // 2`` unit steps forward and backward (Euler steps,
direction of the nearest pixel, noise sampled bilinearly), weighted by a
Hann window; a streamline stops at the image border and where the field
vanishes.  The output is contrast-stretched for display.
"""

from __future__ import annotations

import math
import numbers

import cv2
import numba
import numpy as np

from ..imageio import check_image, resized_shape
from ..rng import check_random_state, check_seed
from .tensor import EdgeField

__all__ = ["field_preview", "line_integral_convolution"]


@numba.njit(cache=True, nogil=True, parallel=True, fastmath=True)
def _lic(dir_x, dir_y, noise, half, out):
    # Rows in parallel; within a row all 2W streamlines (forward and
    # backward from every pixel) advance in lockstep, one step per sweep, so
    # that the independent streamlines overlap in the CPU instead of one
    # long chain of dependent loads per pixel.
    h, w = noise.shape
    weights = np.empty(half + 1, np.float32)
    for k in range(half + 1):
        weights[k] = 0.5 * (1.0 + math.cos(math.pi * k / (half + 1)))
    # Positions stay below the last pixel so that int(x) + 1 is in range
    # (the caller guarantees h, w >= 2).
    x_max = np.float32(w - 1.001)
    y_max = np.float32(h - 1.001)
    for r in numba.prange(h):
        xs = np.empty(2 * w, np.float32)
        ys = np.empty(2 * w, np.float32)
        sx = np.empty(2 * w, np.float32)
        sy = np.empty(2 * w, np.float32)
        alive = np.empty(2 * w, np.bool_)
        total = np.empty(w, np.float32)
        wsum = np.empty(w, np.float32)
        for c in range(w):
            dx0 = dir_x[r, c]
            dy0 = dir_y[r, c]
            defined = dx0 != 0.0 or dy0 != 0.0
            total[c] = weights[0] * noise[r, c]
            wsum[c] = weights[0]
            for side in range(2):
                i = 2 * c + side
                xs[i] = c
                ys[i] = r
                sx[i] = dx0 if side == 0 else -dx0
                sy[i] = dy0 if side == 0 else -dy0
                alive[i] = defined
        for k in range(1, half + 1):
            wk = weights[k]
            for i in range(2 * w):
                if not alive[i]:
                    continue
                dx = sx[i]
                dy = sy[i]
                x = xs[i] + dx
                y = ys[i] + dy
                if not (x >= 0.0 and y >= 0.0 and x <= x_max and y <= y_max):
                    alive[i] = False
                    continue
                x0 = int(x)
                y0 = int(y)
                x1 = x0 + 1
                y1 = y0 + 1
                fx = x - x0
                fy = y - y0
                n00 = noise[y0, x0]
                n01 = noise[y0, x1]
                n10 = noise[y1, x0]
                n11 = noise[y1, x1]
                value = n00 + fx * (n01 - n00) + fy * (n10 - n00 + fx * (n11 - n10 - n01 + n00))
                c = i >> 1
                total[c] += wk * value
                wsum[c] += wk
                col = x1 if fx >= 0.5 else x0
                row = y1 if fy >= 0.5 else y0
                ndx = dir_x[row, col]
                ndy = dir_y[row, col]
                if ndx == 0.0 and ndy == 0.0:
                    alive[i] = False
                # Eigenvectors have no sign: continue the previous step.
                if ndx * dx + ndy * dy < 0.0:
                    ndx = -ndx
                    ndy = -ndy
                xs[i] = x
                ys[i] = y
                sx[i] = ndx
                sy[i] = ndy
        for c in range(w):
            out[r, c] = total[c] / wsum[c]


@numba.njit(cache=True, nogil=True, parallel=True)
def _unit_directions(tensor, dir_x, dir_y):
    # Major eigenvector of [[a, b], [b, -a]] by the half-angle formulas, as
    # EdgeField.directions (0 where the tensor vanishes).
    h, w = dir_x.shape
    for r in numba.prange(h):
        for c in range(w):
            a = tensor[r, c, 0]
            b = tensor[r, c, 1]
            mag = math.sqrt(a * a + b * b)
            if mag > 1e-12:
                cos_t = a / mag
                dx = math.sqrt(min(max(0.5 * (1.0 + cos_t), 0.0), 1.0))
                dy = math.sqrt(min(max(0.5 * (1.0 - cos_t), 0.0), 1.0))
                dir_x[r, c] = dx
                dir_y[r, c] = -dy if b < 0.0 else dy
            else:
                dir_x[r, c] = 0.0
                dir_y[r, c] = 0.0


def _tensor(field):
    tensor = field.tensor if isinstance(field, EdgeField) else np.asarray(field)
    if tensor.ndim != 3 or tensor.shape[2] != 2 or tensor.size == 0:
        raise ValueError(f"field must be an EdgeField or an (H, W, 2) array, got shape "
                         f"{tensor.shape}")
    return np.asarray(tensor, np.float32)


def line_integral_convolution(field, *, length=15, seed=0, noise=None):
    """LIC texture of the major eigenvector field.

    Parameters
    ----------
    field : EdgeField or (H, W, 2) float ndarray
        Tensor components ``(µ cos θ, µ sin θ)``.
    length : int, optional
        Streamline length in pixels (``length // 2`` steps each way, >= 1).
    seed : int, optional
        Seed of the white noise, >= 0 (ignored when ``noise`` is given).
    noise : (H, W) float ndarray, optional
        Input texture; default uniform white noise in [0, 1).

    Returns
    -------
    (H, W) float32 ndarray in [0, 1]
        The convolved texture, stretched so that its mean maps to 0.5 and
        ±2.5 standard deviations to 0 and 1 (clipped).  Pixels where the
        field vanishes have no streamline and are set to 0.5.
    """
    tensor = _tensor(field)
    if isinstance(length, bool) or not isinstance(length, numbers.Integral) or length < 2:
        raise ValueError(f"length must be an integer >= 2, got {length!r}")
    h, w = tensor.shape[:2]
    if noise is None:
        noise = check_random_state(check_seed(seed)).random((h, w), dtype=np.float32)
    else:
        noise = np.asarray(noise, np.float32)
        if noise.shape != (h, w):
            raise ValueError(f"noise has shape {noise.shape}, expected {(h, w)}")
        if not np.isfinite(noise).all():
            raise ValueError("noise must be finite")
    if not np.isfinite(tensor).all():
        raise ValueError("field must be finite")
    dir_x = np.empty((h, w), np.float32)
    dir_y = np.empty((h, w), np.float32)
    _unit_directions(np.ascontiguousarray(tensor), dir_x, dir_y)
    defined = (dir_x != 0) | (dir_y != 0)
    noise = np.ascontiguousarray(noise)
    if h < 2 or w < 2:
        # The kernel needs two pixels each way for bilinear sampling.
        pad = ((0, max(0, 2 - h)), (0, max(0, 2 - w)))
        dir_x, dir_y, noise = (np.pad(a, pad, mode="edge") for a in (dir_x, dir_y, noise))
    out = np.empty(dir_x.shape, np.float32)
    _lic(dir_x, dir_y, noise, int(length) // 2, out)
    out = out[:h, :w]
    if defined.any():
        values = out[defined]
        mean = float(values.mean())
        std = float(values.std())
        if std > 0:
            out = (out - mean) * np.float32(0.2 / std) + np.float32(0.5)
        else:
            out = np.full_like(out, 0.5)
        out[~defined] = 0.5
        np.clip(out, 0.0, 1.0, out=out)
    else:
        out[:] = 0.5
    return out.astype(np.float32, copy=False)


def field_preview(image, field, *, max_size=512, alpha=0.6, length=15, seed=0):
    """The LIC texture of a field blended over the photo, at preview size.

    The photo and the tensor field are reduced with area averaging (tensor
    components average correctly) so the longest side is at most
    ``max_size``; the LIC texture is computed at that size and blended
    linearly: ``(1 - alpha) photo + alpha lic``.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].
    field : EdgeField or (H, W, 2) ndarray
        Field over the same image.
    max_size : int, optional
    alpha : float in [0, 1], optional
        Opacity of the LIC texture.
    length, seed
        As for :func:`line_integral_convolution`.

    Returns
    -------
    (h, w, 3) float32 ndarray in [0, 1]
    """
    image = check_image(image)
    tensor = _tensor(field)
    if tensor.shape[:2] != image.shape[:2]:
        raise ValueError(f"field has shape {tensor.shape[:2]}, image {image.shape[:2]}")
    small_h, small_w = resized_shape(image.shape[:2], max_size)
    alpha = float(alpha)
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must lie in [0, 1], got {alpha!r}")
    if (small_h, small_w) != image.shape[:2]:
        size = (small_w, small_h)
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
        tensor = cv2.resize(tensor, size, interpolation=cv2.INTER_AREA)
    lic = line_integral_convolution(tensor, length=length, seed=seed)
    out = image * np.float32(1.0 - alpha) + lic[..., None] * np.float32(alpha)
    return np.clip(out, 0.0, 1.0).astype(np.float32, copy=False)
