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
template, so ranking the templates needs only ``2 (T * B) - |T|``: 56
correlations of the binary image (outside it counts as background), which
one numba loop over the edge pixels computes as popcounts of 9-bit window
rows (:func:`edge_orientations`; ``_reference_orientations`` does the same
with 56 ``cv2.filter2D`` calls).  An edge pixel's orientation is the mean of the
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
with no edge pixel in any of the four directions (its row and column have
none) is weighted the same way from the nearest pixels of those four
directions that have an orientation by then; an image without edges is
vertical (0) everywhere.  Both passes are numba loops along the rows and
columns.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit, prange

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


@njit(cache=True, nogil=True, parallel=True)
def _match(edges, rowbits, template_rows, cos2, sin2, step):
    """Per edge pixel: the 56 similarities, the paper's pick, the rounded mean."""
    h, w = edges.shape
    n_t = template_rows.shape[0]
    popcount = np.zeros(512, np.int64)
    for i in range(512):
        popcount[i] = popcount[i >> 1] + (i & 1)
    sizes = np.zeros(n_t, np.int64)
    for t in range(n_t):
        for v in range(_SIZE):
            sizes[t] += popcount[template_rows[t, v]]
    out = np.full((h, w), np.nan, np.float32)
    for r in prange(h):
        scores = np.zeros(n_t, np.int64)
        for c in range(w):
            if not edges[r, c]:
                continue
            top = -(1 << 30)
            for t in range(n_t):
                hits = 0
                for v in range(_SIZE):
                    rr = r + v - _HALF
                    if 0 <= rr < h:
                        hits += popcount[rowbits[rr, c] & template_rows[t, v]]
                score = 2 * hits - sizes[t]
                scores[t] = score
                if score > top:
                    top = score
            second = -(1 << 30)
            n_top = 0
            for t in range(n_t):
                if scores[t] == top:
                    n_top += 1
                elif scores[t] > second:
                    second = scores[t]
            bar = top if n_top >= 2 else second
            sc = 0.0
            ss = 0.0
            for t in range(n_t):
                if scores[t] >= bar:
                    sc += cos2[t]
                    ss += sin2[t]
            mean = np.degrees(np.arctan2(ss, sc) / 2.0)
            out[r, c] = (np.floor(mean / step + 0.5) * step) % 180.0
    return out


def _row_bits(edges):
    """(H, W) int64: bit ``d + 4`` is ``B[row, col + d]`` (0 outside the image)."""
    h, w = edges.shape
    padded = np.zeros((h, w + 2 * _HALF), np.int64)
    padded[:, _HALF:_HALF + w] = edges
    bits = np.zeros((h, w), np.int64)
    for d in range(_SIZE):
        bits |= padded[:, d:d + w] << d
    return bits


def edge_orientations(edges):
    """Orientation of every edge pixel from its best templates.

    Parameters
    ----------
    edges : (H, W) bool ndarray
        The binary edge image ``B``.

    Returns
    -------
    (H, W) float32 ndarray
        Degrees, multiples of 11.25 in [0, 180), on edge pixels; NaN elsewhere.

    Notes
    -----
    The 56 correlations run in one numba loop over the edge pixels: each
    window row of ``B`` and of a template is a 9-bit mask, and a template's
    count of agreeing edge pixels is the sum of 9 popcounts of their ANDs.
    """
    edges = np.ascontiguousarray(edges, dtype=np.bool_)
    templates, angles, _ = directional_templates()
    template_rows = (templates.astype(np.int64) << np.arange(_SIZE)[None, None, :]).sum(axis=2)
    doubled = np.radians(angles) * 2.0
    return _match(edges, _row_bits(edges), template_rows, np.cos(doubled), np.sin(doubled),
                  _STEP)


def _reference_orientations(edges):
    """The same as :func:`edge_orientations` by 56 ``cv2.filter2D`` correlations
    (slower; the tests compare the two)."""
    templates, angles, _ = directional_templates()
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
    out[rows, cols] = np.mod(np.floor(mean / _STEP + 0.5) * _STEP, 180.0)
    return out


@njit(cache=True, nogil=True, parallel=True)
def _accumulate(source, cos2, sin2, acc):
    """Add the inverse-distance weighted doubled angles of the nearest
    ``source`` pixel left, right, above and below each other pixel:
    ``acc[..., 0:3]`` are the cosine and sine sums and the weight."""
    h, w = source.shape
    for r in prange(h):
        for reverse in (False, True):
            last = -1
            for i in range(w):
                c = w - 1 - i if reverse else i
                if source[r, c]:
                    last = c
                elif last >= 0:
                    wgt = 1.0 / abs(c - last)
                    acc[r, c, 0] += wgt * cos2[r, last]
                    acc[r, c, 1] += wgt * sin2[r, last]
                    acc[r, c, 2] += wgt
    for c in prange(w):
        for reverse in (False, True):
            last = -1
            for i in range(h):
                r = h - 1 - i if reverse else i
                if source[r, c]:
                    last = r
                elif last >= 0:
                    wgt = 1.0 / abs(r - last)
                    acc[r, c, 0] += wgt * cos2[last, c]
                    acc[r, c, 1] += wgt * sin2[last, c]
                    acc[r, c, 2] += wgt


@njit(cache=True)
def _half_turn(y, x):
    """The orientation in [0, 180) degrees of the doubled-angle vector (x, y),
    kept below 180 in float32."""
    t = (np.degrees(np.arctan2(y, x)) / 2.0) % 180.0
    return 0.0 if t >= 179.9999 else t


@njit(cache=True, nogil=True)
def _fill(edges, edge_angles):
    h, w = edges.shape
    cos2 = np.zeros((h, w))
    sin2 = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if edges[r, c]:
                t = np.radians(edge_angles[r, c]) * 2.0
                cos2[r, c] = np.cos(t)
                sin2[r, c] = np.sin(t)
    acc = np.zeros((h, w, 3))
    _accumulate(edges, cos2, sin2, acc)
    out = np.zeros((h, w), np.float32)
    known = edges.copy()
    lonely = 0
    for r in range(h):
        for c in range(w):
            if edges[r, c]:
                out[r, c] = edge_angles[r, c]
            elif acc[r, c, 2] > 0:
                known[r, c] = True
                cos2[r, c] = acc[r, c, 0] / acc[r, c, 2]
                sin2[r, c] = acc[r, c, 1] / acc[r, c, 2]
                out[r, c] = _half_turn(acc[r, c, 1], acc[r, c, 0])
            else:
                lonely += 1
    if lonely:
        # Rows and columns without any edge: from the nearest filled pixels.
        acc[:] = 0.0
        _accumulate(known, cos2, sin2, acc)
        for r in range(h):
            for c in range(w):
                if not known[r, c] and acc[r, c, 2] > 0:
                    out[r, c] = _half_turn(acc[r, c, 1], acc[r, c, 0])
    return out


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
    edges = np.ascontiguousarray(edges, dtype=np.bool_)
    if edge_angles is None:
        edge_angles = edge_orientations(edges)
    if not edges.any():
        return np.zeros(edges.shape, np.float32)
    return _fill(edges, np.ascontiguousarray(edge_angles, dtype=np.float32))
