"""The orientation map of seed 004 §4: 56 directional templates.

Angles are degrees in [0, 180), measured clockwise from the vertical on the
screen: 0 is a vertical edge, 45 runs from lower left to upper right ("/"),
90 is horizontal, 135 runs from upper left to lower right ("\\").  A stroke
at angle ``t`` runs along ``(x, y) = (sin t, -cos t)``.

The templates (:func:`directional_templates`)
---------------------------------------------
The paper gives 56 binary 9 x 9 templates, seven for each of the eight
directions ``0, 22.5, ..., 157.5``, and shows those of 0 (seven vertical
lines) and 22.5 degrees (Fig. 3), but not how they are drawn.  Ours: the
seven templates of a direction are lines of that direction placed at the
seven positions ``n = -3 .. 3`` of the window, the way Fig. 3's first row
shows seven vertical lines side by side, three pixels thick like the edges
of ``B`` they are matched with.  A line steeper than horizontal-ish (0,
22.5, 45, 135, 157.5 degrees) is first drawn one pixel wide, crossing the
window's middle row at column ``4 + n``, one pixel per row at column
``round(4 + n - v tan t)`` for row offset ``v``; a flatter one (67.5, 90,
112.5) crosses the middle column at row ``4 + n``, one pixel per column;
then it is dilated by a 3 x 3 square, the same thickening as the edges'.
(One-pixel lines inside a three-pixel edge all score alike: they tie far
more often and recover the 16 orientations of straight edges less often,
81 % of the edge pixels against 88 % on our synthetic lines.)

Matching.  The similarity of template ``T`` at an edge pixel is the number
of the 81 window pixels where ``T`` and ``B`` agree, which is
``81 - |T| - |B_window| + 2 (T * B)``: ``|B_window|`` is the same for every
template, so ranking the templates needs only ``2 (T * B) - |T|``, 56
correlations of the binary image (``cv2.filter2D``, outside the image
counts as background).  An edge pixel's orientation is the mean of the
angles of the two most similar templates, on the half circle (0 and 157.5
average to 168.75, as in the paper's Fig. 4b): one of 16 angles, multiples
of 11.25 degrees.  Ties, frequent in a binary window, are not broken by
template order (which would favour one side): when several templates share
the highest similarity their angles are averaged; when one template is best
and several share the second value, it is averaged with all of them; the
mean (of the doubled angles) is then rounded to the nearest of the 16
orientations.  Without ties this is exactly the paper's rule.

Pixels off the edges take the orientations of the nearest edge pixel above,
below, left and right of them (where there is one), weighted by the inverse
of their distance; the weighted mean is taken of the doubled angles
(``cos 2t, sin 2t``), the mean of orientations on the half circle.  A pixel
with no edge pixel in any of the four directions takes the orientation of
its nearest edge pixel; an image without edges is vertical (0) everywhere.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

__all__ = ["DIRECTIONS", "OFFSETS", "directional_templates", "edge_orientations",
           "orientation_map"]

#: The eight template directions, degrees.
DIRECTIONS = np.arange(8) * 22.5
#: The seven template positions per direction.
OFFSETS = np.arange(-3, 4)
_SIZE = 9
#: Spacing of the 16 orientations an edge pixel can take, degrees.
_STEP = 11.25
_HALF = 4


def directional_templates():
    """The 56 binary 9 x 9 templates (see the module docstring).

    Returns
    -------
    templates : (56, 9, 9) uint8 ndarray of 0 and 1
        ``templates[7 * a + (n + 3)]`` is direction ``DIRECTIONS[a]`` at
        position ``n``; indexed ``[row, col]``.
    angles : (56,) float64 ndarray
        Each template's direction in degrees.
    offsets : (56,) int64 ndarray
        Each template's position ``n``.
    """
    out = np.zeros((len(DIRECTIONS) * len(OFFSETS), _SIZE, _SIZE), np.uint8)
    v = np.arange(-_HALF, _HALF + 1)
    for a, t in enumerate(np.radians(DIRECTIONS)):
        for m, n in enumerate(OFFSETS):
            tpl = out[a * len(OFFSETS) + m]
            if abs(np.cos(t)) >= abs(np.sin(t)) - 1e-9:
                # One pixel per row: x = n - y tan t (y grows downward).
                cols = np.floor(_HALF + n - v * np.tan(t) + 0.5 + 1e-9).astype(int)
                keep = (cols >= 0) & (cols < _SIZE)
                tpl[(v + _HALF)[keep], cols[keep]] = 1
            else:
                # One pixel per column: y = n - x cot t.
                rows = np.floor(_HALF + n - v / np.tan(t) + 0.5 + 1e-9).astype(int)
                keep = (rows >= 0) & (rows < _SIZE)
                tpl[rows[keep], (v + _HALF)[keep]] = 1
    square = np.ones((3, 3), np.uint8)
    out = np.stack([cv2.dilate(t, square, borderType=cv2.BORDER_CONSTANT, borderValue=0)
                    for t in out])
    angles = np.repeat(DIRECTIONS, len(OFFSETS))
    offsets = np.tile(OFFSETS, len(DIRECTIONS))
    return out, angles, offsets


def edge_orientations(edges):
    """Orientation of every edge pixel from its two best templates.

    Parameters
    ----------
    edges : (H, W) bool ndarray
        The binary edge image ``B``.

    Returns
    -------
    (H, W) float32 ndarray
        Degrees, multiples of 11.25 in [0, 180), on edge pixels; NaN elsewhere.
    """
    templates, angles, offsets = directional_templates()
    b = edges.astype(np.float32)
    rows, cols = np.nonzero(edges)
    out = np.full(edges.shape, np.nan, np.float32)
    if len(rows) == 0:
        return out
    scores = np.empty((len(templates), len(rows)), np.int64)
    for t, tpl in enumerate(templates):
        # filter2D correlates (no flip); anchor at the centre; zeros outside.
        corr = cv2.filter2D(b, cv2.CV_32F, tpl.astype(np.float32),
                            borderType=cv2.BORDER_CONSTANT)
        scores[t] = np.rint(corr[rows, cols]).astype(np.int64) * 2 - int(tpl.sum())
    top = scores.max(axis=0)
    second = np.where(scores < top, scores, np.iinfo(np.int64).min).max(axis=0)
    shared_top = (scores == top).sum(axis=0) >= 2
    chosen = scores >= np.where(shared_top, top, second)[None]
    doubled = np.radians(angles) * 2.0
    c = (chosen * np.cos(doubled)[:, None]).sum(axis=0)
    s = (chosen * np.sin(doubled)[:, None]).sum(axis=0)
    mean = np.degrees(np.arctan2(s, c) / 2.0)
    out[rows, cols] = np.mod(np.rint(mean / _STEP) * _STEP, 180.0)
    return out


def _nearest_along(valid, axis, reverse):
    """Index of the nearest True at or before each pixel along ``axis`` (-1: none)."""
    n = valid.shape[axis]
    shape = [1, 1]
    shape[axis] = n
    idx = np.arange(n).reshape(shape)
    if reverse:
        src = np.where(np.flip(valid, axis), idx, -1)
        found = np.maximum.accumulate(src, axis=axis)
        return np.where(np.flip(found, axis) >= 0, n - 1 - np.flip(found, axis), -1)
    return np.maximum.accumulate(np.where(valid, idx, -1), axis=axis)


def orientation_map(edges, edge_angles=None):
    """Orientation of every pixel (§4).

    Parameters
    ----------
    edges : (H, W) bool ndarray
    edge_angles : (H, W) float32 ndarray, optional
        From :func:`edge_orientations` (computed when not given).

    Returns
    -------
    (H, W) float32 ndarray
        Degrees in [0, 180): the edge pixels' template orientations, and for
        the others the distance-weighted mean of the nearest edge pixels'
        above, below, left and right (see the module docstring).
    """
    if edge_angles is None:
        edge_angles = edge_orientations(edges)
    h, w = edges.shape
    if not edges.any():
        return np.zeros((h, w), np.float32)
    doubled = np.radians(np.nan_to_num(edge_angles, nan=0.0).astype(np.float64)) * 2.0
    cos2, sin2 = np.cos(doubled), np.sin(doubled)
    acc_c = np.zeros((h, w))
    acc_s = np.zeros((h, w))
    weight = np.zeros((h, w))
    rr, cc = np.mgrid[0:h, 0:w]
    for axis in (0, 1):
        for reverse in (False, True):
            near = _nearest_along(edges, axis, reverse)
            ok = near >= 0
            if axis == 0:
                src_r, src_c = np.where(ok, near, 0), cc
                dist = np.abs(rr - near)
            else:
                src_r, src_c = rr, np.where(ok, near, 0)
                dist = np.abs(cc - near)
            wgt = np.where(ok, 1.0 / np.maximum(dist, 1), 0.0)
            acc_c += wgt * cos2[src_r, src_c]
            acc_s += wgt * sin2[src_r, src_c]
            weight += wgt
    out = np.degrees(np.arctan2(acc_s, acc_c) / 2.0) % 180.0
    lonely = weight == 0
    if lonely.any():
        _, (ir, ic) = ndimage.distance_transform_edt(~edges, return_indices=True)
        nearest = np.degrees(np.arctan2(sin2[ir, ic], cos2[ir, ic]) / 2.0) % 180.0
        out[lonely] = nearest[lonely]
    # Edge pixels keep their own orientation exactly.
    out[edges] = edge_angles[edges]
    return out.astype(np.float32)
