"""Feathered region borders: a blend band of a given width across every border.

Region styles meet at hard seams: each region keeps its style up to the last
pixel, and strokes are clipped at the border (Kagaya §5.4.1).  A feather of
``width`` pixels softens both:

* the per-pixel style planes are averaged over a ``k x k`` box (``k`` the odd
  window :func:`feather_window` gives, about ``width + 1``), but only in the
  *band*, the pixels whose window holds more than one region, so a step
  between two styles becomes a linear ramp about ``width`` pixels wide and
  every pixel outside the band keeps its value exactly
  (:func:`feather_planes`);
* strokes may paint anywhere in the band, whichever side their seed is on
  (:func:`feather_band`, the renderer's ``clip_open``), so the two regions'
  strokes overlap there instead of ending on one line.

A width of 0 changes nothing: no band, the same values, the same bytes.
"""

from __future__ import annotations

import numbers

import cv2
import numpy as np

from .maps import RegionError

__all__ = ["MAX_FEATHER", "check_feather", "feather_band", "feather_planes", "feather_window"]

#: Largest feather width in pixels.
MAX_FEATHER = 256


def check_feather(width):
    """Return ``width`` as an int in ``[0, MAX_FEATHER]``.

    Raises
    ------
    RegionError
        (a ValueError) naming the bad value.
    """
    if isinstance(width, bool) or not isinstance(width, numbers.Real) \
            or not float(width).is_integer() or not 0 <= width <= MAX_FEATHER:
        raise RegionError(f"feather must be a whole number of pixels in [0, {MAX_FEATHER}], "
                          f"got {width!r}")
    return int(width)


def feather_window(width):
    """The odd box size ``k`` of a feather of ``width`` px (1 for no feather).

    A step smoothed by a box of ``k`` pixels changes over ``k - 1`` pixels,
    so ``k = 2 * round(width / 2) + 1`` blends over ``width`` pixels for an
    even width and ``width + 1`` for an odd one.

    Examples
    --------
    >>> [feather_window(w) for w in (0, 1, 2, 5, 8)]
    [1, 3, 3, 7, 9]
    """
    width = check_feather(width)
    return 2 * int(width / 2 + 0.5) + 1 if width else 1


def feather_band(labels, width):
    """Pixels within the blend band of a feather: their window holds two regions.

    Parameters
    ----------
    labels : (H, W) int ndarray
        Region ids (below 2**24).  Not modified.
    width : int
        Feather width in pixels, ``>= 0``.

    Returns
    -------
    band : (H, W) bool ndarray
        All False for ``width`` 0 or a single region.
    """
    labels = np.asarray(labels)
    if labels.ndim != 2 or labels.size == 0 or not np.issubdtype(labels.dtype, np.integer):
        raise RegionError(f"labels must be a non-empty (H, W) integer array, got "
                          f"{labels.dtype} array of shape {labels.shape}")
    k = feather_window(width)
    if k == 1:
        return np.zeros(labels.shape, bool)
    as_float = labels.astype(np.float32)       # exact for ids below 2**24
    kernel = np.ones((k, k), np.uint8)
    high = cv2.dilate(as_float, kernel, borderType=cv2.BORDER_REPLICATE)
    low = cv2.erode(as_float, kernel, borderType=cv2.BORDER_REPLICATE)
    return high != low


def feather_planes(planes, labels, width):
    """Blend per-pixel values over the band of a feather of ``width`` px.

    Parameters
    ----------
    planes : dict of str to float or (H, W) float32 ndarray
        The values to feather (e.g. a :class:`~painter.style.propagation.StyleMap`'s
        numeric fields); scalars are left as they are.  Not modified.
    labels : (H, W) int ndarray
        Region ids at the planes' size.
    width : int
        Feather width in pixels; 0 returns ``planes`` unchanged (a copy of
        the dict, the same arrays).

    Returns
    -------
    dict of str to float or (H, W) float32 ndarray
        Inside the band each plane is its ``k x k`` box mean (edges
        replicated); outside it, the values given, bit for bit.
    """
    band = feather_band(labels, width)
    out = dict(planes)
    if not band.any():
        return out
    k = feather_window(width)
    for name, plane in planes.items():
        if np.isscalar(plane):
            continue
        plane = np.asarray(plane, np.float32)
        if plane.shape != band.shape:
            raise RegionError(f"plane {name!r} has shape {plane.shape}, the labels "
                              f"{band.shape}")
        smooth = cv2.blur(plane, (k, k), borderType=cv2.BORDER_REPLICATE)
        out[name] = np.where(band, smooth, plane).astype(np.float32)
    return out
