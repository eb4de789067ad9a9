"""The curve of a brush stroke: a clamped uniform cubic B-spline.

This module is the one definition of a stroke's shape.  The rasteriser
(:mod:`painter.render`) samples it with :func:`sample_strokes`; the SVG writer
(:mod:`painter.svg`) converts it exactly to cubic Bezier segments with
:func:`bspline_to_bezier`.

A stroke with control points ``P_0 .. P_{K-1}`` (Hertzmann 1998; Kagaya's
explicit renderer, thesis §5.4) is the uniform cubic B-spline of the extended
sequence ``P_0, P_0, P_0, P_1, ..., P_{K-2}, P_{K-1}, P_{K-1}, P_{K-1}``: the
first and last points are tripled, so the curve starts exactly at ``P_0`` and
ends exactly at ``P_{K-1}`` while staying smooth in between (it approximates,
rather than interpolates, the inner control points).  Segment ``j`` (``0 <= j
<= K``) of a ``K``-point stroke uses the control points with indices
``clip(j - 2 + k, 0, K - 1)`` for ``k = 0..3``.  Its Bezier form is::

    B0 = (Q0 + 4 Q1 + Q2) / 6     B1 = (2 Q1 + Q2) / 3
    B2 = (Q1 + 2 Q2) / 3          B3 = (Q1 + 4 Q2 + Q3) / 6

A 1-point stroke is a dab (a single point); a 2-point stroke is a straight
segment.  Coordinates are ``x, y`` in pixels (x right, y down).  The
``offsets`` layout is :class:`painter.strokes.strokeset.StrokeSet`'s: stroke ``i`` owns
``points[offsets[i]:offsets[i + 1]]``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["sample_strokes", "bspline_to_bezier", "strokes_to_bezier"]


def _check_points(points, offsets):
    points = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 2)
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    if offsets.ndim != 1 or len(offsets) < 1 or offsets[0] != 0 or offsets[-1] != len(points):
        raise ValueError(f"offsets must start at 0 and end at len(points)={len(points)}, "
                         f"got {offsets[:1].tolist()}...{offsets[-1:].tolist()}")
    if np.any(np.diff(offsets) < 1):
        raise ValueError("every stroke needs at least one control point "
                         "(offsets must be strictly increasing)")
    if not np.all(np.isfinite(points)):
        raise ValueError("control points must be finite")
    return points, offsets


@numba.njit(cache=True, nogil=True)
def _bezier_all(points, offsets, seg_off):
    """Bezier segments of every stroke (see the module docstring)."""
    n = len(offsets) - 1
    bez = np.empty((seg_off[-1], 4, 2), np.float64)
    for i in range(n):
        p0 = offsets[i]
        k = offsets[i + 1] - p0
        m0 = seg_off[i]
        if k == 1:
            for c in range(4):
                bez[m0, c, 0] = points[p0, 0]
                bez[m0, c, 1] = points[p0, 1]
            continue
        for j in range(k + 1):
            m = m0 + j
            i0 = p0 + min(max(j - 2, 0), k - 1)
            i1 = p0 + min(max(j - 1, 0), k - 1)
            i2 = p0 + min(j, k - 1)
            i3 = p0 + min(j + 1, k - 1)
            for c in range(2):
                q0 = np.float64(points[i0, c])
                q1 = np.float64(points[i1, c])
                q2 = np.float64(points[i2, c])
                q3 = np.float64(points[i3, c])
                bez[m, 0, c] = (q0 + 4.0 * q1 + q2) / 6.0
                bez[m, 1, c] = (2.0 * q1 + q2) / 3.0
                bez[m, 2, c] = (q1 + 2.0 * q2) / 3.0
                bez[m, 3, c] = (q1 + 4.0 * q2 + q3) / 6.0
        # The curve's ends are the control points exactly (the formulas above
        # give them up to rounding only).
        for c in range(2):
            bez[m0, 0, c] = points[p0, c]
            bez[m0 + k, 3, c] = points[p0 + k - 1, c]
    return bez


def strokes_to_bezier(points, offsets):
    """Convert the splines of many strokes to cubic Bezier segments at once.

    Parameters
    ----------
    points : (P, 2) float32 ndarray
        Control points of all strokes, concatenated.
    offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``points[offsets[i]:offsets[i + 1]]``.

    Returns
    -------
    beziers : (M, 4, 2) float64 ndarray
        Bezier control points of every segment, strokes in order.  A ``K``-point
        stroke has ``K + 1`` segments; a dab has one segment whose four points
        are the dab's centre.
    segment_offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``beziers[segment_offsets[i]:segment_offsets[i + 1]]``.
    """
    points, offsets = _check_points(points, offsets)
    lengths = np.diff(offsets)
    seg_off = np.zeros(len(lengths) + 1, np.int64)
    np.cumsum(np.where(lengths == 1, 1, lengths + 1), out=seg_off[1:])
    return _bezier_all(points, offsets, seg_off), seg_off


def bspline_to_bezier(points):
    """Exact cubic Bezier form of one stroke's clamped uniform B-spline.

    Parameters
    ----------
    points : (K, 2) array_like
        The stroke's control points ``x, y``; ``K >= 1``.

    Returns
    -------
    beziers : (M, 4, 2) float64 ndarray
        ``M = K + 1`` segments (``M = 1`` for a dab, whose four points all
        equal the single control point).  Consecutive segments share end
        points; ``beziers[0, 0]`` is ``points[0]`` and ``beziers[-1, 3]`` is
        ``points[-1]``.

    Examples
    --------
    >>> bspline_to_bezier([[0, 0], [6, 0]])[:, [0, 3], 0]
    array([[0., 1.],
           [1., 5.],
           [5., 6.]])
    """
    points = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    if len(points) == 0:
        raise ValueError("a stroke needs at least one control point, got 0")
    bez, _ = strokes_to_bezier(points, np.array([0, len(points)], np.int64))
    return bez


@numba.njit(cache=True, nogil=True)
def _segment_counts(bez, seg_off, spacing, tolerance):
    """Number of chords per Bezier segment (0: the segment needs none)."""
    counts = np.zeros(bez.shape[0], np.int64)
    n_strokes = len(seg_off) - 1
    for i in range(n_strokes):
        sp = spacing[i]
        for m in range(seg_off[i], seg_off[i + 1]):
            poly = 0.0
            for k in range(3):
                dx = bez[m, k + 1, 0] - bez[m, k, 0]
                dy = bez[m, k + 1, 1] - bez[m, k, 1]
                poly += np.sqrt(dx * dx + dy * dy)
            if poly <= 1e-9:
                continue
            # No chord longer than `spacing` (the control polygon bounds the
            # arc length) and none farther than `tolerance` from the curve:
            # a cubic stays within 3/4 of its inner control points' distance
            # f from the chord, and n uniform pieces shrink that like 1/n^2.
            cx = bez[m, 3, 0] - bez[m, 0, 0]
            cy = bez[m, 3, 1] - bez[m, 0, 1]
            cl = np.sqrt(cx * cx + cy * cy)
            f = 0.0
            for k in (1, 2):
                ex = bez[m, k, 0] - bez[m, 0, 0]
                ey = bez[m, k, 1] - bez[m, 0, 1]
                if cl > 1e-9:
                    e = abs(ex * cy - ey * cx) / cl
                else:
                    e = np.sqrt(ex * ex + ey * ey)
                f = max(f, e)
            n = np.ceil(poly / sp)
            nf = np.ceil(np.sqrt(0.75 * f / tolerance))
            if nf > n:
                n = nf
            counts[m] = max(1, int(n))
        # The first and last segments of a clamped spline are straight and
        # tangent to their neighbours: their chords merge into the next ones.
        m0 = seg_off[i]
        m1 = seg_off[i + 1] - 1
        if m1 - m0 >= 2:
            if counts[m0] == 1 and counts[m0 + 1] > 0:
                counts[m0] = 0
            if counts[m1] == 1 and counts[m1 - 1] > 0:
                counts[m1] = 0
    return counts


@numba.njit(cache=True, nogil=True)
def _sample_fill(bez, seg_off, counts, sample_off, samples, arclen):
    n_strokes = len(seg_off) - 1
    for i in range(n_strokes):
        s = sample_off[i]
        m0 = seg_off[i]
        px = bez[m0, 0, 0]
        py = bez[m0, 0, 1]
        samples[s, 0] = px
        samples[s, 1] = py
        arclen[s] = 0.0
        acc = 0.0
        s += 1
        for m in range(seg_off[i], seg_off[i + 1]):
            n = counts[m]
            for k in range(1, n + 1):
                if k == n:
                    x = bez[m, 3, 0]
                    y = bez[m, 3, 1]
                else:
                    t = k / n
                    mt = 1.0 - t
                    w0 = mt * mt * mt
                    w1 = 3.0 * mt * mt * t
                    w2 = 3.0 * mt * t * t
                    w3 = t * t * t
                    x = (w0 * bez[m, 0, 0] + w1 * bez[m, 1, 0]
                         + w2 * bez[m, 2, 0] + w3 * bez[m, 3, 0])
                    y = (w0 * bez[m, 0, 1] + w1 * bez[m, 1, 1]
                         + w2 * bez[m, 2, 1] + w3 * bez[m, 3, 1])
                if s == sample_off[i + 1] - 1:
                    # The last sample is the curve's end point exactly.
                    x = bez[seg_off[i + 1] - 1, 3, 0]
                    y = bez[seg_off[i + 1] - 1, 3, 1]
                dx = x - px
                dy = y - py
                acc += np.sqrt(dx * dx + dy * dy)
                samples[s, 0] = x
                samples[s, 1] = y
                arclen[s] = acc
                px = x
                py = y
                s += 1


def sample_strokes(strokes_points, offsets, *, spacing=1.0, tolerance=0.1):
    """Sample the spline of every stroke as a polyline.

    Parameters
    ----------
    strokes_points : (P, 2) float32 ndarray
        Control points of all strokes, ``x, y`` in pixels.
    offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``strokes_points[offsets[i]:offsets[i + 1]]``.
    spacing : float or (N,) array_like, optional
        Chord length to aim for, in pixels (per stroke when an array): each
        Bezier segment is cut into at least ``ceil(length / spacing)`` pieces
        of equal parameter step, so its chords average at most ``spacing``
        (single chords may be somewhat longer where the curve speeds up).
    tolerance : float, optional
        Largest distance, in pixels, between a chord and the curve, so curved
        parts get more samples than ``spacing`` alone would give.  (The
        straight first and last pieces of a clamped spline merge into their
        neighbours' chords, which can stray a little more.)

    Returns
    -------
    samples : (S, 2) float32 ndarray
        Points on the curves, strokes in order.  The first and last samples of
        a stroke are exactly its first and last control points; a dab (or a
        stroke whose points all coincide) has a single sample.
    sample_offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``samples[sample_offsets[i]:sample_offsets[i + 1]]``.
    arclength : (S,) float32 ndarray
        Cumulative polyline length from the stroke's first sample (0 there).

    Raises
    ------
    ValueError
        If offsets are inconsistent, points are not finite or ``spacing`` /
        ``tolerance`` are not positive.
    """
    points, offsets = _check_points(strokes_points, offsets)
    n = len(offsets) - 1
    spacing = np.asarray(spacing, dtype=np.float64)
    if spacing.ndim > 1 or (spacing.ndim == 1 and spacing.shape != (n,)):
        raise ValueError(f"spacing must be a scalar or have shape ({n},), got {spacing.shape}")
    if not np.all(np.isfinite(spacing)) or np.any(spacing <= 0):
        raise ValueError(f"spacing must be positive and finite, got {spacing!r:.60}")
    tolerance = float(tolerance)
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be positive and finite, got {tolerance!r}")
    spacing = np.array(np.broadcast_to(spacing, (n,)), dtype=np.float64)
    bez, seg_off = strokes_to_bezier(points, offsets)
    counts = _segment_counts(bez, seg_off, spacing, tolerance)
    per_stroke = np.add.reduceat(counts, seg_off[:-1]) if n else np.zeros(0, np.int64)
    sample_off = np.zeros(n + 1, np.int64)
    np.cumsum(per_stroke + 1, out=sample_off[1:])
    samples = np.empty((sample_off[-1], 2), np.float32)
    arclen = np.empty(sample_off[-1], np.float32)
    _sample_fill(bez, seg_off, counts, sample_off, samples, arclen)
    return samples, sample_off, arclen
