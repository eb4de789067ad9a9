"""The complexity map and the point map of seed 004 §3.

* :func:`edge_map`: Canny edges of the photo's luminance, thickened to
  ``thickness`` pixels (a square dilation), as the binary image ``B``.
* :func:`partition`: the image cut into about ``cells`` rectangles of nearly
  equal size and the photo's aspect (150 on 400 x 600 gives 10 x 15 of
  40 x 40 pixels, the paper's example).
* :func:`complexity_map`: ``C(i, j)``, the fraction of edge pixels in each
  rectangle.
* :func:`point_map`: ``round(edges / k)`` stroke positions, shared among the
  rectangles in proportion to their complexity (largest remainders, so the
  total is exact) and placed uniformly at random inside each.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ...errors import StyleError
from ...fields.gradients import blur, luminance

__all__ = ["Partition", "edge_map", "partition", "complexity_map", "point_map"]

#: A Sobel (3 x 3) response to a unit luminance step, on 0..255 values.
_SOBEL_STEP = 4.0 * 255.0


def edge_map(image, *, sigma=1.0, threshold=0.12, thickness=3):
    """The thickened Canny edge image ``B`` (§3).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].
    sigma : float
        Gaussian blur (pixels) before edge detection.
    threshold : float
        Canny's high hysteresis threshold as a luminance step in [0, 1]; the
        low threshold is 0.4 of it.
    thickness : int
        Edges are dilated by a ``thickness`` x ``thickness`` square.

    Returns
    -------
    (H, W) bool ndarray
        True on (thickened) edges.
    """
    gray = blur(luminance(image), sigma)
    gray8 = np.clip(np.rint(gray * 255.0), 0, 255).astype(np.uint8)
    high = float(threshold) * _SOBEL_STEP
    edges = cv2.Canny(gray8, 0.4 * high, high, L2gradient=True) > 0
    if thickness > 1:
        kernel = np.ones((int(thickness), int(thickness)), np.uint8)
        edges = cv2.dilate(edges.astype(np.uint8), kernel) > 0
    return edges


class Partition:
    """Rectangles ``rows x cols`` covering an ``(H, W)`` image.

    Attributes
    ----------
    row_edges : (rows + 1,) int64 ndarray
        Rectangle ``(i, j)`` covers rows ``row_edges[i]:row_edges[i + 1]``.
    col_edges : (cols + 1,) int64 ndarray
        ... and columns ``col_edges[j]:col_edges[j + 1]``.
    """

    def __init__(self, row_edges, col_edges):
        self.row_edges = np.asarray(row_edges, np.int64)
        self.col_edges = np.asarray(col_edges, np.int64)

    @property
    def shape(self):
        """``(rows, cols)``."""
        return len(self.row_edges) - 1, len(self.col_edges) - 1

    def cell_of(self, x, y):
        """``(i, j)`` int64 arrays: the rectangle of each pixel ``(x, y)``."""
        i = np.searchsorted(self.row_edges, np.asarray(y), side="right") - 1
        j = np.searchsorted(self.col_edges, np.asarray(x), side="right") - 1
        return i, j

    def areas(self):
        """(rows, cols) int64: pixels per rectangle."""
        return np.outer(np.diff(self.row_edges), np.diff(self.col_edges))


def partition(shape, cells=150):
    """Cut an ``(H, W)`` image into about ``cells`` near-square rectangles.

    The rectangle side is ``s = sqrt(H W / cells)``; there are
    ``max(1, round(H / s))`` rows and ``max(1, round(W / s))`` columns of
    rectangles whose sizes differ by at most one pixel.

    Raises
    ------
    StyleError
        Naming ``cells``, if it is not a positive integer or asks for more
        rectangles than the image has pixels.
    """
    h, w = int(shape[0]), int(shape[1])
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 1:
        raise StyleError(f"oil parameter 'cells' must be a positive integer, got {cells!r}",
                         field="cells")
    if cells > h * w:
        raise StyleError(f"oil parameter 'cells' = {cells} asks for more rectangles than "
                         f"the {w} x {h} image has pixels (at most {h * w})", field="cells")
    side = math.sqrt(h * w / cells)
    rows = min(h, max(1, round(h / side)))
    cols = min(w, max(1, round(w / side)))
    return Partition(np.linspace(0, h, rows + 1).round().astype(np.int64),
                     np.linspace(0, w, cols + 1).round().astype(np.int64))


def complexity_map(edges, parts):
    """``C(i, j)``: the fraction of edge pixels in each rectangle (§3).

    Parameters
    ----------
    edges : (H, W) bool ndarray
        ``B``.
    parts : Partition

    Returns
    -------
    (rows, cols) float64 ndarray in [0, 1]
    """
    integral = cv2.integral(edges.astype(np.uint8), sdepth=cv2.CV_32S).astype(np.int64)
    r, c = parts.row_edges, parts.col_edges
    counts = (integral[r[1:, None], c[None, 1:]] - integral[r[:-1, None], c[None, 1:]]
              - integral[r[1:, None], c[None, :-1]] + integral[r[:-1, None], c[None, :-1]])
    return counts / parts.areas()


def _apportion(total, weights):
    """Integers proportional to ``weights`` summing to ``total`` (largest remainders)."""
    weights = np.asarray(weights, np.float64).ravel()
    s = weights.sum()
    if total <= 0 or s <= 0:
        return np.zeros(weights.shape, np.int64)
    quota = total * weights / s
    counts = np.floor(quota).astype(np.int64)
    rest = int(total - counts.sum())
    if rest:
        # Stable: equal remainders go to the earlier rectangle.
        order = np.argsort(-(quota - counts), kind="stable")
        counts[order[:rest]] += 1
    return counts


def point_map(edges, complexity, parts, k, rng):
    """Stroke positions: ``round(edges.sum() / k)`` points spread by complexity (§3).

    Parameters
    ----------
    edges : (H, W) bool ndarray
    complexity : (rows, cols) ndarray
        From :func:`complexity_map`.
    parts : Partition
    k : float
        Abstraction, > 0.
    rng : numpy.random.Generator

    Returns
    -------
    points : (N, 2) int64 ndarray
        ``(x, y)`` pixel positions, grouped by rectangle in row-major order.
    per_cell : (rows, cols) int64 ndarray
        How many points each rectangle got.
    """
    if not k > 0:
        raise StyleError(f"oil parameter 'k' must be positive, got {k!r}", field="k")
    total = int(round(int(np.count_nonzero(edges)) / float(k)))
    # C(i, j) times the area is the rectangle's edge count; the paper's
    # rectangles share one size, so "in proportion to C" is taken as is.
    per_cell = _apportion(total, complexity).reshape(complexity.shape)
    n = per_cell.ravel()
    rows, cols = complexity.shape
    ii, jj = np.divmod(np.repeat(np.arange(rows * cols), n), cols)
    r0, r1 = parts.row_edges[ii], parts.row_edges[ii + 1]
    c0, c1 = parts.col_edges[jj], parts.col_edges[jj + 1]
    u = rng.random((len(ii), 2))
    x = c0 + np.floor(u[:, 0] * (c1 - c0)).astype(np.int64)
    y = r0 + np.floor(u[:, 1] * (r1 - r0)).astype(np.int64)
    return np.stack([np.minimum(x, c1 - 1), np.minimum(y, r1 - 1)], axis=1), per_cell
