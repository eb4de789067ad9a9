"""The element tensors: eqs 4.9-4.14 and their accumulation (numba).

Tensors are stored as in :mod:`painter.fields`: the symmetric traceless
tensor ``[[a, b], [b, -a]] = µ [[cos θ, sin θ], [sin θ, -cos θ]]`` is kept as
its components ``(a, b)`` and its major eigenvector points at angle ``θ/2``.

Element patterns (eqs 4.9-4.14)
-------------------------------
With ``(x, y) = p - p0`` expressed in the element's frame (rotated by
``-α``) and the weight ``w(p) = exp(-d |p - p0|²)``::

    wedge      (4.9)   [[x,  y], [ y, -x]]                          index +1/2
    trisector  (4.10)  [[x, -y], [-y, -x]]                          index -1/2
    node       (4.11)  [[x²-y², 2xy], [2xy, -(x²-y²)]]             index +1
    center     (4.12)  [[y²-x², -2xy], [-2xy, -(y²-x²)]]           index +1
    saddle     (4.13)  [[x²-y², -2xy], [-2xy, -(x²-y²)]]           index -1
    regular    (4.14)  µ [[cos θ, sin θ], [sin θ, -cos θ]], θ = 2α

The extracted thesis text lost the minus signs and matrix layout of eqs
4.9-4.13 (the wedge and the trisector both read "x y y x"; node, center
and saddle keep only their entries' monomials), so the signs above are
Zhang et al.'s basis tensor fields (2007, §4); they agree with every entry
the extraction kept and give the patterns and indices the thesis describes
(tested).  The
thesis' regular element takes a vector ``(V_x, V_y)`` with
``θ = 2 atan(V_y / V_x)`` and ``µ = |V|``; here the direction is the
element's ``rotation`` and ``µ`` its ``strength``.

An element's ``rotation`` is in degrees, like every angle of the engine's
interface; the formulas use it in radians, ``α = rotation · π / 180``,
converted in one place (:func:`_element_tables`).

Two deliberate departures from the raw formulas, both documented on
:func:`element_tensor`:

* the singular patterns are *normalised*: Zhang's polynomials have magnitude
  ``r`` (wedge, trisector) or ``r²`` (node, center, saddle), which depends on
  pixel units and vanishes at ``p0``, where the image field would then win
  and move the singularity.  We divide by that magnitude, so an element's
  magnitude is ``strength × w(p)`` (direction unchanged, 0 exactly at
  ``p0``);
* the rotation is applied as ``T'(p) = R T(R⁻¹ (p - p0)) Rᵀ``: the pattern
  turns rigidly about ``p0``, which adds ``2α`` to ``θ``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .elements import DesignElement, DesignError

__all__ = ["element_tensor"]

# Weights below exp(-88) are below float32's smallest normal number: elements
# are evaluated only inside the box where d r² <= this.
_CUTOFF = 88.0

# Singular patterns in polar form: with φ the angle of p - p0, the pattern
# of eqs 4.9-4.13 has θ = k φ (+ π for the center); turning it by α gives
# θ = k (φ - α) + 2α.
_ORDER = {"wedge": 1, "trisector": -1, "node": 2, "center": 2, "saddle": -2}


def _element_box(element, shape):
    """Row/column slices of the pixels where the element's weight is not negligible."""
    height, width = shape
    reach = min(math.sqrt(_CUTOFF / element.decay), 4.0 * (height + width))
    c0 = max(0, math.floor(element.x - reach))
    c1 = min(width, math.ceil(element.x + reach) + 1)
    r0 = max(0, math.floor(element.y - reach))
    r1 = min(height, math.ceil(element.y + reach) + 1)
    return slice(r0, max(r0, r1)), slice(c0, max(c0, c1))


def _element_tables(elements, regions, shape):
    """Per-element parameters and separable weight tables for :func:`_accumulate`.

    The Gaussian weight is separable, ``exp(-d r²) = exp(-d dx²) exp(-d dy²)``,
    so each element needs one row table and one column table.
    """
    height, width = shape
    n = len(elements)
    order = np.zeros(n, np.int64)
    params = np.zeros((n, 4), np.float64)           # x, y, cos(shift), sin(shift)
    boxes = np.zeros((n, 4), np.int64)              # r0, r1, c0, c1
    wx = np.zeros((n, width), np.float32)
    wy = np.zeros((n, height), np.float32)
    cols = np.arange(width, dtype=np.float64)
    rows = np.arange(height, dtype=np.float64)
    for j, e in enumerate(elements):
        k = _ORDER.get(e.kind, 0)
        alpha = math.radians(e.rotation)     # the one place degrees become radians
        # θ = k (φ - α) + 2α (+ π for the center); a regular element has θ = 2α.
        shift = (2 - k) * alpha + (math.pi if e.kind == "center" else 0.0)
        order[j] = k
        params[j] = (e.x, e.y, math.cos(shift), math.sin(shift))
        r, c = _element_box(e, shape)
        boxes[j] = (r.start, r.stop, c.start, c.stop)
        wx[j] = np.exp(-e.decay * (cols - e.x) ** 2)
        wy[j] = np.exp(-e.decay * (rows - e.y) ** 2) * e.strength
    return order, params, boxes, wx, wy, np.asarray(regions, np.int64)


