"""Keyframes over time (seed 002, ch. 4): styles and design elements per region.

Regions over time
    :class:`RegionTrack` gives every frame a label map that keeps each
    region's identity: label images given per frame, or maps given at some
    keyframes and carried to the other frames by the optical flow
    (nearest-label warping, forward from the last map before a frame, or
    backward from the first map after it).  Each region is approximated by
    the ellipse of its second moments (:func:`region_ellipses`), whose
    translation and rotation from frame to frame move the design elements.

Styles (``computestyle``)
    A region with style keyframes takes, at frame k, the style of a keyframe
    at k, else ``ω S_p + (1 - ω) S_n`` with ``ω = (n_0 - k) / (n_0 - p_0)``
    between the closest keyframes before (p_0) and after (n_0), else the one
    keyframe on its side; integer parameters are rounded.  Regions without
    style keyframes are filled by heat diffusion
    (:func:`painter.style.propagation.propagate_styles`).  As in §4.1 the
    stroke density (``grid_factor``) is one value for the whole clip.

Design elements (``propagatedesignelement``, ``computeedgefield``)
    Per region, the elements of its keyframes are copied forward to the
    following frames and backward to the preceding ones, frame by frame,
    each copy moved by ``updategeometry``: eq 4.19,
    ``P_f = R(Δθ)(P_i − T) + T + ΔT``, with ``T`` the centre of the region's
    ellipse and ``(ΔT, Δθ)`` its translation and rotation to the next frame
    (the element's own rotation turns by Δθ too).  Between two keyframes the
    forward copies are weighted by ``w = d_next / (d_next + d_prev)`` and the
    backward ones by ``1 - w`` (the weight scales the element's strength).

The JSON form (``format`` ``"painterly.keyframes"``, ``version`` 1) is
documented in the README ("Video painting"); :func:`keyframes_from_json`
parses it.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, fields, replace

import cv2
import numpy as np

from ..errors import StyleError, VideoError
from ..fields.design.elements import DesignElement
from ..regions.maps import RegionMap
from ..style.parameters import Style
from ..style.presets import get_preset
from ..style.propagation import NUMERIC_FIELDS, StyleMap, propagate_styles

__all__ = ["StyleKey", "ElementKey", "Keyframes", "RegionTrack", "region_ellipses",
           "interpolate_styles", "move_element", "keyframes_from_json", "KEYFRAMES_FORMAT"]

KEYFRAMES_FORMAT = "painterly.keyframes"
_INTEGER = {f.name for f in fields(Style) if f.metadata["integer"]}
_FIXED_OVER_TIME = ("grid_factor",)


@dataclass(frozen=True)
class StyleKey:
    """Style of ``region`` at keyframe ``frame``."""

    frame: int
    region: int
    style: Style


@dataclass(frozen=True)
class ElementKey:
    """A design element placed at keyframe ``frame`` (its ``region`` resolved)."""

    frame: int
    element: DesignElement


def interpolate_styles(before, after, weight):
    """``weight · before + (1 - weight) · after``, integer fields rounded.

    Parameters
    ----------
    before, after : Style
    weight : float in [0, 1]

    Returns
    -------
    Style
    """
    a, b = before.to_dict(), after.to_dict()
    values = {}
    for name in NUMERIC_FIELDS:
        v = weight * a[name] + (1.0 - weight) * b[name]
        values[name] = int(round(v)) if name in _INTEGER else float(v)
    return Style.from_dict(values)


# ----------------------------------------------------------------- regions
def region_ellipses(labels):
    """The approximating ellipse of every region of a label map.

    Parameters
    ----------
    labels : (H, W) int ndarray

    Returns
    -------
    dict of int to (cx, cy, theta, area)
        Centre in pixels (x, y), major-axis angle in degrees in [-90, 90)
        (from +x towards +y) and area in pixels, for every id present.
    """
    labels = np.asarray(labels)
    h, w = labels.shape
    flat = labels.ravel().astype(np.int64)
    if flat.min() < 0:
        raise VideoError("region labels must be non-negative")
    n = int(flat.max()) + 1
    ys, xs = np.divmod(np.arange(flat.size, dtype=np.int64), w)
    area = np.bincount(flat, minlength=n).astype(np.float64)
    sx = np.bincount(flat, xs, n)
    sy = np.bincount(flat, ys, n)
    sxx = np.bincount(flat, xs.astype(np.float64) ** 2, n)
    syy = np.bincount(flat, ys.astype(np.float64) ** 2, n)
    sxy = np.bincount(flat, xs.astype(np.float64) * ys, n)
    out = {}
    for r in np.nonzero(area)[0]:
        a = area[r]
        cx, cy = sx[r] / a, sy[r] / a
        mxx, myy, mxy = sxx[r] / a - cx * cx, syy[r] / a - cy * cy, sxy[r] / a - cx * cy
        theta = 0.5 * math.degrees(math.atan2(2 * mxy, mxx - myy))
        out[int(r)] = (float(cx), float(cy), _wrap_axis(theta), float(a))
    return out


def _wrap_axis(deg):
    """An axis angle in [-90, 90)."""
    return (deg + 90.0) % 180.0 - 90.0


def move_element(element, before, after, *, reverse=False):
    """Move a design element with its region's ellipse (eq 4.19).

    Parameters
    ----------
    element : DesignElement
    before, after : (cx, cy, theta, area)
        The region's ellipse in this frame and the next (see
        :func:`region_ellipses`).
    reverse : bool
        Apply the inverse motion (from ``after`` back to ``before``).

    Returns
    -------
    DesignElement
        Position ``R(Δθ)(P − T) + T + ΔT``, rotation + Δθ.
    """
    if reverse:
        before, after = after, before
    tx, ty = before[0], before[1]
    dtx, dty = after[0] - before[0], after[1] - before[1]
    dtheta = _wrap_axis(after[2] - before[2])
    c, s = math.cos(math.radians(dtheta)), math.sin(math.radians(dtheta))
    px, py = element.x - tx, element.y - ty
    return replace(element, x=c * px - s * py + tx + dtx, y=s * px + c * py + ty + dty,
                   rotation=element.rotation + dtheta)


def _warp_labels(labels, flow, *, forward):
    """Labels of the next (``forward``) or previous frame: nearest-label warping by
    ``flow`` (the forward flow between the two frames)."""
    h, w = labels.shape
    xs, ys = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    sign = -1.0 if forward else 1.0
    mx = xs + sign * flow[..., 0]
    my = ys + sign * flow[..., 1]
    return cv2.remap(labels.astype(np.float32), mx, my, cv2.INTER_NEAREST,
                     borderMode=cv2.BORDER_REPLICATE).astype(labels.dtype)


class RegionTrack:
    """Region labels of every frame of a clip.

    Parameters
    ----------
    n_frames : int
    shape : (int, int)
    maps : dict of int to (H, W) int ndarray, optional
        Label maps at keyframes; other frames are warped from the nearest
        map by ``flow``.  Without maps every pixel is region 0.
    flow : Flow, optional
        Needed when maps do not cover every frame.
    """

    def __init__(self, n_frames, shape, *, maps=None, flow=None):
        self.n_frames = int(n_frames)
        self.shape = tuple(shape)
        self.maps = {}
        for k, labels in (maps or {}).items():
            labels = np.asarray(getattr(labels, "labels", labels))
            if labels.shape != self.shape:
                raise VideoError(f"region map of frame {k} has shape {labels.shape}, the "
                                 f"clip {self.shape}")
            if not 0 <= int(k) < self.n_frames:
                raise VideoError(f"region map for frame {k}, the clip has {self.n_frames}")
            self.maps[int(k)] = labels.astype(np.int32)
        self.flow = flow
        self._cache = dict(self.maps)
        self._ellipses = {}
        if self.maps and len(self.maps) < self.n_frames and flow is None:
            raise VideoError("region maps at some frames need the clip's flow")

    @property
    def uniform(self):
        return not self.maps

    def labels(self, k):
        """(H, W) int32 labels of frame k."""
        if self.uniform:
            return np.zeros(self.shape, np.int32)
        if k in self._cache:
            return self._cache[k]
        keys = sorted(self.maps)
        prev = [j for j in keys if j < k]
        if prev:
            j = max(j for j in self._cache if prev[-1] <= j < k)
            labels = self._cache[j]
            for i in range(j, k):
                labels = _warp_labels(labels, self.flow.at(i), forward=True)
                self._cache[i + 1] = labels
        else:
            j = min(j for j in self._cache if j > k)
            labels = self._cache[j]
            for i in range(j, k, -1):
                labels = _warp_labels(labels, self.flow.at(i - 1), forward=False)
                self._cache[i - 1] = labels
        return self._cache[k]

    def ellipses(self, k):
        if k not in self._ellipses:
            self._ellipses[k] = region_ellipses(self.labels(k))
        return self._ellipses[k]


# --------------------------------------------------------------- keyframes
@dataclass(frozen=True)
class Keyframes:
    """Styles and design elements at keyframes, per region.

    Attributes
    ----------
    base : Style
        The style of regions (and frames) no keyframe reaches, and of the
        stroke density.
    styles : tuple of StyleKey
    elements : tuple of ElementKey
    region_maps : dict of int to (H, W) int ndarray
        Label maps at keyframes (frame -> labels).
    zero_field_regions : tuple of int
    """

    base: Style
    styles: tuple = ()
    elements: tuple = ()
    region_maps: dict = field(default_factory=dict)
    zero_field_regions: tuple = ()

    def __post_init__(self):
        if not isinstance(self.base, Style):
            raise StyleError("keyframes need a base Style")
        for key in self.styles:
            if not isinstance(key, StyleKey):
                raise VideoError(f"styles must be StyleKeys, got {type(key).__name__}")
        for key in self.elements:
            if not isinstance(key, ElementKey):
                raise VideoError(f"elements must be ElementKeys, got {type(key).__name__}")

    # ---- styles
    def _fixed(self, style):
        return style.replace(**{n: getattr(self.base, n) for n in _FIXED_OVER_TIME})

    def region_style(self, region, k):
        """``computestyle`` for one region at frame k, or None without keyframes."""
        keys = sorted((s for s in self.styles if s.region == region), key=lambda s: s.frame)
        if not keys:
            return None
        at = [s for s in keys if s.frame == k]
        if at:
            return self._fixed(at[-1].style)
        before = [s for s in keys if s.frame < k]
        after = [s for s in keys if s.frame > k]
        if before and after:
            p, n = before[-1], after[0]
            weight = (n.frame - k) / (n.frame - p.frame)
            return self._fixed(interpolate_styles(p.style, n.style, weight))
        return self._fixed((after[0] if after else before[-1]).style)

    def style_map(self, k, labels):
        """The StyleMap of frame k over its region labels."""
        labels = np.asarray(labels)
        regions = sorted({s.region for s in self.styles})
        if not regions:
            return StyleMap.uniform(self.base, labels.shape)
        present = set(np.unique(labels).tolist())
        styles = {r: self.region_style(r, k) for r in regions if r in present}
        if not styles:
            return StyleMap.uniform(self._fixed(self.base), labels.shape)
        if present <= set(styles) and len({s for s in styles.values()}) == 1:
            return StyleMap.uniform(next(iter(styles.values())), labels.shape)
        return propagate_styles(labels, styles)

    def max_layers(self):
        return max([self.base.layers] + [s.style.layers for s in self.styles])

    def min_stroke_size(self):
        return min([self.base.stroke_size] + [s.style.stroke_size for s in self.styles])

    # ---- elements
    @property
    def has_design(self):
        return bool(self.elements) or bool(self.zero_field_regions)

    def element_lists(self, regions):
        """Per frame, the weighted elements of ``propagatedesignelement``.

        Parameters
        ----------
        regions : RegionTrack

        Returns
        -------
        list of list of DesignElement
            ``lists[k]``: elements at keyframe k, or the forward and backward
            copies with their weights folded into ``strength``.
        """
        n = regions.n_frames
        by_region = {}
        for key in self.elements:
            if not 0 <= key.frame < n:
                raise VideoError(f"design element keyframe {key.frame} is outside the clip "
                                 f"(0..{n - 1})")
            region = key.element.region
            if region is None:
                labels = regions.labels(key.frame)
                row = min(max(int(round(key.element.y)), 0), regions.shape[0] - 1)
                col = min(max(int(round(key.element.x)), 0), regions.shape[1] - 1)
                region = int(labels[row, col])
            by_region.setdefault(region, {}).setdefault(key.frame, []).append(
                replace(key.element, region=region))
        out = [[] for _ in range(n)]
        for region, keyed in by_region.items():
            forward = [[] for _ in range(n)]
            backward = [[] for _ in range(n)]
            d_prev = [None] * n
            d_next = [None] * n
            last = None
            for i in range(n):
                if i in keyed:
                    last, d_prev[i] = keyed[i], 0
                elif last is not None:
                    d_prev[i] = d_prev[i - 1] + 1
                    e0, e1 = regions.ellipses(i - 1).get(region), regions.ellipses(i).get(region)
                    last = [move_element(e, e0, e1) if e0 and e1 else e for e in last]
                    forward[i] = last
            last = None
            for i in range(n - 1, -1, -1):
                if i in keyed:
                    last, d_next[i] = keyed[i], 0
                elif last is not None:
                    d_next[i] = d_next[i + 1] + 1
                    e0, e1 = regions.ellipses(i).get(region), regions.ellipses(i + 1).get(region)
                    last = [move_element(e, e0, e1, reverse=True) if e0 and e1 else e
                            for e in last]
                    backward[i] = last
            for i in range(n):
                if i in keyed:
                    out[i].extend(keyed[i])
                elif forward[i] and backward[i]:
                    w = d_next[i] / (d_next[i] + d_prev[i])
                    out[i].extend(replace(e, strength=e.strength * w) for e in forward[i])
                    out[i].extend(replace(e, strength=e.strength * (1 - w)) for e in backward[i])
                else:
                    out[i].extend(forward[i] or backward[i])
        return out


# -------------------------------------------------------------------- JSON
def _int(value, name, lo=0):
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise VideoError(f"{name} must be an integer >= {lo}, got {value!r}")
    return value


def _style_of(item, base, name):
    preset = item.get("preset")
    start = base if preset is None else get_preset(preset).style
    params = item.get("params", item.get("style", {}))
    if not isinstance(params, dict):
        raise VideoError(f"{name}.params must be an object")
    try:
        return Style.from_dict(params, base=start)
    except StyleError as exc:
        raise StyleError(f"{name}: {exc}", field=exc.field) from None


def _load_labels(entry, base_dir, shape, name, files=True):
    if isinstance(entry, str):
        if not files:
            raise VideoError(f"{name}: label image files are not accepted here; give the "
                             "labels as a 2-D list")
        path = entry if os.path.isabs(entry) or base_dir is None else os.path.join(base_dir,
                                                                                    entry)
        try:
            with open(path, "rb") as fh:
                data = fh.read()
        except OSError as exc:
            raise VideoError(f"{name}: cannot read {path!r}: {exc.strerror}") from None
        return RegionMap.from_label_png(data, shape=shape).labels
    if isinstance(entry, list):
        labels = np.asarray(entry)
        if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
            raise VideoError(f"{name} must be a 2-D list of integer labels")
        return labels
    raise VideoError(f"{name} must be a label PNG path or a 2-D list of labels")


def keyframes_from_json(data, *, base=None, shape=None, base_dir=None, files=True):
    """Parse the keyframes JSON (a dict, or its text).

    Parameters
    ----------
    data : dict or str
    base : Style, optional
        Base style when the document names no ``preset`` (default
        impressionist).
    shape : (int, int), optional
        The clip's (H, W): label images are resized to it.
    base_dir : str, optional
        Folder that relative label-image paths are read from.
    files : bool, optional
        Whether label images may be named by path at all (False for
        documents from the network, whose regions must be inline lists).

    Returns
    -------
    Keyframes

    Raises
    ------
    VideoError, StyleError, DesignError
        Naming the offending entry.
    """
    if isinstance(data, (str, bytes)):
        try:
            data = json.loads(data)
        except ValueError as exc:
            raise VideoError(f"keyframes are not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise VideoError("keyframes must be a JSON object")
    if data.get("format", KEYFRAMES_FORMAT) != KEYFRAMES_FORMAT:
        raise VideoError(f"keyframes format must be {KEYFRAMES_FORMAT!r}")
    if data.get("version", 1) != 1:
        raise VideoError(f"unsupported keyframes version {data.get('version')!r}")
    unknown = set(data) - {"format", "version", "preset", "params", "regions", "styles",
                           "elements", "zero_field_regions"}
    if unknown:
        raise VideoError(f"unknown keyframes field {sorted(unknown)[0]!r}")
    base = base if base is not None else get_preset("impressionist").style
    base = _style_of(data, base, "keyframes")
    maps = {}
    regions = data.get("regions", {})
    if not isinstance(regions, dict):
        raise VideoError("regions must be an object of frame -> label image")
    for k, entry in regions.items():
        try:
            frame = int(k)
        except ValueError:
            raise VideoError(f"regions: frame {k!r} is not an integer") from None
        labels = _load_labels(entry, base_dir, shape, f"regions[{k!r}]", files)
        if shape is not None and labels.shape != tuple(shape):
            raise VideoError(f"regions[{k!r}] has shape {labels.shape}, the clip "
                             f"{tuple(shape)}")
        maps[_int(frame, f"regions[{k!r}]")] = labels
    styles = []
    items = data.get("styles", [])
    if not isinstance(items, list):
        raise VideoError("styles must be a list")
    for i, item in enumerate(items):
        name = f"styles[{i}]"
        if not isinstance(item, dict):
            raise VideoError(f"{name} must be an object")
        extra = set(item) - {"frame", "region", "preset", "params", "style"}
        if extra:
            raise VideoError(f"{name}: unknown field {sorted(extra)[0]!r}")
        styles.append(StyleKey(_int(item.get("frame"), f"{name}.frame"),
                               _int(item.get("region", 0), f"{name}.region"),
                               _style_of(item, base, name)))
    elements = []
    items = data.get("elements", [])
    if not isinstance(items, list):
        raise VideoError("elements must be a list")
    for i, item in enumerate(items):
        name = f"elements[{i}]"
        if not isinstance(item, dict):
            raise VideoError(f"{name} must be an object")
        frame = _int(item.get("frame"), f"{name}.frame")
        element = DesignElement.from_dict({k: v for k, v in item.items() if k != "frame"},
                                          prefix=f"{name}.")
        elements.append(ElementKey(frame, element))
    zero = data.get("zero_field_regions", [])
    if not isinstance(zero, list):
        raise VideoError("zero_field_regions must be a list of region ids")
    zero = tuple(_int(z, "zero_field_regions[]") for z in zero)
    return Keyframes(base=base, styles=tuple(styles), elements=tuple(elements),
                     region_maps=maps, zero_field_regions=zero)
