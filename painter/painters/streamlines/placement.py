"""Evenly spaced streamlines of a tensor field (Jobard and Lefer 1997):
:func:`evenly_spaced_streamlines`.

As Hertzmann's survey (seed 001, "Pen-and-ink and other curve tracing
algorithms") sums it up: seed points at a distance of at least ``d_sep``
from every existing curve, and each curve traced from its seed along the
field until it comes within ``d_test`` of another curve.  Jobard and Lefer's
seeding: the candidates are the points at ``d_sep`` on either side of every
sample of every accepted line, taken line after line in the order the lines
were accepted (a queue); when the queue runs dry, the cells of a grid of
spacing ``d_sep`` (in random order) seed the areas the lines did not reach.

A streamline of a tensor (line) field has no heading of its own: at every
evaluation the major eigenvector is turned to agree with the current heading
(the previous step's direction), so a line never folds back.  Lines are
parameterised by arc length: each step moves exactly ``step`` pixels along
the RK2 (midpoint) or RK4 average of the field's directions.  A line stops

* at the canvas border,
* at a degenerate point (the field vanishes) or where it turns by more than
  60° in one step (next to a singularity),
* when its next point would come within ``d_test`` of another line, or of
  its own points more than ``2 d_test`` away along it (a loop or a spiral),
* at the maximum length.

Lines shorter than the minimum length are dropped.  Distance tests use a
uniform grid of cells ``d_sep`` wide holding every accepted point, so a test
reads the 3 x 3 cells around the point; everything runs in one numba
function.  Every pair of points of two different lines is at least
``d_test`` apart: each point is tested against all the points of other
lines placed before it.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["evenly_spaced_streamlines", "INTEGRATORS"]

#: Names of the integrators, in the order of the painter's ``integrator`` choice.
INTEGRATORS = ("rk2", "rk4")

_MIN_TURN_COS = 0.5     # a step turning by more than 60 degrees ends the line


@numba.njit(cache=True, nogil=True, inline="always")
def _sample(tensor, x, y):
    """Bilinear sample of the tensor components at (x, y), clamped to the canvas."""
    h = tensor.shape[0]
    w = tensor.shape[1]
    x = min(max(x, 0.0), w - 1.0)
    y = min(max(y, 0.0), h - 1.0)
    c0 = int(x)
    r0 = int(y)
    c1 = min(c0 + 1, w - 1)
    r1 = min(r0 + 1, h - 1)
    fx = x - c0
    fy = y - r0
    a = ((tensor[r0, c0, 0] * (1 - fx) + tensor[r0, c1, 0] * fx) * (1 - fy)
         + (tensor[r1, c0, 0] * (1 - fx) + tensor[r1, c1, 0] * fx) * fy)
    b = ((tensor[r0, c0, 1] * (1 - fx) + tensor[r0, c1, 1] * fx) * (1 - fy)
         + (tensor[r1, c0, 1] * (1 - fx) + tensor[r1, c1, 1] * fx) * fy)
    return a, b


@numba.njit(cache=True, nogil=True)
def _direction(tensor, x, y, rx, ry, eps):
    """Major eigenvector at (x, y) turned towards (rx, ry); ok False where degenerate."""
    a, b = _sample(tensor, x, y)
    mag = np.sqrt(a * a + b * b)
    if mag <= eps:
        return 0.0, 0.0, False
    c = a / mag
    dx = np.sqrt(max(0.0, 0.5 * (1.0 + c)))
    dy = np.sqrt(max(0.0, 0.5 * (1.0 - c)))
    if b < 0.0:
        dy = -dy
    if dx * rx + dy * ry < 0.0:
        dx = -dx
        dy = -dy
    return dx, dy, True


@numba.njit(cache=True, nogil=True)
def _advance(tensor, x, y, rx, ry, h, rk4, eps):
    """Unit direction of one RK2 (midpoint) or RK4 step from (x, y), heading (rx, ry)."""
    k1x, k1y, ok = _direction(tensor, x, y, rx, ry, eps)
    if not ok:
        return 0.0, 0.0, False
    k2x, k2y, ok = _direction(tensor, x + 0.5 * h * k1x, y + 0.5 * h * k1y, k1x, k1y, eps)
    if not ok:
        return 0.0, 0.0, False
    if rk4:
        k3x, k3y, ok = _direction(tensor, x + 0.5 * h * k2x, y + 0.5 * h * k2y, k2x, k2y, eps)
        if not ok:
            return 0.0, 0.0, False
        k4x, k4y, ok = _direction(tensor, x + h * k3x, y + h * k3y, k3x, k3y, eps)
        if not ok:
            return 0.0, 0.0, False
        vx = (k1x + 2.0 * k2x + 2.0 * k3x + k4x) / 6.0
        vy = (k1y + 2.0 * k2y + 2.0 * k3y + k4y) / 6.0
    else:
        vx = k2x
        vy = k2y
    norm = np.sqrt(vx * vx + vy * vy)
    if norm < 1e-9:
        return 0.0, 0.0, False
    return vx / norm, vy / norm, True


@numba.njit(cache=True, nogil=True)
def _free(x, y, line, arc, dist, self_gap, pts, meta, head, cell, gw, gh):
    """Whether no point lies within ``dist`` of (x, y), ignoring the points of
    ``line`` less than ``self_gap`` away along it."""
    cx = int(x / cell)
    cy = int(y / cell)
    d2 = dist * dist
    for gy in range(max(cy - 1, 0), min(cy + 2, gh)):
        for gx in range(max(cx - 1, 0), min(cx + 2, gw)):
            q = head[gy * gw + gx]
            while q >= 0:
                if meta[q, 0] != line or abs(pts[q, 2] - arc) >= self_gap:
                    ddx = pts[q, 0] - x
                    ddy = pts[q, 1] - y
                    if ddx * ddx + ddy * ddy < d2:
                        return False
                q = meta[q, 1]
    return True


@numba.njit(cache=True, nogil=True)
def _push(x, y, arc, line, pts, meta, n, head, cell, gw):
    """Append a point and file it in its grid cell; returns the arrays (grown)
    and the new count."""
    if n >= pts.shape[0]:
        bigger = np.empty((2 * pts.shape[0], 3), np.float64)
        bigger[:n] = pts[:n]
        pts = bigger
        more = np.empty((2 * meta.shape[0], 2), np.int64)
        more[:n] = meta[:n]
        meta = more
    k = int(y / cell) * gw + int(x / cell)
    pts[n, 0] = x
    pts[n, 1] = y
    pts[n, 2] = arc
    meta[n, 0] = line
    meta[n, 1] = head[k]
    head[k] = n
    return pts, meta, n + 1


@numba.njit(cache=True, nogil=True)
def _trace_half(tensor, x, y, rx, ry, sign, line, steps, h, rk4, eps, d_test, self_gap,
                pts, meta, n, head, cell, gw, gh):
    """Trace one half of a line from its seed (already pushed); returns the
    arrays, the count and the number of points added."""
    hgt = tensor.shape[0]
    wid = tensor.shape[1]
    added = 0
    for k in range(1, steps + 1):
        vx, vy, ok = _advance(tensor, x, y, rx, ry, h, rk4, eps)
        if not ok or (k > 1 and vx * rx + vy * ry < _MIN_TURN_COS):
            break
        nx = x + h * vx
        ny = y + h * vy
        if nx < 0.0 or ny < 0.0 or nx > wid - 1.0 or ny > hgt - 1.0:
            break
        arc = sign * k * h
        if not _free(nx, ny, line, arc, d_test, self_gap, pts, meta, head, cell, gw, gh):
            break
        pts, meta, n = _push(nx, ny, arc, line, pts, meta, n, head, cell, gw)
        added += 1
        x = nx
        y = ny
        rx = vx
        ry = vy
    return pts, meta, n, added


@numba.njit(cache=True, nogil=True)
def _place(tensor, d_sep, d_test, h, rk4, max_steps, min_points, seeds, eps):
    hgt = tensor.shape[0]
    wid = tensor.shape[1]
    cell = d_sep
    gw = int((wid - 1) / cell) + 1
    gh = int((hgt - 1) / cell) + 1
    head = np.full(gw * gh, -1, np.int64)
    pts = np.empty((4096, 3), np.float64)
    meta = np.empty((4096, 2), np.int64)
    n = 0
    lines = np.empty((256, 3), np.int64)     # first point, points behind the seed + 1, ahead
    nl = 0
    self_gap = 2.0 * d_test
    seed_dist = d_sep * (1.0 - 1e-6)
    cur_line = 0
    cur_cand = 0
    seed_pos = 0
    while True:
        have = False
        sx = 0.0
        sy = 0.0
        # Jobard and Lefer: candidates at d_sep either side of the lines' points.
        while not have and cur_line < nl:
            total = lines[cur_line, 1] + lines[cur_line, 2]
            if cur_cand >= 2 * total:
                cur_line += 1
                cur_cand = 0
                continue
            q = lines[cur_line, 0] + cur_cand // 2
            side = 1.0 if cur_cand % 2 == 0 else -1.0
            cur_cand += 1
            dx, dy, ok = _direction(tensor, pts[q, 0], pts[q, 1], 1.0, 0.0, eps)
            if not ok:
                continue
            cx = pts[q, 0] - side * dy * d_sep
            cy = pts[q, 1] + side * dx * d_sep
            if 0.0 <= cx <= wid - 1.0 and 0.0 <= cy <= hgt - 1.0 and _free(
                    cx, cy, -1, 0.0, seed_dist, 0.0, pts, meta, head, cell, gw, gh):
                have = True
                sx = cx
                sy = cy
        # Then the cells of a grid, for areas the lines did not reach.
        while not have and seed_pos < seeds.shape[0]:
            cx = seeds[seed_pos, 0]
            cy = seeds[seed_pos, 1]
            seed_pos += 1
            if _free(cx, cy, -1, 0.0, seed_dist, 0.0, pts, meta, head, cell, gw, gh):
                have = True
                sx = cx
                sy = cy
        if not have:
            break
        dx, dy, ok = _direction(tensor, sx, sy, 1.0, 0.0, eps)
        if not ok:
            continue
        start = n
        pts, meta, n = _push(sx, sy, 0.0, nl, pts, meta, n, head, cell, gw)
        pts, meta, n, back = _trace_half(tensor, sx, sy, -dx, -dy, -1.0, nl, max_steps // 2,
                                         h, rk4, eps, d_test, self_gap, pts, meta, n, head,
                                         cell, gw, gh)
        pts, meta, n, ahead = _trace_half(tensor, sx, sy, dx, dy, 1.0, nl,
                                          max_steps - back, h, rk4, eps, d_test, self_gap,
                                          pts, meta, n, head, cell, gw, gh)
        if back + ahead < max(1, min_points - 1):
            # Too short: take its points out of the grid again, latest first.
            for p in range(n - 1, start - 1, -1):
                k = int(pts[p, 1] / cell) * gw + int(pts[p, 0] / cell)
                head[k] = meta[p, 1]
            n = start
            continue
        if nl >= lines.shape[0]:
            more = np.empty((2 * lines.shape[0], 3), np.int64)
            more[:nl] = lines[:nl]
            lines = more
        lines[nl, 0] = start
        lines[nl, 1] = back + 1
        lines[nl, 2] = ahead
        nl += 1
    # Each line from its far back end through the seed to its front end.
    out = np.empty((n, 2), np.float32)
    offsets = np.zeros(nl + 1, np.int64)
    j = 0
    for i in range(nl):
        start = lines[i, 0]
        back = lines[i, 1]
        for p in range(start + back - 1, start - 1, -1):
            out[j, 0] = pts[p, 0]
            out[j, 1] = pts[p, 1]
            j += 1
        for p in range(start + back, start + back + lines[i, 2]):
            out[j, 0] = pts[p, 0]
            out[j, 1] = pts[p, 1]
            j += 1
        offsets[i + 1] = j
    return out, offsets


def evenly_spaced_streamlines(tensor, *, d_sep, d_test, step=1.0, integrator="rk4",
                              min_length=0.0, max_length=np.inf, rng=None):
    """Evenly spaced streamlines of a tensor field (Jobard and Lefer).

    Parameters
    ----------
    tensor : (H, W, 2) float ndarray
        Tensor components ``(µ cos θ, µ sin θ)`` per pixel (an
        :class:`~painter.fields.tensor.EdgeField`'s ``tensor``); lines follow
        the major eigenvector and stop where µ vanishes.
    d_sep : float
        Separation between a line and the seeds of its neighbours, pixels.
    d_test : float
        Distance below which a growing line stops near another, pixels
        (``0 < d_test <= d_sep``).
    step : float, optional
        Integration step (and spacing of the points), pixels.
    integrator : {'rk2', 'rk4'}, optional
        Midpoint or classical Runge-Kutta.
    min_length, max_length : float, optional
        Lines shorter than ``min_length`` pixels are dropped; a line grows to
        at most ``max_length`` pixels.
    rng : int, numpy.random.Generator or None
        Order of the grid seeds.

    Returns
    -------
    points : (P, 2) float32 ndarray
        ``(x, y)`` of every line's points, ``step`` apart, line after line in
        the order they were placed.
    offsets : (L + 1,) int64 ndarray
        Line ``i`` owns ``points[offsets[i]:offsets[i + 1]]`` (two points or more).
    """
    from ...rng import check_random_state

    tensor = np.ascontiguousarray(tensor, np.float64)
    if tensor.ndim != 3 or tensor.shape[2] != 2:
        raise ValueError(f"tensor must have shape (H, W, 2), got {tensor.shape}")
    if not (np.isfinite(d_sep) and d_sep > 0 and 0 < d_test <= d_sep):
        raise ValueError(f"need d_sep > 0 and 0 < d_test <= d_sep, got d_sep={d_sep!r}, "
                         f"d_test={d_test!r}")
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be a positive number, got {step!r}")
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got "
                         f"{integrator!r}")
    rng = check_random_state(rng)
    h, w = tensor.shape[:2]
    gx = np.minimum((np.arange(int(np.ceil(w / d_sep))) + 0.5) * d_sep, w - 1)
    gy = np.minimum((np.arange(int(np.ceil(h / d_sep))) + 0.5) * d_sep, h - 1)
    seeds = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
    seeds = np.ascontiguousarray(seeds[rng.permutation(len(seeds))], np.float64)
    mag = np.hypot(tensor[..., 0], tensor[..., 1])
    eps = 1e-6 * float(mag.max()) if mag.size else 0.0
    if not eps > 0:
        return np.zeros((0, 2), np.float32), np.zeros(1, np.int64)
    max_steps = int(min(max_length / step, 2 ** 31))
    min_points = int(np.ceil(min_length / step)) + 1
    return _place(tensor, float(d_sep), float(d_test), float(step),
                  integrator == "rk4", max(max_steps, 1), min_points, seeds, eps)
