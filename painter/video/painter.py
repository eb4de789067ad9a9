"""Video painting: the layered painter with strokes that live across frames.

:func:`paint_frames` paints frames ``start .. stop - 1`` of a clip and yields
one :class:`PaintedFrame` per frame:

* the first frame is painted as an image, by the layered painter's own
  planning, tracing, ordering and rendering (with ``field_window=1`` and
  seed s, frame 0 *is* ``painter.paint(frame0, style, seed=s)``);
* every later frame updates the stroke list (:mod:`painter.video.living`:
  move, removal, update, addition) and renders it layer by layer.

Styles, regions and design elements may change over time
(:mod:`painter.video.keyframes`).  Stroke directions come from the
frame's edge field (or Sobel gradient, or designed field), smoothed over a
window of ``field_window`` frames (5) whose fields are warped into the frame
by the flow.

Every frame k draws from its own generator (``child_generator(seed, 2^24 + k)``;
frame 0 from ``seed`` itself, as an image painting does), and the whole state
between frames is the :class:`~painter.video.living.StrokeState`, so a
painting resumed from a stored state gives the frames an uninterrupted one
gives (:func:`paint_to_directory`).  A long clip can be split into chunks
(:mod:`painter.video.chunks`) that start afresh and are blended where they
overlap.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import PainterError, VideoError
from ..fields.design.compose import design_field
from ..fields.tensor import edge_field
from ..order.rules import OrderingError, order_strokes, parse_ordering
from ..painters.layered.painter import _gradient_tensor, _reference
from ..painters.result import CANVAS_COLOR, Progress
from ..parameters import ParameterSet, param
from ..render.lighting import apply_lighting
from ..render.raster import render_strokes
from ..rng import check_random_state, check_seed, child_generator
from ..strokes.color import stroke_colors
from ..strokes.planning import plan_layer
from ..strokes.strokeset import StrokeSet
from ..strokes.tracing import trace_strokes
from ..style.parameters import Style
from .flow import compute_flow
from .keyframes import Keyframes, RegionTrack
from .living import (
    INFINITE_LIFE,
    StrokeState,
    binning_grid,
    cull_strokes,
    first_directions,
    move_strokes,
    stroke_image,
)

__all__ = ["VideoOptions", "PaintedFrame", "paint_frames", "paint_video", "VideoPainting",
           "frame_generator", "FLOW_CHOICES"]

FLOW_CHOICES = ("dis", "farneback")
_FRAME_KEY = 1 << 24
_RENDER_KEYS = ("bristle", "texture_scale", "brush_height", "stroke_height")


@dataclass(frozen=True)
class VideoOptions(ParameterSet):
    """How strokes live over time (seed 002, §5.2.2)."""

    capacity: int = param(1, 1, 16, "video", "Cell capacity",
                          "Most strokes of a layer whose seeds share one cell of its spatial "
                          "binning; extra strokes (those drawn earliest) are removed.",
                          integer=True)
    lifetime: int = param(24, 1, 10000, "video", "Lifetime",
                          "Frames an upper-layer stroke lives; each is given between half "
                          "of this and all of it at birth, so they do not expire together.",
                          integer=True, unit="frames")
    bottom_lifetime: int = param(0, 0, 10000, "video", "Bottom lifetime",
                                 "Lifetime of bottom-layer strokes (0: they live as long as "
                                 "they stay on the canvas and within capacity).",
                                 integer=True, unit="frames")
    coverage_threshold: float = param(0.5, 0.0, 1.0, "video", "Coverage threshold",
                                      "c_bgfg of eq 5.1: a pixel whose stroke image exceeds "
                                      "it is covered and gets no new stroke.")
    field_window: int = param(5, 1, 15, "video", "Field window",
                              "Frames over which the stroke-direction field is smoothed "
                              "(odd; the neighbours are warped by the flow).",
                              integer=True, unit="frames")
    retrace_angle: float = param(15.0, 0.0, 90.0, "video", "Re-trace angle",
                                 "A stroke moved by the flow keeps its shape until the "
                                 "field at its seed turns by more than this; then it is "
                                 "traced again (0: every frame).", unit="°")
    flow: int = param(0, 0, 1, "video", "Optical flow", "Dense optical flow method.",
                      integer=True, choices=FLOW_CHOICES)

    kind = "video option"

    def _check_joint(self):
        if self.field_window % 2 == 0:
            from ..errors import StyleError
            raise StyleError(f"video option 'field_window' must be odd, got "
                             f"{self.field_window}", field="field_window")

    @property
    def flow_method(self):
        return FLOW_CHOICES[self.flow]


def frame_generator(seed, frame):
    """The generator of frame ``frame`` of a video painting with ``seed``."""
    seed = check_seed(seed)
    return check_random_state(seed) if frame == 0 else child_generator(seed, _FRAME_KEY + frame)


@dataclass
class PaintedFrame:
    """One painted frame.

    Attributes
    ----------
    index : int
    canvas : (H, W, 3) float32 ndarray
        Lit painting.
    strokes : StrokeSet
        Its strokes in drawing order.
    state : StrokeState
        The living strokes after this frame (what resuming needs).
    stats : dict
        ``strokes``, ``added``, ``retraced``, ``removed`` (per reason) and
        ``seconds``.
    """

    index: int
    canvas: np.ndarray
    strokes: StrokeSet
    state: StrokeState
    stats: dict


class _Fields:
    """Per-frame references and smoothed direction fields of every layer."""

    def __init__(self, clip, flow, *, styles, regions, designs, n_layers, window,
                 needs_gradient, needs_field, smooth_reference=True, cuts=()):
        self.cuts = sorted({0, len(clip)} | {int(c) for c in cuts if 0 < c < len(clip)})
        self.smooth_reference = smooth_reference
        self.clip, self.flow = clip, flow
        self.styles, self.regions, self.designs = styles, regions, designs
        self.n_layers, self.half = n_layers, window // 2
        self.needs_gradient, self.needs_field = needs_gradient, needs_field
        self._raw = {}
        self._maps = {}
        h, w = clip.shape
        self._grid = np.stack(np.meshgrid(np.arange(w, dtype=np.float32),
                                          np.arange(h, dtype=np.float32)), -1)

    def frame(self, j):
        """Frame j, or (smoothing the references) the mean of the window's frames
        warped into it: one warp per neighbour serves every layer's reference."""
        if not self.smooth_reference:
            return self.clip.frame(j)
        key = ("frame", j)
        if key not in self._raw:
            lo, hi = self.window(j)
            acc = self.clip.frames[j].astype(np.float32)
            for m in range(lo, hi + 1):
                if m != j:
                    acc += self._warp(self.clip.frames[m], j, m)
            self._raw[key] = acc * np.float32(1 / (255 * (hi - lo + 1)))
        return self._raw[key]

    def window(self, k):
        shot = max(c for c in self.cuts if c <= k)
        end = min(c for c in self.cuts if c > k)
        return max(shot, k - self.half), min(end - 1, k + self.half)

    def raw(self, j, i):
        key = (j, i)
        if key not in self._raw:
            sm = self.styles(j)
            scale = 0.5 ** (i + 1)
            ref = _reference(self.clip.frame(j),
                             sm.values["blur_factor"] * sm.values["stroke_size"] * scale)
            design = self.designs(j)
            tensor = gradient = None
            if design is not None:
                tensor = design.tensor
            elif self.needs_field:
                radius = max(0.5, sm.max("stroke_size") * scale)
                labels = None if self.regions.uniform else self.regions.labels(j)
                tensor = edge_field(ref, sigma=1.0, scale=min(1.0, 1.0 / radius),
                                    labels=labels).tensor
            if self.needs_gradient:
                gradient = _gradient_tensor(ref)
            self._raw[key] = (ref, tensor, gradient)
        return self._raw[key]

    def _map(self, k, j):
        """Where each pixel of frame k is in frame j (chained flows)."""
        if (k, j) not in self._maps:
            step = 1 if j > k else -1
            prev = self._grid if j - step == k else self._map(k, j - step)
            m = j - 1 if step > 0 else j
            f = self.flow.at(m)
            moved = cv2.remap(f, prev[..., 0], prev[..., 1], cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)
            self._maps[(k, j)] = prev + step * moved
        return self._maps[(k, j)]

    def _warp(self, image, k, j):
        """``image`` of frame j warped into frame k (fixed-point maps, 1/32 px)."""
        key = ("fixed", k, j)
        if key not in self._maps:
            m = self._map(k, j)
            self._maps[key] = cv2.convertMaps(m[..., 0], m[..., 1], cv2.CV_16SC2)
        m1, m2 = self._maps[key]
        return cv2.remap(image, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

    def get(self, k, i):
        """(reference, tensor, gradient) of layer i at frame k, fields smoothed."""
        ref, tensor, gradient = self.raw(k, i)
        lo, hi = self.window(k)
        if hi == lo:
            return ref, tensor, gradient
        if self.smooth_reference:
            sm = self.styles(k)
            ref = _reference(self.frame(k), sm.values["blur_factor"] * sm.values["stroke_size"]
                             * 0.5 ** (i + 1))
        out = [ref]
        for slot, base in ((1, tensor), (2, gradient)):
            if base is None:
                out.append(base)
                continue
            acc = base.astype(np.float32, copy=True)
            for j in range(lo, hi + 1):
                if j == k:
                    continue
                acc += self._warp(self.raw(j, i)[slot], k, j)
            out.append(acc / np.float32(hi - lo + 1))
        return out[0], out[1], out[2]

    def release(self, k):
        """Forget what frames before ``k - half`` needed."""
        for key in [key for key in self._raw
                    if (key[1] if key[0] == "frame" else key[0]) < k - self.half]:
            del self._raw[key]
        for key in [key for key in self._maps
                    if (key[1] if key[0] == "fixed" else key[0]) < k]:
            del self._maps[key]


def _check_style(style, keyframes):
    if keyframes is not None:
        if not isinstance(keyframes, Keyframes):
            raise VideoError(f"keyframes must be a Keyframes, got {type(keyframes).__name__}")
        return keyframes
    if not isinstance(style, Style):
        raise PainterError(f"style must be a painter.Style, got {type(style).__name__}")
    return Keyframes(base=style)


def _field_angle(tensor, pix):
    """Axis angle (radians) and strength of a tensor field at pixels."""
    a = tensor[pix[:, 1], pix[:, 0], 0]
    b = tensor[pix[:, 1], pix[:, 0], 1]
    return 0.5 * np.arctan2(b, a), np.hypot(a, b)


def _turned(old, pix, *, tensor, gradient, use_gradient, limit):
    """Which strokes' field direction at the seed turned more than ``limit`` degrees
    from their first step."""
    angle, strength = _field_angle(tensor, pix)
    if gradient is not None and use_gradient.any():
        g_angle, g_strength = _field_angle(gradient, pix)
        angle = np.where(use_gradient, g_angle, angle)
        strength = np.where(use_gradient, g_strength, strength)
    d = old.direction
    has = (np.abs(d).sum(axis=1) > 0) & (strength > 1e-6)
    diff = np.abs(np.arctan2(d[:, 1], d[:, 0]) - angle) % np.pi
    diff = np.minimum(diff, np.pi - diff)
    return has & (diff > np.radians(limit))


def _update(old, *, reference, canvas, tensor, gradient, style_map, labels, layer, opts):
    """Re-sample colour and parameters at the moved seeds; re-trace strokes whose
    field direction turned (update).  Returns the strokes, their parameters and
    the state with updated directions."""
    h, w = reference.shape[:2]
    seeds = old.seed
    pix = np.rint(seeds).astype(np.int64)
    pix[:, 0] = np.clip(pix[:, 0], 0, w - 1)
    pix[:, 1] = np.clip(pix[:, 1], 0, h - 1)
    params = style_map.sample(pix[:, 1], pix[:, 0])
    scale = 0.5 ** (layer + 1)
    radius = np.maximum(0.5, params["stroke_size"] * scale).astype(np.float32)
    colors = stroke_colors(
        reference[pix[:, 1], pix[:, 0]], rng=None, noise=old.noise,
        shift_hue=params["shift_hue"], shift_saturation=params["shift_saturation"],
        shift_value=params["shift_value"], jitter_hue=params["jitter_hue"],
        jitter_saturation=params["jitter_saturation"], jitter_value=params["jitter_value"],
        jitter_rgb=params["jitter_rgb"])
    use_gradient = (params["direction_source"] == 1) & (gradient is not None)
    # The strokes were moved with the picture; they are traced again where the
    # field at their seed now points elsewhere, or their brush changed size.
    prev = old.strokes
    redo = _turned(old, pix, tensor=tensor, gradient=gradient, use_gradient=use_gradient,
                   limit=opts.retrace_angle)
    redo |= np.abs(radius - prev.radius) > 0.1 * prev.radius
    idx = np.nonzero(redo)[0]
    points, offsets = prev.points, prev.offsets
    if len(idx):
        max_len = params["max_length"][idx]
        new_pts, new_off = trace_strokes(
            seeds[idx], colors[idx], radius[idx], reference=reference, canvas=canvas,
            tensor=tensor, min_length=np.minimum(params["min_length"][idx], max_len),
            max_length=max_len, curvature_filter=params["curvature_filter"][idx],
            labels=labels, gradient=gradient, use_gradient=use_gradient[idx],
            blank=layer == 0, initial_direction=old.direction[idx])
        lengths = prev.lengths.copy()
        lengths[idx] = np.diff(new_off)
        offsets = np.zeros(len(old) + 1, np.int64)
        np.cumsum(lengths, out=offsets[1:])
        keep = np.ones(len(old), bool)
        keep[idx] = False
        points = np.empty((offsets[-1], 2), np.float32)
        src = np.repeat(keep, prev.lengths)
        dst = np.repeat(keep, lengths)
        points[dst] = prev.points[src]
        points[~dst] = new_pts
    rgba = np.concatenate([colors, params["opacity"][:, None].astype(np.float32)], axis=1)
    strokes = StrokeSet(points, offsets, radius, rgba, prev.layer, prev.texture,
                        width=w, height=h)
    direction = old.direction.copy()
    if len(idx):
        direction[idx] = first_directions(strokes.take(idx), old.direction[idx])
    return strokes, params, old.replace(strokes=strokes, direction=direction), len(idx)


def _paint_frame(k, state, *, fields, keyframes, regions, opts, ordering, lighting, seed,
                 grids, n_layers, flow):
    t0 = time.perf_counter()
    h, w = fields.clip.shape
    style_map = fields.styles(k)
    labels = None if regions.uniform else regions.labels(k)
    removed = {"outside": 0, "lifetime": 0, "capacity": 0}
    if state is not None and len(state):
        state = move_strokes(state, flow.at(k - 1))
        state, removed = cull_strokes(state, shape=(h, w), grids=grids,
                                      capacity=opts.capacity)
    elif state is None:
        state = StrokeState.empty(frame=k - 1, width=w, height=h)
    rngs = frame_generator(seed, k).spawn(n_layers)
    canvas = np.empty((h, w, 3), np.float32)
    canvas[:] = CANVAS_COLOR
    height = np.zeros((h, w), np.float32)
    zero = np.zeros((h, w, 2), np.float32)
    kept_states, layer_sets, added, retraced = [], [], 0, 0
    empty = StrokeSet.empty(width=w, height=h)
    for i in range(n_layers):
        reference, tensor, gradient = fields.get(k, i)
        tensor = zero if tensor is None else tensor
        in_layer = state.layer == i
        old = state if in_layer.all() else state.take(np.nonzero(in_layer)[0])
        if len(old):
            # A region whose style now has fewer layers loses this layer's strokes.
            pix = np.clip(np.rint(old.seed).astype(np.int64), 0, (w - 1, h - 1))
            reach = style_map.sample(pix[:, 1], pix[:, 0])["layers"] > i
            if not np.all(reach):
                old = old.take(np.nonzero(reach)[0])
        covered = None
        old_strokes, old_params = empty, {}
        if len(old):
            old_strokes, old_params, old, n_redo = _update(
                old, reference=reference, canvas=canvas, tensor=tensor, gradient=gradient,
                style_map=style_map, labels=labels, layer=i, opts=opts)
            retraced += n_redo
            covered = stroke_image(old_strokes, (h, w)) > opts.coverage_threshold
        if style_map.max("layers") > i:
            new, params, born = plan_layer(reference, canvas, tensor, layer=i,
                                           style_map=style_map, rng=rngs[i], labels=labels,
                                           gradient=gradient, grid=grids[i], covered=covered,
                                           return_state=True)
        else:
            new, params, born = empty, {}, {"noise": np.zeros((0, 6))}
        order = order_strokes(new.color, ordering, rng=rngs[i])
        new = new.take(order)
        n = len(new)
        added += n
        if i == 0:
            life = np.full(n, opts.bottom_lifetime or INFINITE_LIFE, np.int32)
        else:
            life = rngs[i].integers(max(1, math.ceil(opts.lifetime / 2)), opts.lifetime + 1,
                                    size=n).astype(np.int32)
        new_state = StrokeState(new, frame=k, direction=first_directions(new),
                                noise=born["noise"][order], life=life,
                                born=np.full(n, k, np.int32))
        # New strokes join the back of the list, which is drawn first.
        strokes = StrokeSet.concatenate([new, old_strokes], width=w, height=h)
        if len(strokes):
            render = {key: np.concatenate([params[key][order] if n else np.zeros(0),
                                           old_params[key] if len(old) else np.zeros(0)])
                      for key in _RENDER_KEYS}
            canvas, height = render_strokes(
                strokes, canvas=canvas, height=height, bristle=render["bristle"],
                texture_scale=render["texture_scale"], brush_height=render["brush_height"],
                stroke_height=render["stroke_height"], clip=labels)
        kept_states.append(StrokeState.concatenate([new_state, old], frame=k, width=w,
                                                   height=h))
        layer_sets.append(strokes)
    lit = style_map.max("brush_height") > 0 or style_map.max("stroke_height") > 0
    if lighting and lit:
        canvas = apply_lighting(canvas, height, azimuth=style_map.values["light_azimuth"])
    new_state = StrokeState.concatenate(kept_states, frame=k, width=w, height=h)
    return PaintedFrame(k, canvas, new_state.strokes, new_state,
                        {"strokes": len(new_state), "added": added, "retraced": retraced,
                         "removed": removed, "seconds": time.perf_counter() - t0})


def paint_frames(clip, style=None, *, seed=0, keyframes=None, flow=None, options=None,
                 ordering="random", lighting=True, start=0, stop=None, state=None,
                 regions=None, cuts=(), progress=None):
    """Paint frames of a clip with living strokes; a generator of :class:`PaintedFrame`.

    Parameters
    ----------
    clip : Clip
    style : Style, optional
        The style of every frame (when no ``keyframes`` are given).
    seed : int
    keyframes : Keyframes, optional
        Styles and design elements per region over time, and region maps.
    flow : Flow, optional
        The clip's optical flow (computed here when not given; pass a stored
        one, :class:`~painter.video.flow.FlowStore`, to reuse it).
    options : VideoOptions, optional
    ordering : str or Ordering
        Order of each frame's new strokes within their layer.
    lighting : bool
    start, stop : int, optional
        Frames to paint (a chunk); ``start`` is painted as an image unless a
        ``state`` of frame ``start - 1`` is given.
    state : StrokeState, optional
        Living strokes after frame ``start - 1`` (resuming).
    regions : RegionTrack or dict of int to (H, W) labels or (T, H, W) labels, optional
        Region labels over time (overrides the keyframes' maps); a
        (T, H, W) array gives every frame its own labels.
    cuts : iterable of int, optional
        Frames that start a new shot (:func:`painter.video.chunks.scene_cuts`):
        the smoothing window does not reach across them, and a cut frame
        inside the range is painted afresh, as an image.
    progress : callable, optional
        ``progress(fraction, stage)`` after every frame; raising cancels
        (:class:`~painter.errors.PaintingCancelled`).

    Yields
    ------
    PaintedFrame
    """
    from .io import Clip

    ordering = parse_ordering(ordering)
    if ordering.method == "salience":
        raise OrderingError("the 'salience' ordering is not available for videos (a salience "
                            "map per frame would flicker and cost ~1 s a frame); use random, "
                            "rgb-* or hsv:...", token="salience")
    if not isinstance(clip, Clip):
        raise VideoError(f"clip must be a painter.video.Clip, got {type(clip).__name__}")
    keyframes = _check_style(style, keyframes)
    seed = check_seed(seed)
    opts = VideoOptions() if options is None else options
    if not isinstance(opts, VideoOptions):
        raise VideoError(f"options must be VideoOptions, got {type(opts).__name__}")
    n = len(clip)
    stop = n if stop is None else stop
    if not (isinstance(start, int) and isinstance(stop, int) and 0 <= start < stop <= n):
        raise VideoError(f"frames {start}..{stop} are not a range of the clip's {n} frames")
    if state is not None and (not isinstance(state, StrokeState) or state.frame != start - 1):
        raise VideoError(f"a state to resume frame {start} must be the StrokeState of frame "
                         f"{start - 1}, got {state!r}")
    if flow is None and n > 1:
        flow = compute_flow(clip, method=opts.flow_method)
    if flow is not None and (len(flow) != n - 1 or flow.shape != clip.shape):
        raise VideoError(f"the flow has {len(flow)} frames of {flow.shape}, the clip needs "
                         f"{n - 1} of {clip.shape}")
    if isinstance(regions, RegionTrack):
        track = regions
    elif regions is not None:
        arr = regions if isinstance(regions, dict) else {
            k: labels for k, labels in enumerate(np.asarray(regions))}
        track = RegionTrack(n, clip.shape, maps=arr, flow=flow)
    else:
        track = RegionTrack(n, clip.shape, maps=keyframes.region_maps, flow=flow)
    style_cache = {}

    def styles(k):
        if k not in style_cache:
            style_cache[k] = keyframes.style_map(k, track.labels(k))
            for old in [j for j in style_cache if j < k - opts.field_window]:
                del style_cache[old]
        return style_cache[k]

    element_lists = keyframes.element_lists(track) if keyframes.has_design else None

    def designs(k):
        if element_lists is None:
            return None
        return design_field(clip.frame(k), elements=element_lists[k],
                            regions=None if track.uniform else track.labels(k),
                            zero_field_regions=keyframes.zero_field_regions)

    all_styles = [keyframes.base] + [s.style for s in keyframes.styles]
    has_design = element_lists is not None
    fields = _Fields(clip, flow, styles=styles, regions=track, designs=designs,
                     n_layers=keyframes.max_layers(), window=opts.field_window,
                     needs_gradient=not has_design and any(s.direction_source >= 0.5
                                                           for s in all_styles),
                     needs_field=has_design or any(s.direction_source < 0.5
                                                   for s in all_styles),
                     cuts=cuts)
    n_layers = keyframes.max_layers()
    grids = [binning_grid(i, grid_factor=keyframes.base.grid_factor,
                          min_stroke_size=keyframes.min_stroke_size()) for i in range(n_layers)]
    report = Progress(progress, stop - start)
    report(f"frame {start}", 0)
    for k in range(start, stop):
        if k in fields.cuts and k > start:
            state = None                # a new shot: painted as an image
        frame = _paint_frame(k, state, fields=fields, keyframes=keyframes, regions=track,
                             opts=opts, ordering=ordering, lighting=lighting, seed=seed,
                             grids=grids, n_layers=n_layers, flow=flow)
        state = frame.state
        fields.release(k + 1)
        yield frame
        report(f"frame {k + 1}/{n}")


@dataclass
class VideoPainting:
    """Painted frames of a clip: ``frames`` (T, H, W, 3) uint8, ``fps``, ``start``,
    per-frame ``strokes`` (StrokeSets, when kept) and ``stats``."""

    frames: np.ndarray
    fps: float
    start: int
    strokes: list
    stats: list

    def __len__(self):
        return len(self.frames)


def paint_video(clip, style=None, *, keep_strokes=False, **kwargs):
    """Paint a clip (or a chunk of it) in memory; see :func:`paint_frames`.

    Returns
    -------
    VideoPainting
    """
    from ..imageio import to_uint8

    frames, strokes, stats = [], [], []
    start = kwargs.get("start", 0)
    for f in paint_frames(clip, style, **kwargs):
        frames.append(to_uint8(f.canvas))
        stats.append(f.stats)
        if keep_strokes:
            strokes.append(f.strokes)
    return VideoPainting(np.stack(frames), clip.fps, start, strokes, stats)