@numba.njit(cache=True, nogil=True, parallel=True)
def _accumulate(tensor, labels, use_labels, order, params, boxes, wx, wy, regions):
    # Adds every element's weighted unit pattern to ``tensor`` (in place),
    # masked to its region when ``use_labels``; rows in parallel, one fused
    # pass with no temporaries.
    h = tensor.shape[0]
    n = order.shape[0]
    for r in numba.prange(h):
        for j in range(n):
            if r < boxes[j, 0] or r >= boxes[j, 1]:
                continue
            row_weight = wy[j, r]
            if row_weight == 0.0:
                continue
            k = order[j]
            x0 = params[j, 0]
            dy = r - params[j, 1]
            cs = params[j, 2]
            sn = params[j, 3]
            region = regions[j]
            for c in range(boxes[j, 2], boxes[j, 3]):
                if use_labels and labels[r, c] != region:
                    continue
                weight = row_weight * wx[j, c]
                if weight == 0.0:
                    continue
                if k == 0:
                    ca = 1.0
                    sa = 0.0
                else:
                    dx = c - x0
                    r2 = dx * dx + dy * dy
                    if r2 == 0.0:
                        continue                 # the degenerate point itself
                    if k == 1 or k == -1:
                        inv = 1.0 / math.sqrt(r2)    # (cos φ, sin φ)
                        ca = dx * inv
                        sa = dy * inv
                    else:
                        inv = 1.0 / r2               # (cos 2φ, sin 2φ)
                        ca = (dx * dx - dy * dy) * inv
                        sa = 2.0 * dx * dy * inv
                    if k < 0:
                        sa = -sa                     # θ = -|k| φ
                tensor[r, c, 0] += weight * (cs * ca - sn * sa)
                tensor[r, c, 1] += weight * (sn * ca + cs * sa)


def add_elements(tensor, elements, regions, labels):
    """Add ``elements`` (masked to ``regions[j]`` when ``labels`` is given) to ``tensor``.

    ``tensor`` is (H, W, 2) float32 and is changed in place (the caller's
    own buffer); ``labels`` is (H, W) int or None.
    """
    if not elements:
        return
    tables = _element_tables(elements, regions, tensor.shape[:2])
    use_labels = labels is not None
    lab = np.ascontiguousarray(labels, np.int32) if use_labels else np.zeros((1, 1), np.int32)
    _accumulate(tensor, lab, use_labels, *tables)


def element_tensor(element, shape):
    """Tensor components of one element's pattern over an image.

    The patterns are eqs 4.9-4.14 with Zhang et al.'s (2007) signs (see the
    module docstring): ``strength × exp(-d |p - p0|²)`` times the pattern
    tensor normalised to unit magnitude, turned rigidly by ``rotation``
    about ``p0``.  The magnitude is therefore ``strength`` at ``p0``'s
    neighbourhood and ``strength / e`` at the element's radius; the value at
    ``p0`` itself (a degenerate point, direction undefined) is 0.  The
    element is not masked to its region here (see
    :func:`painter.fields.design.design_field`).  Evaluated by the fused
    numba kernel of :func:`add_elements`, which
    :func:`~painter.fields.design.design_field` runs on all its elements at
    once (separable Gaussian, no temporaries).

    Parameters
    ----------
    element : DesignElement
    shape : (int, int)
        ``(H, W)`` of the image.

    Returns
    -------
    (H, W, 2) float32 ndarray
        ``(µ cos θ, µ sin θ)`` per pixel; exactly 0 where
        ``d |p - p0|² > 88`` (below float32's normal range).
    """
    if not isinstance(element, DesignElement):
        raise DesignError(f"element must be a DesignElement, got {type(element).__name__}",
                          field="element")
    height, width = (int(s) for s in shape[:2])
    if height <= 0 or width <= 0:
        raise DesignError(f"shape must be positive, got {tuple(shape)!r}", field="shape")
    out = np.zeros((height, width, 2), np.float32)
    add_elements(out, [element], [0], None)
    return out
