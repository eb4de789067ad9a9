"""Synthetic test images and reference solvers shared by the engine tests."""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def concentric_circles(size=128, period=6.0):
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    c = (size - 1) / 2
    r = np.hypot(xx - c, yy - c)
    img = 0.5 + 0.5 * np.sin(r / period)
    return np.repeat(img[..., None], 3, axis=2).astype(np.float32), (c, c)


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
