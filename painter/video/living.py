"""Stroke lists over time (seed 002, §5.2.2): strokes that live across frames.

The first frame's strokes are planned as for an image
(:func:`painter.strokes.planning.plan_layer`); every later frame updates the
list rather than regenerating it, in four phases:

move
    each stroke's seed point is carried by the optical flow
    (:func:`move_strokes`);
removal
    a stroke is removed when its seed has left the canvas, its lifetime is
    spent, or its cell of the layer's spatial binning holds more strokes
    than its capacity, the extra strokes being those drawn earliest
    (:func:`cull_strokes`);
update
    its colour is re-sampled at the new seed with the stroke's own jitter,
    its orientation re-read from the field and flipped when it turns more
    than 90° (the tracer's ``initial_direction``);
addition
    new strokes go only where the layer's *stroke image* says the canvas is
    uncovered, ``stroke_image[p] > c_bgfg`` (eq 5.1, :func:`stroke_image`),
    in the cells of the same binning; they join the back of the list, which
    is drawn first (under the strokes that survive), and only they are
    ordered (random or colour rules), so orderings do not flicker.

:class:`StrokeState` is the whole per-frame state of a video painting: with
it, painting can resume at the next frame.
"""

from __future__ import annotations

import io

import cv2
import numpy as np

from ..errors import VideoError

__all__ = ["StrokeState", "stroke_image", "move_strokes", "cull_strokes", "binning_grid",
           "first_directions", "INFINITE_LIFE"]

#: Lifetime of strokes that never expire (the bottom layer by default).
INFINITE_LIFE = np.int32(2 ** 30)

_FIELDS = (("seed", np.float32, (2,)), ("direction", np.float32, (2,)),
           ("noise", np.float32, (6,)), ("texture", np.uint32, ()),
           ("life", np.int32, ()), ("layer", np.int16, ()), ("born", np.int32, ()))


class StrokeState:
    """The living strokes of a video painting after one frame, in drawing order.

    Attributes
    ----------
    seed : (N, 2) float32
        Seed points ``(x, y)`` (jittered at birth, then moved by the flow).
    direction : (N, 2) float32
        Unit direction of each stroke's first step in its last frame
        (zero for a dab), for the 90° flip test.
    noise : (N, 6) float32
        The stroke's colour jitter (:func:`painter.strokes.color.stroke_colors`).
    texture : (N,) uint32
        Seed of its bristle pattern.
    life : (N,) int32
        Frames left (:data:`INFINITE_LIFE` for strokes that never expire).
    layer : (N,) int16
    born : (N,) int32
        Frame at which the stroke was added.
    frame : int
        The frame these strokes were painted at.
    """

    __slots__ = tuple(name for name, _, _ in _FIELDS) + ("frame",)

    def __init__(self, *, frame, **arrays):
        n = None
        for name, dtype, tail in _FIELDS:
            value = np.ascontiguousarray(arrays[name], dtype).reshape((-1,) + tail)
            if n is None:
                n = len(value)
            elif len(value) != n:
                raise VideoError(f"stroke state {name} has {len(value)} rows, expected {n}")
            setattr(self, name, value)
        self.frame = int(frame)

    @classmethod
    def empty(cls, *, frame=-1):
        return cls(frame=frame, **{name: np.zeros((0,) + tail, dtype)
                                   for name, dtype, tail in _FIELDS})

    def __len__(self):
        return len(self.seed)

    def take(self, index):
        return StrokeState(frame=self.frame, **{name: getattr(self, name)[index]
                                                for name, _, _ in _FIELDS})

    @classmethod
    def concatenate(cls, states, *, frame):
        states = list(states)
        if not states:
            return cls.empty(frame=frame)
        return cls(frame=frame, **{name: np.concatenate([getattr(s, name) for s in states])
                                   for name, _, _ in _FIELDS})

    def with_frame(self, frame):
        return StrokeState(frame=frame, **{name: getattr(self, name) for name, _, _ in _FIELDS})

    # ------------------------------------------------------------ storage
    def to_bytes(self):
        """Lossless ``.npz`` bytes (what a job stores after every frame)."""
        buf = io.BytesIO()
        np.savez(buf, frame=np.int64(self.frame),
                 **{name: getattr(self, name) for name, _, _ in _FIELDS})
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data):
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as z:
                return cls(frame=int(z["frame"]), **{name: z[name] for name, _, _ in _FIELDS})
        except (OSError, KeyError, ValueError) as exc:
            raise VideoError(f"not a stored stroke state: {exc}") from None

    def __eq__(self, other):
        if not isinstance(other, StrokeState):
            return NotImplemented
        return self.frame == other.frame and all(
            np.array_equal(getattr(self, n), getattr(other, n)) for n, _, _ in _FIELDS)

    def __repr__(self):
        return f"StrokeState({len(self)} strokes at frame {self.frame})"


# ------------------------------------------------------------------ move
def move_strokes(state, flow):
    """Carry every seed by the flow and spend one frame of every lifetime.

    Parameters
    ----------
    state : StrokeState
    flow : (H, W, 2) float32 ndarray
        Forward flow from the state's frame to the next.

    Returns
    -------
    StrokeState
        A new state (the input is not modified).
    """
    from .flow import sample_flow

    moved = state.take(slice(None))
    moved.seed = state.seed + sample_flow(flow, state.seed)
    moved.life = np.where(state.life >= INFINITE_LIFE, state.life, state.life - 1)
    return moved


