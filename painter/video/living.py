"""Stroke lists over time (seed 002, §5.2.2): strokes that live across frames.

The first frame's strokes are planned as for an image
(:func:`painter.strokes.planning.plan_layer`); every later frame updates the
list rather than regenerating it, in four phases:

move
    each stroke's control points (its seed first) are carried by the optical
    flow (:func:`move_strokes`);
removal
    a stroke is removed when its seed has left the canvas, its lifetime is
    spent, or its cell of the layer's spatial binning holds more strokes
    than its capacity, the extra strokes being those drawn earliest
    (:func:`cull_strokes`);
update
    its colour is re-sampled at the new seed with the stroke's own jitter,
    its orientation re-read from the field at the seed: a stroke whose field
    turned by more than ``retrace_angle`` (or whose brush changed size) is
    traced again, its first step flipped when it turns more than 90° from
    the last one (the tracer's ``initial_direction``); the others keep the
    shape the flow gave them, so noise in the field does not make strokes
    wriggle;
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
from ..strokes.strokeset import StrokeSet

__all__ = ["StrokeState", "stroke_image", "move_strokes", "cull_strokes", "binning_grid",
           "first_directions", "INFINITE_LIFE"]

#: Lifetime of strokes that never expire (the bottom layer by default).
INFINITE_LIFE = np.int32(2 ** 30)

_EXTRA = (("direction", np.float32, (2,)), ("noise", np.float32, (6,)),
          ("life", np.int32, ()), ("born", np.int32, ()))
_SET = ("points", "offsets", "radius", "color", "layer", "texture")


class StrokeState:
    """The living strokes of a video painting after one frame, in drawing order.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes as drawn in that frame (layer by layer); each stroke's
        first control point is its seed.
    direction : (N, 2) float32
        Unit direction of each stroke's first step when it was last traced
        (zero for a dab), for the 90° flip test and the re-trace test.
    noise : (N, 6) float32
        The stroke's colour jitter (:func:`painter.strokes.color.stroke_colors`).
    life : (N,) int32
        Frames left (:data:`INFINITE_LIFE` for strokes that never expire).
    born : (N,) int32
        Frame at which the stroke was added.
    frame : int
        The frame these strokes were painted at.
    """

    __slots__ = ("strokes",) + tuple(name for name, _, _ in _EXTRA) + ("frame",)

    def __init__(self, strokes, *, frame, **arrays):
        if not isinstance(strokes, StrokeSet):
            raise VideoError(f"a stroke state holds a StrokeSet, got {type(strokes).__name__}")
        self.strokes = strokes
        n = len(strokes)
        for name, dtype, tail in _EXTRA:
            value = np.ascontiguousarray(arrays[name], dtype).reshape((-1,) + tail)
            if len(value) != n:
                raise VideoError(f"stroke state {name} has {len(value)} rows, expected {n}")
            setattr(self, name, value)
        self.frame = int(frame)

    @classmethod
    def empty(cls, *, frame=-1, width=1, height=1):
        return cls(StrokeSet.empty(width=width, height=height), frame=frame,
                   **{name: np.zeros((0,) + tail, dtype) for name, dtype, tail in _EXTRA})

    def __len__(self):
        return len(self.strokes)

    @property
    def seed(self):
        """(N, 2) float32 seed points ``(x, y)``: each stroke's first control point."""
        return self.strokes.points[self.strokes.offsets[:-1]]

    @property
    def layer(self):
        return self.strokes.layer

    @property
    def texture(self):
        return self.strokes.texture

    def take(self, index):
        index = np.asarray(index, np.int64)
        return StrokeState(self.strokes.take(index), frame=self.frame,
                           **{name: getattr(self, name)[index] for name, _, _ in _EXTRA})

    def replace(self, **changes):
        values = {name: getattr(self, name) for name, _, _ in _EXTRA}
        values.update({k: v for k, v in changes.items() if k not in ("strokes", "frame")})
        return StrokeState(changes.get("strokes", self.strokes),
                           frame=changes.get("frame", self.frame), **values)

    @classmethod
    def concatenate(cls, states, *, frame, width, height):
        states = list(states)
        if not states:
            return cls.empty(frame=frame, width=width, height=height)
        return cls(StrokeSet.concatenate([s.strokes for s in states], width=width,
                                         height=height), frame=frame,
                   **{name: np.concatenate([getattr(s, name) for s in states])
                      for name, _, _ in _EXTRA})

    # ------------------------------------------------------------ storage
    def to_bytes(self):
        """Lossless ``.npz`` bytes (what a job stores after every frame)."""
        buf = io.BytesIO()
        s = self.strokes
        np.savez(buf, frame=np.int64(self.frame), size=np.array([s.width, s.height]),
                 **{name: getattr(s, name) for name in _SET},
                 **{name: getattr(self, name) for name, _, _ in _EXTRA})
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data):
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as z:
                w, h = (int(v) for v in z["size"])
                strokes = StrokeSet(*(z[name] for name in _SET), width=w, height=h)
                return cls(strokes, frame=int(z["frame"]),
                           **{name: z[name] for name, _, _ in _EXTRA})
        except (OSError, KeyError, ValueError) as exc:
            raise VideoError(f"not a stored stroke state: {exc}") from None

    def __eq__(self, other):
        if not isinstance(other, StrokeState):
            return NotImplemented
        return self.frame == other.frame and self.strokes == other.strokes and all(
            np.array_equal(getattr(self, n), getattr(other, n)) for n, _, _ in _EXTRA)

    def __repr__(self):
        return f"StrokeState({len(self)} strokes at frame {self.frame})"


