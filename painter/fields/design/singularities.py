"""Degenerate points (singularities) of a tensor field and their index.

The tensor index of a degenerate point is half the winding number of the
double angle θ around it: :func:`degenerate_points` finds, merges and
classifies them, for the field designer to show where the placed elements
(and the image) put a wedge, a trisector or another singularity.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..tensor import EdgeField
from .elements import DesignError, check_number

__all__ = ["degenerate_points"]


def _wrap(d):
    """Differences of angles in (-π, π], wrapped to (-π, π] (in place)."""
    two_pi = np.float32(2.0 * np.pi)
    d -= two_pi * (d > np.pi)
    d += two_pi * (d <= -np.pi)
    return d


def _windings(theta, valid):
    """Detections ``(x, y, winding)`` of the double angle θ.

    Every 2x2 cell whose four corners have a defined angle contributes the
    winding of θ around it (corners visited in the positive sense of the
    (x, y) frame: +x, +y, -x, -y); the wrapped differences along pixel
    edges are computed once and shared by the two cells of each edge.
    Every pixel with an undefined angle (magnitude 0, e.g. a placed
    element's centre) whose eight neighbours are all defined contributes the
    winding around that ring.  Cells touching such a pixel are skipped, so
    nothing is counted twice.
    """
    h, w = theta.shape
    xs, ys, ws = [], [], []
    two_pi = 2.0 * np.pi
    if h >= 2 and w >= 2:
        horizontal = _wrap(theta[:, 1:] - theta[:, :-1])     # (h, w-1): +x steps
        vertical = _wrap(theta[1:, :] - theta[:-1, :])       # (h-1, w): +y steps
        total = horizontal[:-1] + vertical[:, 1:] - horizontal[1:] - vertical[:, :-1]
        ok = valid[:-1, :-1] & valid[:-1, 1:] & valid[1:, 1:] & valid[1:, :-1]
        hit = ok & (np.abs(total) > np.pi)
        rows, cols = np.nonzero(hit)
        xs.append(cols + 0.5)
        ys.append(rows + 0.5)
        ws.append(np.rint(total[rows, cols] / two_pi).astype(np.int64))
    if h >= 3 and w >= 3:
        rows, cols = np.nonzero(~valid[1:-1, 1:-1])
        if rows.size:
            rows += 1
            cols += 1
            # Ring of the 8 neighbours in the same positive sense.
            ring = [(-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1)]
            angles = np.stack([theta[rows + dr, cols + dc] for dr, dc in ring])
            defined = np.stack([valid[rows + dr, cols + dc] for dr, dc in ring]).all(axis=0)
            total = _wrap(np.roll(angles, -1, axis=0) - angles).sum(axis=0)
            hit = defined & (np.abs(total) > np.pi)
            xs.append(cols[hit].astype(np.float64))
            ys.append(rows[hit].astype(np.float64))
            ws.append(np.rint(total[hit] / two_pi).astype(np.int64))
    if not xs:
        return np.zeros(0), np.zeros(0), np.zeros(0, np.int64)
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(ws)


def degenerate_points(field, *, min_separation=3):
    """Find and classify the degenerate points (singularities) of a tensor field.

    The tensor index of a degenerate point is half the winding number of the
    double angle θ (the angle of ``(a, b)``) around it, because the
    eigenvector turns by θ/2: a wedge has index +1/2, a trisector -1/2,
    nodes and centers +1, saddles -1.  Windings are summed around every 2x2
    pixel cell (angle differences wrapped to (-π, π]), and around the eight
    neighbours of pixels where the field vanishes; detections closer than
    ``min_separation`` pixels (chained, single linkage) are merged, their
    windings added and their positions averaged.  Merged detections whose
    windings cancel (a wedge-trisector pair) are dropped.  Pixels with a
    magnitude below 1e-7 of the field's largest count as vanishing (zero
    field areas have no isolated singularities and report none).

    Parameters
    ----------
    field : EdgeField or (H, W, 2) ndarray
    min_separation : float, optional
        Merge distance in pixels (0 merges nothing).

    Returns
    -------
    list of dict
        ``{"x": float, "y": float, "kind": "wedge" | "trisector" | "other",
        "index": float}``, sorted by ``(y, x)``; ``x``, ``y`` in pixels,
        ``index`` a multiple of 0.5.
    """
    tensor = field.tensor if isinstance(field, EdgeField) else np.asarray(field)
    if tensor.ndim != 3 or tensor.shape[2] != 2:
        raise DesignError(f"field must be an EdgeField or an (H, W, 2) array, got shape "
                          f"{tensor.shape}", field="field")
    min_separation = check_number(min_separation, "min_separation")
    if min_separation < 0:
        raise DesignError(f"min_separation must be >= 0, got {min_separation!r}",
                          field="min_separation")
    a = np.asarray(tensor[..., 0], np.float32)
    b = np.asarray(tensor[..., 1], np.float32)
    mag2 = a * a + b * b
    peak2 = float(mag2.max()) if mag2.size else 0.0
    if not np.isfinite(peak2):
        raise DesignError("field must be finite", field="field")
    if peak2 <= 0:
        return []
    valid = mag2 > 1e-14 * peak2
    theta = np.arctan2(b, a)
    xs, ys, ws = _windings(theta, valid)
    if ws.size == 0:
        return []
    if min_separation > 0 and ws.size > 1:
        points = np.stack([xs, ys], axis=1)
        pairs = cKDTree(points).query_pairs(r=min_separation, output_type="ndarray")
        n = ws.size
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, group = connected_components(graph, directed=False)
    else:
        group = np.arange(ws.size)
    count = int(group.max()) + 1
    weight = np.abs(ws).astype(np.float64)
    total = np.bincount(group, weights=ws.astype(np.float64), minlength=count)
    norm = np.bincount(group, weights=weight, minlength=count)
    cx = np.bincount(group, weights=weight * xs, minlength=count) / norm
    cy = np.bincount(group, weights=weight * ys, minlength=count) / norm
    keep = np.flatnonzero(np.rint(total) != 0)
    keep = keep[np.lexsort((cx[keep], cy[keep]))]
    out = []
    for g in keep:
        index = float(total[g]) / 2.0
        kind = "wedge" if index == 0.5 else "trisector" if index == -0.5 else "other"
        out.append({"x": round(float(cx[g]), 3), "y": round(float(cy[g]), 3), "kind": kind,
                    "index": index})
    return out