# --------------------------------------------------------------- removal
def binning_grid(layer, *, grid_factor, min_stroke_size):
    """Cell side (pixels) of layer ``layer``'s spatial binning: the planning grid
    ``grid_factor · d_min / 2^(layer + 1)`` (µ/2^i), fixed for the whole clip."""
    return max(1, int(round(grid_factor * min_stroke_size * 0.5 ** (layer + 1))))


def cell_index(seed, grid, shape):
    """Flat cell index of each seed in a grid of ``grid``-pixel cells."""
    h, w = shape
    nx = -(-w // grid)
    col = np.clip(np.floor(seed[:, 0] / grid).astype(np.int64), 0, nx - 1)
    row = np.clip(np.floor(seed[:, 1] / grid).astype(np.int64), 0, -(-h // grid) - 1)
    return row * nx + col


def cull_strokes(state, *, shape, grids, capacity):
    """Remove strokes outside the canvas, whose lifetime is spent, or over capacity.

    Parameters
    ----------
    state : StrokeState
        Strokes in drawing order (layer by layer).
    shape : (int, int)
        ``(H, W)`` of the canvas.
    grids : sequence of int
        Cell side of each layer's binning (:func:`binning_grid`).
    capacity : int
        Most strokes a cell keeps; of more, those drawn last stay.

    Returns
    -------
    kept : StrokeState
    removed : dict of str to int
        How many were removed for each reason (``outside``, ``lifetime``,
        ``capacity``).
    """
    h, w = shape
    x, y = state.seed[:, 0], state.seed[:, 1]
    inside = (x >= 0) & (y >= 0) & (x <= w - 1) & (y <= h - 1)
    alive = state.life > 0
    keep = inside & alive
    over = np.zeros(len(state), bool)
    layers = state.layer.astype(np.int64)
    for i, grid in enumerate(grids):
        idx = np.nonzero(keep & (layers == i))[0]
        if len(idx) <= capacity:
            continue
        cells = cell_index(state.seed[idx], grid, shape)
        # Within a cell, rank the strokes from the last drawn (rank 0) backwards.
        order = np.lexsort((-idx, cells))
        sorted_cells = cells[order]
        first = np.r_[0, np.nonzero(np.diff(sorted_cells))[0] + 1]
        start = np.repeat(first, np.diff(np.r_[first, len(order)]))
        rank = np.arange(len(order)) - start
        over[idx[order[rank >= capacity]]] = True
    removed = {"outside": int(np.count_nonzero(~inside)),
               "lifetime": int(np.count_nonzero(inside & ~alive)),
               "capacity": int(np.count_nonzero(over))}
    return state.take(np.nonzero(keep & ~over)[0]), removed


# ----------------------------------------------------------- stroke image
_SHIFT = 4          # sub-pixel bits of cv2.polylines' coordinates


def stroke_image(strokes, shape):
    """Kagaya's stroke image of a layer: how much paint covers each pixel.

    Strokes are drawn black over a white ground with their opacity, as lines
    of their brush width (``2 r`` px, round joins and caps, which OpenCV draws
    about half a pixel wider) along the
    control polygon, by OpenCV, in groups of one radius (to 0.5 px) and one
    opacity (to 1/32); the result is the darkness ``1 - Π (1 - α_g m_g)``
    over the groups' masks (strokes of one group that overlap count once).

    Parameters
    ----------
    strokes : StrokeSet
    shape : (int, int)

    Returns
    -------
    (H, W) float32 ndarray in [0, 1]
        0 where no stroke is, about 1 under an opaque stroke.
    """
    h, w = shape
    trans = np.ones((h, w), np.float32)
    n = len(strokes)
    if n == 0:
        return 1.0 - trans
    # A dab (one point) is a line from the point to itself.
    lengths = strokes.lengths
    dab = lengths == 1
    idx = np.arange(len(strokes.points))
    extra = strokes.offsets[:-1][dab]
    pts = strokes.points[np.sort(np.concatenate([idx, extra]))]
    new_len = lengths + dab
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(new_len, out=offsets[1:])
    fixed = np.rint(pts * (1 << _SHIFT)).astype(np.int32)
    lines = np.split(fixed.reshape(-1, 1, 2), offsets[1:-1])
    width = np.maximum(1, np.rint(2 * strokes.radius)).astype(np.int64)
    alpha = np.clip(np.rint(strokes.color[:, 3] * 32), 0, 32).astype(np.int64)
    group = width * 64 + alpha
    mask = np.zeros((h, w), np.uint8)
    for g in np.unique(group):
        members = np.nonzero(group == g)[0]
        a = (g % 64) / 32.0
        if a <= 0:
            continue
        mask[:] = 0
        cv2.polylines(mask, [lines[i] for i in members], False, 255,
                      thickness=int(g // 64), lineType=cv2.LINE_8, shift=_SHIFT)
        trans *= np.where(mask > 0, np.float32(1.0 - a), np.float32(1.0))
    return 1.0 - trans


def first_directions(strokes, previous=None):
    """(N, 2) float32 unit direction of each stroke's first step; strokes with one
    point keep ``previous`` (or zero)."""
    n = len(strokes)
    out = np.zeros((n, 2), np.float32) if previous is None else \
        np.array(previous, np.float32, copy=True).reshape(n, 2)
    if n == 0:
        return out
    lengths = strokes.lengths
    has = lengths > 1
    start = strokes.offsets[:-1][has]
    step = strokes.points[start + 1] - strokes.points[start]
    norm = np.linalg.norm(step, axis=1, keepdims=True)
    out[has] = step / np.maximum(norm, 1e-9)
    return out
