"""Tracing curved strokes along a direction field, all strokes at once.

This is the inner loop of Hertzmann's PAINTSTROKE (seed 001) and of Kagaya's
``tracestrokes`` (seed 002, §5.4): from a seed point, step one brush radius
along the major eigenvector of the edge field, flip the direction when it
turns by more than 90°, filter it with the curvature factor f_c, and stop

* at the maximum length,
* when the field vanishes at the first step (a degenerate point), or, for
  strokes that follow the image gradient as in Hertzmann's code, wherever
  the gradient is too weak to give a direction,
* outside the canvas or outside the seed's region (if a label map is given),
* after the minimum length, when the reference colour at the new point is
  closer to the painting so far than to the stroke colour (never on the
  bare canvas of the first layer).

The loop over strokes is compiled with numba and runs in parallel; each stroke
writes only its own output row, so the result does not depend on threads.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["trace_strokes"]


@numba.njit(cache=True, nogil=True, inline="always")
def _dist2(img, row, col, c0, c1, c2):
    d0 = img[row, col, 0] - c0
    d1 = img[row, col, 1] - c1
    d2 = img[row, col, 2] - c2
    return d0 * d0 + d1 * d1 + d2 * d2


@numba.njit(cache=True, nogil=True, parallel=True)
def _trace(seeds, colors, radius, min_len, max_len, curvature, reference, canvas,
           tensor, gradient, use_gradient, min_strength, blank, labels, use_labels,
           initial, out, counts):
    n = seeds.shape[0]
    h = reference.shape[0]
    w = reference.shape[1]
    for i in numba.prange(n):
        x = seeds[i, 0]
        y = seeds[i, 1]
        out[i, 0, 0] = x
        out[i, 0, 1] = y
        count = 1
        r = radius[i]
        c0 = colors[i, 0]
        c1 = colors[i, 1]
        c2 = colors[i, 2]
        lmin = min_len[i]
        lmax = max_len[i]
        fc = curvature[i]
        grad = use_gradient[i]
        weak = min_strength[i]
        col = min(max(int(x + 0.5), 0), w - 1)
        row = min(max(int(y + 0.5), 0), h - 1)
        region = labels[row, col] if use_labels else 0
        last_dx = initial[i, 0]
        last_dy = initial[i, 1]
        for k in range(1, lmax + 1):
            col = min(max(int(x + 0.5), 0), w - 1)
            row = min(max(int(y + 0.5), 0), h - 1)
            # Major eigenvector of [[a, b], [b, -a]] by the half-angle formulas.
            if grad:
                a = gradient[row, col, 0]
                b = gradient[row, col, 1]
            else:
                a = tensor[row, col, 0]
                b = tensor[row, col, 1]
            mag = np.sqrt(a * a + b * b)
            if grad and mag < weak:
                # Hertzmann: the stroke ends where the image is flat.
                break
            if mag > 1e-9:
                c = a / mag
                dx = np.sqrt(max(0.0, 0.5 * (1.0 + c)))
                dy = np.sqrt(max(0.0, 0.5 * (1.0 - c)))
                if b < 0.0:
                    dy = -dy
            else:
                dx = 0.0
                dy = 0.0
            if dx == 0.0 and dy == 0.0:
                if k == 1:
                    break
                dx = last_dx
                dy = last_dy
            else:
                if last_dx * dx + last_dy * dy < 0.0:
                    dx = -dx
                    dy = -dy
                if k > 1:
                    dx = fc * dx + (1.0 - fc) * last_dx
                    dy = fc * dy + (1.0 - fc) * last_dy
                    norm = np.sqrt(dx * dx + dy * dy)
                    if norm == 0.0:
                        break
                    dx /= norm
                    dy /= norm
            nx = x + r * dx
            ny = y + r * dy
            if nx < 0.0 or ny < 0.0 or nx > w - 1 or ny > h - 1:
                break
            col = int(nx + 0.5)
            row = int(ny + 0.5)
            if col > w - 1:
                col = w - 1
            if row > h - 1:
                row = h - 1
            if use_labels and labels[row, col] != region:
                break
            if k > lmin and not blank:
                if _dist2(reference, row, col, canvas[row, col, 0], canvas[row, col, 1],
                          canvas[row, col, 2]) < _dist2(reference, row, col, c0, c1, c2):
                    break
            x = nx
            y = ny
            out[i, count, 0] = x
            out[i, count, 1] = y
            count += 1
            last_dx = dx
            last_dy = dy
        counts[i] = count


def trace_strokes(seeds, colors, radius, *, reference, canvas, tensor, min_length,
                  max_length, curvature_filter, labels=None, gradient=None,
                  use_gradient=False, blank=False, initial_direction=None):
    """Trace every stroke of a layer along a direction field.

    Parameters
    ----------
    seeds : (N, 2) float32 ndarray
        Start points ``(x, y)`` in pixels.
    colors : (N, 3) float32 ndarray
        Stroke colours (used by the colour stopping test).
    radius : (N,) float32 ndarray or float
        Brush radius; also the step between control points.
    reference : (H, W, 3) float32 ndarray
        Blurred reference image of the layer.
    canvas : (H, W, 3) float32 ndarray
        The painting so far.
    tensor : (H, W, 2) float32 ndarray
        Edge tensor components ``(µ cos θ, µ sin θ)`` (see
        :class:`painter.fields.tensor.EdgeField`); strokes follow its major
        eigenvector, and µ = 0 marks a degenerate point.
    min_length, max_length : (N,) int ndarray or int
        Control-point counts (beyond the seed) as in PAINTSTROKE.
    curvature_filter : (N,) float32 ndarray or float
        f_c in [0, 1].
    labels : (H, W) int32 ndarray, optional
        Region map; a stroke stops before leaving its seed's region.
    gradient : (H, W, 2) float32 ndarray, optional
        Edge tensor of the reference's own Sobel gradient
        (:func:`painter.fields.gradients.edge_tensor`, µ = |∇I| in intensity per
        pixel), followed by the strokes with ``use_gradient``.  Such a
        stroke ends where ``radius · 2040 · |∇I| < 1``: Hertzmann's
        ``length · |Sobel| < 1`` on 0-255 intensities (the unnormalised
        Sobel kernel is eight times the derivative).
    use_gradient : (N,) bool ndarray or bool
        Which strokes follow ``gradient`` (Hertzmann) rather than ``tensor``
        (Kagaya, where a vanishing field keeps the last direction).
    blank : bool
        The canvas is still bare (the first layer): it counts as infinitely
        far from every colour, so the colour test never ends a stroke, as in
        Hertzmann's code, where unpainted pixels have an infinite error.
    initial_direction : (N, 2) float32 ndarray, optional
        A previous direction of each stroke (a video stroke's first step in
        the last frame, seed 002 §5.2.2): the first step is flipped when it
        turns more than 90° from it.  Zero rows (the default) impose nothing.

    Returns
    -------
    points : (P, 2) float32 ndarray
        Control points of all strokes, concatenated.
    offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``points[offsets[i]:offsets[i + 1]]`` (at least the seed).
    """
    seeds = np.ascontiguousarray(seeds, np.float32).reshape(-1, 2)
    n = len(seeds)
    h, w = reference.shape[:2]
    if canvas.shape != reference.shape or tensor.shape != (h, w, 2):
        raise ValueError("reference, canvas and tensor must share the image size, got "
                         f"{reference.shape}, {canvas.shape}, {tensor.shape}")
    per = lambda v, dt: np.ascontiguousarray(np.broadcast_to(np.asarray(v, dt), (n,)))
    radius = per(radius, np.float32)
    min_len = per(min_length, np.int64)
    max_len = per(max_length, np.int64)
    curv = per(curvature_filter, np.float32)
    use_grad = per(use_gradient, np.bool_)
    if use_grad.any():
        if gradient is None or gradient.shape != (h, w, 2):
            raise ValueError("strokes that follow the gradient need a gradient tensor of "
                             f"shape {(h, w, 2)}, got "
                             f"{None if gradient is None else gradient.shape}")
        gradient = np.ascontiguousarray(gradient, np.float32)
    else:
        gradient = np.zeros((1, 1, 2), np.float32)
    # Hertzmann's stop: length * |Sobel_255| < 1 with Sobel_255 = 2040 |∇I|.
    min_strength = (1.0 / (2040.0 * np.maximum(radius, 1e-6))).astype(np.float32)
    use_labels = labels is not None
    if use_labels:
        labels = np.ascontiguousarray(labels, np.int32)
        if labels.shape != (h, w):
            raise ValueError(f"labels must have shape {(h, w)}, got {labels.shape}")
    else:
        labels = np.zeros((1, 1), np.int32)
    if initial_direction is None:
        initial = np.zeros((n, 2), np.float32)
    else:
        initial = np.ascontiguousarray(initial_direction, np.float32).reshape(n, 2)
    longest = int(max_len.max()) if n else 0
    out = np.empty((n, longest + 1, 2), np.float32)
    counts = np.empty(n, np.int64)
    if n:
        _trace(seeds, np.ascontiguousarray(colors, np.float32), radius, min_len, max_len,
               curv, np.ascontiguousarray(reference, np.float32),
               np.ascontiguousarray(canvas, np.float32),
               np.ascontiguousarray(tensor, np.float32), gradient, use_grad, min_strength,
               bool(blank), labels, use_labels, initial, out, counts)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    # Gather the used rows: point j of stroke i sits at out[i, j].
    flat = np.repeat(np.arange(n, dtype=np.int64) * (longest + 1) - offsets[:-1], counts)
    flat += np.arange(offsets[-1], dtype=np.int64)
    return out.reshape(-1, 2)[flat], offsets
