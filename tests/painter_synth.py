"""Synthetic test images and reference solvers shared by the engine tests."""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

# Canvas shapes, as (H, W) arrays are indexed; ids and the issues say W x H.
# Photos come at any size: an odd side halves inexactly at every level of an
# image pyramid (OpenCV's area resampling of more than four channels failed
# there, issue 9), so the tests that paint, segment, propagate or preview run
# on a square canvas whose pyramid halves exactly and on odd, non-square ones.
#: 451 x 300 and 333 x 517, the photo sizes of issue 9 (and data.chelsea's).
ODD_FULL_SHAPES = ((300, 451), (517, 333))
#: The same odd shapes about a third as large (faster; the halvings stay inexact).
ODD_SHAPES = ((100, 151), (173, 111))
#: A square with exact halvings, then the small odd shapes.
SHAPES = ((96, 96),) + ODD_SHAPES


def shape_id(shape):
    """Test id of an (H, W) shape, as W x H."""
    return f"{shape[1]}x{shape[0]}"


def odd_halvings(shape, min_size=16):
    """Whether some halving of ``shape`` down to ``min_size`` is inexact."""
    h, w = shape
    while min(h, w) > min_size:
        if h % 2 or w % 2:
            return True
        h, w = (h + 1) // 2, (w + 1) // 2
    return False


def concentric_circles(size=128, period=6.0):
    """Grey rings around the canvas centre.

    Parameters
    ----------
    size : int or (int, int)
        Side of a square canvas, or its ``(H, W)``.
    period : float
        Ring spacing is ``2 π period`` pixels.

    Returns
    -------
    image : (H, W, 3) float32 ndarray
    center : (float, float)
        ``(x, y)`` of the centre.
    """
    h, w = (size, size) if np.isscalar(size) else size
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    cx, cy = (w - 1) / 2, (h - 1) / 2
    r = np.hypot(xx - cx, yy - cy)
    img = 0.5 + 0.5 * np.sin(r / period)
    return np.repeat(img[..., None], 3, axis=2).astype(np.float32), (cx, cy)


def direct_laplace(values, fixed):
    """Direct sparse solve of the 5-point Laplace equation with Neumann borders."""
    h, w = fixed.shape
    n = h * w
    idx = np.arange(n).reshape(h, w)
    rows, cols, vals = [], [], []
    b = np.zeros(n)
    for (dy, dx) in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        src = idx[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)].ravel()
        dst = idx[max(0, dy):h - max(0, -dy) or h, max(0, dx):w - max(0, -dx) or w].ravel()
        rows += [src, src]
        cols += [dst, src]
        vals += [np.ones(len(src)), -np.ones(len(src))]
    lap = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                        shape=(n, n))
    f = fixed.ravel()
    A = lap.tolil()
    for i in np.flatnonzero(f):
        A.rows[i] = [i]
        A.data[i] = [1.0]
    b[f] = values.ravel()[f]
    return spla.spsolve(A.tocsr(), b).reshape(h, w)