# ------------------------------------------------------------------ move
def move_strokes(state, flow):
    """Carry every control point by the flow and spend one frame of every lifetime.

    Parameters
    ----------
    state : StrokeState
    flow : (H, W, 2) float32 ndarray
        Forward flow from the state's frame to the next.

    Returns
    -------
    StrokeState
        A new state (the input is not modified): the strokes keep their shape
        as the picture moves under them (their seeds move with the flow).
    """
    from .flow import sample_flow

    s = state.strokes
    points = s.points + sample_flow(flow, s.points)
    moved = StrokeSet(points, s.offsets, s.radius, s.color, s.layer, s.texture,
                      width=s.width, height=s.height)
    life = np.where(state.life >= INFINITE_LIFE, state.life, state.life - 1)
    return state.replace(strokes=moved, life=life)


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
    seed = state.seed
    x, y = seed[:, 0], seed[:, 1]
    inside = (x >= 0) & (y >= 0) & (x <= w - 1) & (y <= h - 1)
    alive = state.life > 0
    keep = inside & alive
    over = np.zeros(len(state), bool)
    layers = state.layer.astype(np.int64)
    for i, grid in enumerate(grids):
        idx = np.nonzero(keep & (layers == i))[0]
        if len(idx) <= capacity:
            continue
        cells = cell_index(seed[idx], grid, shape)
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
    about half a pixel wider) along the control polygon, by OpenCV, in groups
    of one radius (to 0.5 px) and one opacity (to 1/32); the result is the
    darkness ``1 - Π (1 - α_g m_g)`` over the groups' masks (strokes of one
    group that overlap count once).  Groups of wide brushes (radius >= 3 px)
    are drawn at half or quarter resolution and scaled back: their coverage
    is the same to a pixel and costs a fraction.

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
    width = np.maximum(1, np.rint(2 * strokes.radius)).astype(np.int64)
    alpha = np.clip(np.rint(strokes.color[:, 3] * 32), 0, 32).astype(np.int64)
    group = width * 64 + alpha
    starts, stops = offsets[:-1].tolist(), offsets[1:].tolist()
    for g in np.unique(group):
        a = (g % 64) / 32.0
        if a <= 0:
            continue
        thick = int(g // 64)
        down = 4 if thick >= 12 else 2 if thick >= 6 else 1
        sh, sw = -(-h // down), -(-w // down)
        fixed = np.rint(pts * ((1 << _SHIFT) / down) + ((1 << _SHIFT) * (0.5 / down - 0.5))
                        ).astype(np.int32).reshape(-1, 1, 2)
        members = np.nonzero(group == g)[0].tolist()
        mask = np.zeros((sh, sw), np.uint8)
        cv2.polylines(mask, [fixed[starts[i]:stops[i]] for i in members], False, 255,
                      thickness=max(1, round(thick / down)), lineType=cv2.LINE_8,
                      shift=_SHIFT)
        if down > 1:
            mask = cv2.resize(mask, (sw * down, sh * down),
                              interpolation=cv2.INTER_NEAREST)[:h, :w]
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
