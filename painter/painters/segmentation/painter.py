"""The fast segmentation-based painter of seed 000 §3.1, with its 8 parameters.

A photo is segmented once by mean shift (:func:`painter.regions.segmentation.mean_shift`,
EDISON-like) into regions of homogeneous colour; :func:`prepare` then computes
everything that the candidates of an interactive search share.  Each region is
painted with

* **interior strokes**, straight and parallel to the region's principal axis
  (the major axis of its second moments; horizontal for very large regions,
  those covering at least :data:`LARGE_REGION_FRACTION` of the image), laid in
  rows ``1.5 r`` apart whose control points, ``1.5 r`` apart along a row, are
  kept only where they fall in the region (at least ``0.35 r`` from its edge);
  a row leaving the region starts a new stroke when it re-enters;
* **boundary strokes** around its perimeter: the region's contours, walked as
  8-connected chain codes by ``cv2.findContours`` (``CHAIN_APPROX_NONE``),
  smoothed along the chain and resampled every ``1.5 r_b``.  Level 0 runs
  ``0.75 r_b`` inside the region's edge, level ``k`` ``1.8 k r_b`` further in:
  the contours of the region shrunk (eroded) ``k`` times, for turbulence.

A stroke is fragmented where the image colour sampled at its next control point
differs from the running mean of the stroke's samples by more than
:data:`COLOR_BREAK` (RGB distance of the image blurred by 0.5 px), where its
accumulated turning would exceed the maximum bend angle, or where it reaches a
random length of 4-10 (interior) or 4-12 (boundary) control points.  A stroke
is coloured with the mean of its samples, then the colour mood and the jitter
are applied.  Interior strokes are drawn first, then the boundary levels from
the innermost to level 0, each group sorted by a stroke ordering
(:func:`painter.order.rules.order_within_layers`, the groups as its layers;
random by default), onto a ground of the mood-transformed region mean colours,
which the result keeps for its SVG; strokes are textured and bump-mapped
by :func:`painter.render.raster.render_strokes` and lit by
:func:`painter.render.lighting.apply_lighting` (bristle 0.6, texture scale 1, brush
and stroke height 0.5, light from 135°: the :class:`painter.style.parameters.Style`
defaults).

Brush radii, at 384 px on the longest side (``s`` = longest side / 384):
interior ``r = clip(min(0.1 sqrt(area), 0.8 max_depth + 0.5), 1.5 s, 6 s)``,
boundary ``r_b = clip(r / 2, 1.25 s, 3 s)``, every bound at least 1 px.

The parameters (each in [0, 1], :class:`SegmentationParams`)
-------------------------------------------------------------
======  ================  ====================================================
p1      ``colour_jitter``  each stroke's colour moves by a random RGB vector,
                           uniform in the ball of radius ``0.3 p1``
p2      ``max_bend``       maximum accumulated turning of a stroke before it
                           is fragmented: ``10° + 110° p2`` (10°..120°)
p3      ``turbulence``     boundary placement is repeated on
                           ``round(8 p3)`` successively shrunk regions
                           (levels 1..8 besides level 0)
p4, p5  ``pleasure``,      colour mood: a point in Russell's pleasure-arousal
        ``arousal``        space, see :func:`mood_transform`
p6      ``jaggedness``     curve through the control points: Catmull-Rom at 0,
                           linear at 1, ``(1 - p6) CR + p6 linear`` between
p7      ``undulation``     sinusoidal offset across each stroke, amplitude
                           ``1.5 p7 r``, wavelength 3.5-5.5 control-point
                           spacings, random phase
p8      ``dampening``      undulation weight ``1 - p8`` on interior strokes and
                           ``p8`` on boundary strokes
======  ================  ====================================================

Jaggedness and the renderer.  The renderer draws every stroke as a clamped
uniform cubic B-spline of its control points (:mod:`painter.spline`), which
approximates rather than interpolates them.  So the stroke's *placement*
points ("knots") are not handed to it directly: the blended curve
``(1 - p6) C(t) + p6 L(t)`` (``C`` the uniform Catmull-Rom spline through the
knots with mirrored end points, ``L`` the polyline) is sampled
:data:`SUBDIVISIONS` times per span (``h`` = a third of the knot spacing,
about ``r / 2``), and those dense samples, knots included, are the stroke's
control points.  A uniform cubic B-spline stays within ``h^2 k / 6`` of a
curve of curvature ``k`` sampled every ``h``, and on a straight run of
samples it is exactly straight; so at ``p6 = 1`` the rendered stroke is the
polyline except within one ``h`` of each corner, which it rounds by at most
``0.33 h`` (a hairpin; ``0.24 h`` at a right angle), well inside the brush
width ``2 r``.  (Repeating each knot three times would pin the B-spline to
it exactly, but costs half as much rendering again for no visible change.)
The first and last control points are the end knots exactly.

Randomness: every random choice comes from one ``numpy.random.Generator``,
split into independent streams (interior, boundary, colour, undulation, order)
so that changing one parameter does not reshuffle the choices of the others.
:func:`paint_candidates` paints all candidates with the same seed, so that
they differ only by their parameters.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, fields

import cv2
import numba
import numpy as np

from ...errors import ImageError, StyleError
from ...imageio import check_image, resize_to_max
from ...order.rules import (
    Ordering,
    order_within_layers,
    ordering_salience,
    parse_ordering,
    stroke_salience,
)
from ...parameters import ParameterSet, param
from ...regions.maps import RegionMap
from ...regions.segmentation import mean_shift
from ...render.lighting import apply_lighting
from ...render.raster import render_strokes
from ...rng import check_random_state, check_seed
from ...strokes.strokeset import StrokeSet
from ..result import Painting, Progress

__all__ = ["COLOR_BREAK", "LARGE_REGION_FRACTION", "MAX_RINGS", "PARAMETER_NAMES",
           "SUBDIVISIONS", "SegmentationParams", "SegmentedImage", "SegmentedPlan",
           "mood_offsets", "mood_transform", "paint_candidates", "paint_segmented",
           "plan_segmented", "prepare"]

#: Shrunk boundary levels painted at turbulence 1 (besides level 0).
MAX_RINGS = 8
#: Regions at least this fraction of the image get horizontal interior strokes.
LARGE_REGION_FRACTION = 0.12
#: RGB distance between a sample and a stroke's mean colour that fragments it.
COLOR_BREAK = 0.15
#: Dense samples per span of the blended Catmull-Rom / linear curve.
SUBDIVISIONS = 3

#: Valdez & Mehrabian (1994), standardised: [P, A] = _VM @ [B, S].
_VM = np.array([[0.69, 0.22], [-0.31, 0.60]])
_VM_INV = np.linalg.inv(_VM)
_MOOD_GAIN_B = 0.4          # value gain per standardised brightness unit
_MOOD_GAIN_S = 0.6          # saturation gain per standardised saturation unit
_JITTER_MAX = 0.3           # RGB radius of the colour jitter at p1 = 1
_BEND_MIN, _BEND_MAX = 10.0, 120.0
_UNDULATION_MAX = 1.5       # amplitude in brush radii at p7 = 1
_RING_FIRST, _RING_STEP = 0.75, 1.8   # boundary levels, in boundary radii
_SPACING = 1.5              # control-point and row spacing, in brush radii
_INTERIOR_MIN_DEPTH = 0.35  # interior control points this many radii inside
_CAPS_INTERIOR = (4, 10)
_CAPS_BOUNDARY = (4, 12)
# Renderer and lighting settings (the Style defaults).
_BRISTLE, _TEXTURE_SCALE, _BRUSH_HEIGHT, _STROKE_HEIGHT, _AZIMUTH = 0.6, 1.0, 0.5, 0.5, 135.0


# ============================================================== parameters
@dataclass(frozen=True)
class SegmentationParams(ParameterSet):
    """The eight parameters p1..p8 of the segmentation-based painter.

    Every field is a number in [0, 1]; see the module docstring for what each
    one does.  Field order is the genome order of the painter's search space
    (:meth:`painter.search.ParameterSpace.segmentation`).

    Raises
    ------
    StyleError
        (a ValueError) naming the field, if a value is not a finite number in
        [0, 1] (booleans are refused).
    """

    kind = "segmentation parameter"

    colour_jitter: float = param(0.1, 0.0, 1.0, "colour", "Colour jitter",
                                 "p1: each stroke's colour moves by a random RGB "
                                 "offset of up to 0.3 p1.")
    max_bend: float = param(0.5, 0.0, 1.0, "strokes", "Maximum bend",
                            "p2: how far a stroke may turn before it is broken: "
                            "10° + 110° p2.")
    turbulence: float = param(0.25, 0.0, 1.0, "strokes", "Turbulence",
                              "p3: boundary strokes are repeated on up to eight "
                              "successively shrunk copies of each region.")
    pleasure: float = param(0.5, 0.0, 1.0, "colour", "Pleasure",
                            "p4: colour mood on Russell's pleasure axis (0.5 "
                            "keeps the photo's colours).")
    arousal: float = param(0.5, 0.0, 1.0, "colour", "Arousal",
                           "p5: colour mood on Russell's arousal axis (0.5 keeps "
                           "the photo's colours).")
    jaggedness: float = param(0.0, 0.0, 1.0, "strokes", "Jaggedness",
                              "p6: smooth Catmull-Rom curves at 0, straight "
                              "segments between control points at 1.")
    undulation: float = param(0.0, 0.0, 1.0, "strokes", "Undulation",
                              "p7: a sinusoidal wave across each stroke, up to "
                              "1.5 brush radii.")
    dampening: float = param(0.5, 0.0, 1.0, "strokes", "Dampening",
                             "p8: how the undulation is shared: on interior "
                             "strokes at 0, on boundary strokes at 1.")

    def to_genome(self):
        """(8,) float64 ndarray of the values in genome order."""
        return np.array([getattr(self, n) for n in PARAMETER_NAMES], dtype=np.float64)

    @classmethod
    def from_genome(cls, genome):
        """Build from 8 values in genome order (p1..p8).

        Raises
        ------
        StyleError
            If there are not exactly 8 values, or one is out of range.
        """
        try:
            values = [float(v) for v in np.asarray(genome, dtype=np.float64).ravel()]
        except (TypeError, ValueError):
            raise StyleError(f"a genome must be 8 numbers, got {genome!r:.60}",
                             field="genome") from None
        if len(values) != len(PARAMETER_NAMES):
            raise StyleError(f"a genome must have {len(PARAMETER_NAMES)} values, got "
                             f"{len(values)}", field="genome")
        return cls(**dict(zip(PARAMETER_NAMES, values)))

    @property
    def bend_degrees(self):
        """Maximum bend angle before a stroke is fragmented, in degrees."""
        return _BEND_MIN + (_BEND_MAX - _BEND_MIN) * self.max_bend

    @property
    def rings(self):
        """Number of shrunk boundary levels painted besides level 0."""
        return round(self.turbulence * MAX_RINGS)


#: The eight parameters p1..p8 in genome order: the fields of
#: :class:`SegmentationParams` (and the genes of
#: :meth:`painter.search.spaces.ParameterSpace.segmentation`).
PARAMETER_NAMES = tuple(f.name for f in fields(SegmentationParams))


# ============================================================== colour mood
def mood_offsets(pleasure, arousal):
    """Standardised brightness and saturation changes for a mood.

    Valdez & Mehrabian (1994) regressed pleasure and arousal on brightness
    ``B`` and saturation ``S`` (standardised variables)::

        P =  0.69 B + 0.22 S
        A = -0.31 B + 0.60 S

    Inverting that 2x2 system gives the colour change that moves a picture by
    ``(dP, dA) = (pleasure - 0.5, arousal - 0.5)``::

        dB = ( 0.60 dP - 0.22 dA) / 0.4822 =  1.244 dP - 0.456 dA
        dS = ( 0.31 dP + 0.69 dA) / 0.4822 =  0.643 dP + 1.431 dA

    So more pleasure brightens (and slightly saturates), more arousal
    saturates (and slightly darkens): anger (low P, high A) is dark and
    vivid, calm (high P, low A) bright and muted.

    Parameters
    ----------
    pleasure, arousal : float in [0, 1]
        p4, p5; 0.5 is neutral.

    Returns
    -------
    (dB, dS) : tuple of float
        In standard-deviation units, each within about [-1.05, 1.05].
    """
    db, ds = _VM_INV @ np.array([float(pleasure) - 0.5, float(arousal) - 0.5])
    return float(db), float(ds)


def mood_transform(rgb, pleasure, arousal):
    """Apply the colour mood (p4, p5) to colours.

    With ``(dB, dS)`` from :func:`mood_offsets`, HSV value is scaled by
    ``1 + 0.4 dB`` (at most to 1) and HSV saturation by ``1 + 0.6 dS`` (at
    most to 1), both keeping the hue: ``rgb' = g_v rgb`` then
    ``rgb'' = V - g_s (V - rgb')``, ``V`` the largest channel.  Greys stay grey
    and black stays black; no hue shift is made (Valdez & Mehrabian found
    hue's effect on arousal weak and not ordered by warmth).  Neutral mood
    (0.5, 0.5) returns the colours unchanged.

    Parameters
    ----------
    rgb : (..., 3) array_like
        Colours in [0, 1].  Not modified.
    pleasure, arousal : float in [0, 1]

    Returns
    -------
    (..., 3) float32 ndarray in [0, 1]
    """
    rgb = np.clip(np.asarray(rgb, dtype=np.float32), 0.0, 1.0)
    db, ds = mood_offsets(pleasure, arousal)
    if db == 0.0 and ds == 0.0:
        return rgb
    gv = np.float32(1.0 + _MOOD_GAIN_B * db)
    gs = np.float32(1.0 + _MOOD_GAIN_S * ds)
    value = rgb.max(axis=-1, keepdims=True)
    # 1 / value where the value is positive (tiny values overflow to inf,
    # which the minimum with gv then bounds); black pixels keep gain 1.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        gain_v = np.where(value > 0, np.minimum(gv, 1.0 / value), 1.0).astype(np.float32)
    out = rgb * gain_v
    value = out.max(axis=-1, keepdims=True)
    low = out.min(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        # V - g (V - min) >= 0  <=>  g <= V / (V - min) = 1 / S
        limit = np.where(value - low > 1e-7, value / (value - low), np.inf)
    gain_s = np.minimum(gs, limit).astype(np.float32)
    out = value - gain_s * (value - out)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


# ============================================================== preparation
@dataclass(frozen=True, eq=False)
class SegmentedImage:
    """Everything the candidates of one image share (from :func:`prepare`).

    Attributes
    ----------
    image : (H, W, 3) float32 ndarray
        The photo at working size.
    regions : RegionMap
        Mean-shift segmentation of ``image``.
    area : (K,) int64 ndarray
    mean_color : (K, 3) float32 ndarray
    centroid : (K, 2) float64 ndarray
        ``x, y`` of each region.
    angle : (K,) float64 ndarray
        Direction of the interior strokes, degrees from +x towards +y (the
        principal axis, or 0 for very large regions).
    elongation : (K,) float64 ndarray
        ``sqrt(major / minor)`` second-moment ratio, >= 1.
    radius : (K,) float32 ndarray
        Interior brush radius per region, pixels.
    boundary_radius : (K,) float32 ndarray
    depth : (H, W) float32 ndarray
        Distance of every pixel centre to the nearest pixel of another region
        (or the image border), pixels; 0 on region boundaries.
    interior_points, interior_colors, interior_runs, interior_region :
        Interior control points ``(Pi, 2)`` float64, their sampled colours
        ``(Pi, 3)`` float32, runs of consecutive points along a row
        (``(Ri + 1,)`` int64 offsets) and each run's region ``(Ri,)`` int32.
    ring_points, ring_colors, ring_runs, ring_region, ring_level, ring_closed :
        Resampled boundary contours of every level 0..MAX_RINGS: points
        ``(Pb, 2)`` float64, colours ``(Pb, 3)`` float32, ``(Rb + 1,)``
        offsets, and per contour its region, level and whether it is closed.
    timings : dict of str to float
        Seconds for ``resize``, ``segmentation``, ``analysis`` and ``total``.

    Every array is read-only: candidates share them.
    """

    image: np.ndarray
    regions: RegionMap
    area: np.ndarray
    mean_color: np.ndarray
    centroid: np.ndarray
    angle: np.ndarray
    elongation: np.ndarray
    radius: np.ndarray
    boundary_radius: np.ndarray
    depth: np.ndarray
    interior_points: np.ndarray
    interior_colors: np.ndarray
    interior_runs: np.ndarray
    interior_region: np.ndarray
    ring_points: np.ndarray
    ring_colors: np.ndarray
    ring_runs: np.ndarray
    ring_region: np.ndarray
    ring_level: np.ndarray
    ring_closed: np.ndarray
    timings: dict

    def __post_init__(self):
        # Shared by every candidate (and possibly cached): make it read-only.
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)

    @property
    def shape(self):
        """``(H, W)`` of the working image."""
        return self.image.shape[:2]

    def __repr__(self):
        h, w = self.shape
        return (f"SegmentedImage({w}x{h}, {self.regions.count} regions, "
                f"{len(self.interior_points)} interior and {len(self.ring_points)} "
                f"boundary control points)")


def _region_stats(labels, image, count):
    """Area, mean colour, centroid and central second moments of every region."""
    h, w = labels.shape
    flat = labels.ravel()
    area = np.bincount(flat, minlength=count).astype(np.int64)
    xs = np.tile(np.arange(w, dtype=np.float64), h)
    ys = np.repeat(np.arange(h, dtype=np.float64), w)
    inv = 1.0 / area
    cx = np.bincount(flat, xs, count) * inv
    cy = np.bincount(flat, ys, count) * inv
    dx = xs - cx[flat]
    dy = ys - cy[flat]
    mu20 = np.bincount(flat, dx * dx, count) * inv
    mu02 = np.bincount(flat, dy * dy, count) * inv
    mu11 = np.bincount(flat, dx * dy, count) * inv
    pix = image.reshape(-1, 3).astype(np.float64)
    mean = np.stack([np.bincount(flat, pix[:, c], count) for c in range(3)], 1) * inv[:, None]
    return area, mean.astype(np.float32), np.stack([cx, cy], 1), mu20, mu02, mu11


def _depth(labels):
    """Distance of each pixel to the nearest boundary pixel (4-neighbour label
    change, or the image border)."""
    inner = np.zeros(labels.shape, np.uint8)
    inner[1:-1, 1:-1] = 1
    lab = labels
    inner[1:, :] &= (lab[1:, :] == lab[:-1, :])
    inner[:-1, :] &= (lab[:-1, :] == lab[1:, :])
    inner[:, 1:] &= (lab[:, 1:] == lab[:, :-1])
    inner[:, :-1] &= (lab[:, :-1] == lab[:, 1:])
    return cv2.distanceTransform(inner, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float32)


def _max_per_label(values, order, starts, area):
    """Largest value per label and the flat index of its first occurrence.

    ``order`` sorts the pixels by label and ``starts`` (K,) indexes the first
    pixel of each label in that order.
    """
    v_s = values[order]
    best = np.maximum.reduceat(v_s, starts)
    hit = np.flatnonzero(v_s == np.repeat(best, area))
    group = np.repeat(np.arange(len(area)), area)[hit]
    _, first = np.unique(group, return_index=True)
    return best, order[hit[first]]


def _sample(image, pts):
    """Nearest-pixel colours of ``image`` at ``(P, 2)`` points x, y."""
    h, w = image.shape[:2]
    col = np.clip(np.rint(pts[:, 0]).astype(np.int64), 0, w - 1)
    row = np.clip(np.rint(pts[:, 1]).astype(np.int64), 0, h - 1)
    return image[row, col]


def _interior_nodes(labels, depth, centroid, angle, radius, xs_range, ys_range):
    """Row grids of every region, clipped to it (all regions at once)."""
    h, w = labels.shape
    count = len(radius)
    spacing = _SPACING * radius.astype(np.float64)
    cos, sin = np.cos(angle), np.sin(angle)
    u_lo, u_hi, v_lo, v_hi = xs_range[0], xs_range[1], ys_range[0], ys_range[1]
    i0 = np.floor(u_lo / spacing).astype(np.int64)
    i1 = np.ceil(u_hi / spacing).astype(np.int64)
    j0 = np.floor(v_lo / spacing).astype(np.int64)
    j1 = np.ceil(v_hi / spacing).astype(np.int64)
    n_i = i1 - i0 + 1
    n_j = j1 - j0 + 1
    per = n_i * n_j
    start = np.zeros(count + 1, np.int64)
    np.cumsum(per, out=start[1:])
    reg = np.repeat(np.arange(count), per)
    local = np.arange(start[-1], dtype=np.int64) - start[reg]
    jj = local // n_i[reg]
    ii = local - jj * n_i[reg]
    u = (i0[reg] + ii) * spacing[reg]
    v = (j0[reg] + jj) * spacing[reg]
    x = centroid[reg, 0] + u * cos[reg] - v * sin[reg]
    y = centroid[reg, 1] + u * sin[reg] + v * cos[reg]
    col = np.rint(x).astype(np.int64)
    row = np.rint(y).astype(np.int64)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    col_c = np.clip(col, 0, w - 1)
    row_c = np.clip(row, 0, h - 1)
    valid = (inside & (labels[row_c, col_c] == reg)
             & (depth[row_c, col_c] + 0.5 >= _INTERIOR_MIN_DEPTH * radius[reg]))
    # A run starts at a valid node whose predecessor in the row is not valid.
    prev_ok = np.zeros_like(valid)
    prev_ok[1:] = valid[:-1] & (ii[1:] > 0)
    keep = np.flatnonzero(valid)
    run_start = ~prev_ok[keep]
    pts = np.stack([x[keep], y[keep]], 1)
    runs = np.flatnonzero(run_start)
    run_off = np.append(runs, len(keep)).astype(np.int64)
    run_reg = reg[keep][runs].astype(np.int32)
    return pts, run_off, run_reg


def _rings(labels, depth, boundary_radius):
    """Boundary contours of every level, as smoothed, resampled chains."""
    norm = (depth + 0.5) / boundary_radius[labels]
    chains, chain_level = [], []
    for level in range(MAX_RINGS + 1):
        mask = (norm > _RING_FIRST + _RING_STEP * level).astype(np.uint8)
        if not mask.any():
            break
        contours, _ = cv2.findContours(mask, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
        chains.extend(contours)
        chain_level.extend([level] * len(contours))
    if not chains:
        empty = np.zeros((0, 2))
        return (empty, np.zeros(1, np.int64), np.zeros(0, np.int32), np.zeros(0, np.int16),
                np.zeros(0, bool))
    lengths = np.array([len(c) for c in chains], np.int64)
    pix = np.concatenate(chains).reshape(-1, 2).astype(np.float64)
    off = np.zeros(len(chains) + 1, np.int64)
    np.cumsum(lengths, out=off[1:])
    cid = np.repeat(np.arange(len(chains)), lengths)
    local = np.arange(off[-1]) - off[cid]
    first = pix[off[:-1]].astype(np.int64)
    region = labels[first[:, 1], first[:, 0]].astype(np.int32)
    rb = boundary_radius[region].astype(np.float64)
    # Circular moving average along each chain (window 2 w + 1, w ~ r_b).
    win = np.clip(np.rint(rb), 1, 4).astype(np.int64)
    acc = pix.copy()
    cnt = np.ones(len(pix))
    for k in range(1, int(win.max()) + 1):
        use = (win[cid] >= k)
        for sgn in (k, -k):
            src = off[cid] + (local + sgn) % lengths[cid]
            acc[use] += pix[src[use]]
        cnt[use] += 2
    smooth = acc / cnt[:, None]
    # Closed arc length: each chain plus its closing segment, chains 1 apart.
    nxt = off[cid] + (local + 1) % lengths[cid]
    seg = np.hypot(*(smooth[nxt] - smooth).T)
    total = np.bincount(cid, seg, len(chains))
    spacing = _SPACING * rb
    n_s = np.maximum(1, np.rint(total / spacing)).astype(np.int64)
    s_cum = np.cumsum(seg) - seg          # arc length at each chain point ...
    s_cum -= s_cum[off[:-1]][cid]          # ... from its chain's start
    base = np.zeros(len(chains))
    base[1:] = np.cumsum(total + 1.0)[:-1]
    # Key of every chain point and of its closing copy (strictly increasing).
    key = np.concatenate([base[cid] + s_cum, base + total])
    xy = np.concatenate([smooth, smooth[off[:-1]]])
    order = np.argsort(key, kind="stable")
    key, xy = key[order], xy[order]
    out_off = np.zeros(len(chains) + 1, np.int64)
    np.cumsum(n_s, out=out_off[1:])
    sid = np.repeat(np.arange(len(chains)), n_s)
    j = np.arange(out_off[-1]) - out_off[sid]
    target = base[sid] + j * (total[sid] / n_s[sid])
    pts = np.stack([np.interp(target, key, xy[:, 0]), np.interp(target, key, xy[:, 1])], 1)
    closed = n_s >= 3
    return pts, out_off, region, np.array(chain_level, np.int16), closed


def prepare(image, *, max_size=384, granularity=0.5):
    """Segment a photo and compute everything its candidates share.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].  Not modified.
    max_size : int, optional
        Longest side of the working image (the photo is shrunk with area
        averaging, never enlarged); paintings have this size.
    granularity : float in [0, 1], optional
        Mean-shift granularity (0 = few large regions, 1 = many small ones).

    Returns
    -------
    SegmentedImage

    Raises
    ------
    ImageError
        For an image that is not (H, W, 3) with finite values in [0, 1].
    PainterError
        (``RegionError``, a ValueError) for a bad ``granularity`` or
        ``max_size``.
    """
    t_start = time.perf_counter()
    image = check_image(image)
    if isinstance(max_size, bool) or not isinstance(max_size, numbers.Integral) or max_size < 8:
        raise StyleError(f"max_size must be an integer >= 8, got {max_size!r}", field="max_size")
    work = np.ascontiguousarray(resize_to_max(image, int(max_size)), dtype=np.float32)
    t_resize = time.perf_counter()
    regions = mean_shift(work, granularity=granularity)
    t_seg = time.perf_counter()

    labels = regions.labels
    h, w = labels.shape
    count = regions.count
    scale = max(h, w) / 384.0
    area, mean_color, centroid, mu20, mu02, mu11 = _region_stats(labels, work, count)
    angle = 0.5 * np.arctan2(2.0 * mu11, mu20 - mu02)
    spread = np.sqrt(((mu20 - mu02) * 0.5) ** 2 + mu11 ** 2)
    major = 0.5 * (mu20 + mu02) + spread
    minor = np.maximum(0.5 * (mu20 + mu02) - spread, 1.0 / 12.0)
    elongation = np.sqrt(major / minor)
    angle = np.where(area >= LARGE_REGION_FRACTION * h * w, 0.0, angle)

    depth = _depth(labels)
    flat = labels.ravel()
    order = np.argsort(flat, kind="stable")
    starts = np.zeros(count, np.int64)
    np.cumsum(area[:-1], out=starts[1:])
    max_depth, deepest = _max_per_label(depth.ravel(), order, starts, area)
    radius = np.clip(np.minimum(0.1 * np.sqrt(area), 0.8 * max_depth + 0.5),
                     max(1.0, 1.5 * scale), max(1.0, 6.0 * scale)).astype(np.float32)
    boundary_radius = np.clip(0.5 * radius, max(1.0, 1.25 * scale),
                              max(1.0, 3.0 * scale)).astype(np.float32)

    sampler = cv2.GaussianBlur(work, (0, 0), 0.5 * scale)
    # Extent of every region along and across its stroke direction.
    xs = np.tile(np.arange(w, dtype=np.float64), h)
    ys = np.repeat(np.arange(h, dtype=np.float64), w)
    ca, sa = np.cos(angle)[flat], np.sin(angle)[flat]
    dx, dy = xs - centroid[flat, 0], ys - centroid[flat, 1]
    u = dx * ca + dy * sa
    v = -dx * sa + dy * ca
    u_s, v_s = u[order], v[order]
    u_range = (np.minimum.reduceat(u_s, starts), np.maximum.reduceat(u_s, starts))
    v_range = (np.minimum.reduceat(v_s, starts), np.maximum.reduceat(v_s, starts))
    ipts, iruns, ireg = _interior_nodes(labels, depth, centroid, angle, radius, u_range,
                                        v_range)
    # Regions without an interior node get one dab at their deepest pixel.
    have = np.zeros(count, bool)
    have[ireg] = True
    missing = np.flatnonzero(~have)
    if missing.size:
        dab = np.stack([deepest[missing] % w, deepest[missing] // w], 1).astype(np.float64)
        iruns = np.concatenate([iruns[:-1], len(ipts) + np.arange(len(missing) + 1)])
        ipts = np.concatenate([ipts, dab])
        ireg = np.concatenate([ireg, missing.astype(np.int32)])
    rpts, rruns, rreg, rlevel, rclosed = _rings(labels, depth, boundary_radius)
    t_end = time.perf_counter()
    return SegmentedImage(
        image=work, regions=regions, area=area, mean_color=mean_color, centroid=centroid,
        angle=np.degrees(angle), elongation=elongation, radius=radius,
        boundary_radius=boundary_radius,
        depth=depth, interior_points=ipts, interior_colors=_sample(sampler, ipts),
        interior_runs=iruns, interior_region=ireg, ring_points=rpts,
        ring_colors=_sample(sampler, rpts), ring_runs=rruns, ring_region=rreg,
        ring_level=rlevel, ring_closed=rclosed,
        timings={"resize": t_resize - t_start, "segmentation": t_seg - t_resize,
                 "analysis": t_end - t_seg, "total": t_end - t_start})


# ============================================================== kernels
@numba.njit(cache=True, nogil=True)
def _fragment(pts, cols, run_off, caps, max_turn, col_break2, out_idx, out_off):
    """Cut runs of control points into strokes.

    A stroke ends before a point whose colour is farther than
    ``sqrt(col_break2)`` from the running mean of the stroke's colours (the
    next stroke starts at that point), and at a point where the accumulated
    turning would exceed ``max_turn`` or the stroke already holds ``caps[start]``
    points (the next stroke starts at the same point, so the path stays
    connected).  Returns (number of strokes, number of indices written).
    """
    n_out = 0
    n_str = 0
    for r in range(len(run_off) - 1):
        a = run_off[r]
        b = run_off[r + 1]
        if b <= a:
            continue
        out_off[n_str] = n_out
        out_idx[n_out] = a
        n_out += 1
        cnt = 1
        m0, m1, m2 = cols[a, 0], cols[a, 1], cols[a, 2]
        turn = 0.0
        has_h = False
        h_prev = 0.0
        cap = caps[a]
        for j in range(a + 1, b):
            e0 = cols[j, 0] - m0 / cnt
            e1 = cols[j, 1] - m1 / cnt
            e2 = cols[j, 2] - m2 / cnt
            if e0 * e0 + e1 * e1 + e2 * e2 > col_break2:
                n_str += 1
                out_off[n_str] = n_out
                out_idx[n_out] = j
                n_out += 1
                cnt = 1
                m0, m1, m2 = cols[j, 0], cols[j, 1], cols[j, 2]
                turn = 0.0
                has_h = False
                cap = caps[j]
                continue
            hd = math.atan2(pts[j, 1] - pts[j - 1, 1], pts[j, 0] - pts[j - 1, 0])
            split = cnt >= cap
            if not split and has_h:
                t = hd - h_prev
                if t > math.pi:
                    t -= 2.0 * math.pi
                elif t < -math.pi:
                    t += 2.0 * math.pi
                if abs(turn + t) > max_turn:
                    split = True
                else:
                    turn += t
            if split:
                n_str += 1
                out_off[n_str] = n_out
                out_idx[n_out] = j - 1
                n_out += 1
                cnt = 1
                m0, m1, m2 = cols[j - 1, 0], cols[j - 1, 1], cols[j - 1, 2]
                turn = 0.0
                cap = caps[j - 1]
            out_idx[n_out] = j
            n_out += 1
            cnt += 1
            m0 += cols[j, 0]
            m1 += cols[j, 1]
            m2 += cols[j, 2]
            h_prev = hd
            has_h = True
        n_str += 1
    out_off[n_str] = n_out
    return n_str, n_out


@numba.njit(cache=True, nogil=True)
def _densify(knots, koff, jag, sub, dense_off, out):
    """Dense control points of the blended Catmull-Rom / linear curve.

    Span ``k`` of a stroke (knots ``P_k .. P_k+1``) contributes the ``sub``
    samples ``(1 - jag) CR(t) + jag L(t)``, ``t = i / sub`` (``i = 0`` is the
    knot itself); the last knot ends the stroke.
    """
    n = len(koff) - 1
    for s in range(n):
        a = koff[s]
        k = koff[s + 1] - a
        o = dense_off[s]
        for span in range(k - 1):
            i1 = a + span
            i2 = i1 + 1
            for c in range(2):
                p1 = knots[i1, c]
                p2 = knots[i2, c]
                p0 = knots[i1 - 1, c] if span > 0 else 2.0 * p1 - p2
                p3 = knots[i2 + 1, c] if span < k - 2 else 2.0 * p2 - p1
                for i in range(sub):
                    t = i / sub
                    t2 = t * t
                    cr = 0.5 * (2.0 * p1 + (p2 - p0) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                                + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t2 * t)
                    lin = p1 + (p2 - p1) * t
                    out[o + span * sub + i, c] = (1.0 - jag) * cr + jag * lin
        last = o + (k - 1) * sub
        out[last, 0] = knots[a + k - 1, 0]
        out[last, 1] = knots[a + k - 1, 1]


# ============================================================== planning
@dataclass(frozen=True, eq=False)
class SegmentedPlan:
    """The strokes of one candidate, with what placed them.

    Attributes
    ----------
    strokes : StrokeSet
        In drawing order; its control points are the dense samples handed to
        the renderer (see the module docstring on jaggedness).
    knots : (P, 2) float64 ndarray
        Placement control points (after undulation), stroke ``i`` owning
        ``knots[knot_offsets[i]:knot_offsets[i + 1]]``.
    knot_offsets : (N + 1,) int64 ndarray
    placed : (P, 2) float64 ndarray
        The knots before undulation.
    region : (N,) int32 ndarray
        Region of every stroke.
    boundary : (N,) bool ndarray
        True for boundary strokes, False for interior strokes.
    level : (N,) int16 ndarray
        Boundary level (0 = the region's own outline), -1 for interior strokes.
    sampled : (N, 3) float32 ndarray
        Mean image colour along each stroke, before mood and jitter.
    ground : (H, W, 3) float32 ndarray
        The canvas under the strokes: mood-transformed region mean colours.
    ordering : Ordering
        The rule that ordered the strokes within each group.
    """

    strokes: StrokeSet
    knots: np.ndarray
    knot_offsets: np.ndarray
    placed: np.ndarray
    region: np.ndarray
    boundary: np.ndarray
    level: np.ndarray
    sampled: np.ndarray
    ground: np.ndarray
    ordering: Ordering


def _cut(pts, cols, runs, caps, max_turn):
    """Run :func:`_fragment`; return (gather index, stroke offsets, run of stroke)."""
    n_pts = len(pts)
    out_idx = np.empty(2 * n_pts + 1, np.int64)
    out_off = np.empty(n_pts + len(runs) + 1, np.int64)
    n_str, n_out = _fragment(np.ascontiguousarray(pts, np.float64),
                             np.ascontiguousarray(cols, np.float32),
                             runs, caps, float(max_turn), float(COLOR_BREAK ** 2),
                             out_idx, out_off)
    idx = out_idx[:n_out]
    off = out_off[:n_str + 1].copy()
    # Run of each stroke: the run holding its first point.
    run_of = np.searchsorted(runs, idx[off[:-1]], side="right") - 1
    return idx, off, run_of


def _rolled_rings(prepared, keep, rng):
    """Gather the kept contours, each rotated to a random start; closed
    contours repeat their first point at the end."""
    runs = prepared.ring_runs
    n_s = np.diff(runs)[keep]
    start = runs[:-1][keep]
    closed = prepared.ring_closed[keep]
    shift = rng.integers(0, np.iinfo(np.int64).max, size=len(keep)) % np.maximum(n_s, 1)
    out_len = n_s + closed
    off = np.zeros(len(keep) + 1, np.int64)
    np.cumsum(out_len, out=off[1:])
    cid = np.repeat(np.arange(len(keep)), out_len)
    local = np.arange(off[-1]) - off[cid]
    src = start[cid] + (local + shift[cid]) % n_s[cid]
    return src, off


def _segment_ids(off):
    return np.repeat(np.arange(len(off) - 1), np.diff(off))


def _undulate(knots, off, amplitude, wavelength, phase):
    """Sinusoidal offset of every knot across its stroke (vectorised)."""
    if not np.any(amplitude > 0):
        return knots.copy()
    sid = _segment_ids(off)
    i = np.arange(len(knots))
    prev = np.maximum(i - 1, off[:-1][sid])
    nxt = np.minimum(i + 1, off[1:][sid] - 1)
    tan = knots[nxt] - knots[prev]
    tl = np.hypot(tan[:, 0], tan[:, 1])
    normal = np.where(tl[:, None] > 1e-9, np.stack([-tan[:, 1], tan[:, 0]], 1)
                      / np.maximum(tl, 1e-9)[:, None], 0.0)
    seg = np.zeros(len(knots))
    seg[1:] = np.hypot(*(knots[1:] - knots[:-1]).T)
    seg[off[:-1][np.diff(off) > 0]] = 0.0
    s = np.cumsum(seg)
    s -= s[off[:-1]][sid]
    wave = amplitude[sid] * np.sin(2.0 * np.pi * s / wavelength[sid] + phase[sid])
    return knots + normal * wave[:, None]


def plan_segmented(prepared, params, *, rng, ordering="random", salience=None):
    """Place, fragment, colour and shape the strokes of one candidate.

    Parameters
    ----------
    prepared : SegmentedImage
        From :func:`prepare`.
    params : SegmentationParams
    rng : int, numpy.random.Generator or None
        Source of every random choice (see :func:`painter.rng.check_random_state`).
    ordering : str or Ordering, optional
        Order of the strokes within each group (interior strokes, then each
        boundary level from the innermost out), by their final colours; see
        :func:`painter.order.rules.parse_ordering`.  ``"salience"`` draws the
        least salient strokes of each group first.
    salience : (H, W) float ndarray, optional
        The salience map of ``prepared.image`` for the ``salience`` ordering
        (:func:`painter.order.rules.ordering_salience`), so that candidates of
        one image share one measurement; measured here when omitted.  Ignored
        by the other orderings.

    Returns
    -------
    SegmentedPlan
    """
    if not isinstance(prepared, SegmentedImage):
        raise ImageError(f"prepared must be a SegmentedImage from segpaint.prepare, got "
                         f"{type(prepared).__name__}")
    if not isinstance(params, SegmentationParams):
        raise StyleError(f"params must be SegmentationParams, got {type(params).__name__}",
                         field="params")
    ordering = parse_ordering(ordering)
    r_int, r_bnd, r_col, r_und, r_ord = check_random_state(rng).spawn(5)
    h, w = prepared.shape
    if ordering.method != "salience":
        salience = None
    elif salience is None:
        salience = ordering_salience(prepared.image, ordering)
    elif np.shape(salience) != (h, w):
        raise ImageError(f"salience map has shape {np.shape(salience)}, the image {(h, w)}")
    max_turn = math.radians(params.bend_degrees)

    # Interior strokes.
    ipts = prepared.interior_points
    caps = r_int.integers(_CAPS_INTERIOR[0], _CAPS_INTERIOR[1] + 1, size=len(ipts))
    i_idx, i_off, i_run = _cut(ipts, prepared.interior_colors, prepared.interior_runs, caps,
                               max_turn)
    i_reg = prepared.interior_region[i_run]
    i_knots = ipts[i_idx]
    # Rows shift across by up to a quarter spacing, so regions are not ruled.
    across = r_int.uniform(-0.25, 0.25, size=len(i_reg)) * _SPACING * prepared.radius[i_reg]
    ang = np.radians(prepared.angle[i_reg])
    i_knots = i_knots + (np.stack([-np.sin(ang), np.cos(ang)], 1)
                         * across[:, None])[_segment_ids(i_off)]
    i_cols = prepared.interior_colors[i_idx]

    # Boundary strokes, levels 0..rings.
    keep = np.flatnonzero(prepared.ring_level <= params.rings)
    src, c_off = _rolled_rings(prepared, keep, r_bnd)
    b_pts = prepared.ring_points[src]
    b_cols_all = prepared.ring_colors[src]
    caps = r_bnd.integers(_CAPS_BOUNDARY[0], _CAPS_BOUNDARY[1] + 1, size=len(b_pts))
    b_idx, b_off, b_run = _cut(b_pts, b_cols_all, c_off, caps, max_turn)
    b_reg = prepared.ring_region[keep][b_run]
    b_lev = prepared.ring_level[keep][b_run]
    b_knots = b_pts[b_idx]
    b_cols = b_cols_all[b_idx]

    n_i, n_b = len(i_reg), len(b_reg)
    n = n_i + n_b
    koff = np.concatenate([i_off, b_off[1:] + i_off[-1]])
    knots = np.concatenate([i_knots, b_knots]).astype(np.float64)
    cols = np.concatenate([i_cols, b_cols]).astype(np.float64)
    region = np.concatenate([i_reg, b_reg]).astype(np.int32)
    boundary = np.concatenate([np.zeros(n_i, bool), np.ones(n_b, bool)])
    level = np.concatenate([np.full(n_i, -1, np.int16), b_lev.astype(np.int16)])
    lengths = np.diff(koff)
    sampled = (np.add.reduceat(cols, koff[:-1], axis=0) / lengths[:, None]).astype(np.float32)
    radius = np.where(boundary, prepared.boundary_radius[region],
                      prepared.radius[region]).astype(np.float32)

    # Colour: mood, then jitter uniform in a ball of radius 0.3 p1.
    direction = r_col.normal(size=(n, 3))
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
    dist = _JITTER_MAX * params.colour_jitter * r_col.random(n) ** (1.0 / 3.0)
    color = mood_transform(sampled, params.pleasure, params.arousal)
    color = np.clip(color + direction * dist[:, None], 0.0, 1.0)
    texture = r_col.integers(0, 2 ** 32, size=n, dtype=np.uint32)

    # Drawing order: interior, then boundary levels from the innermost out,
    # each group sorted by the ordering.
    group = np.where(boundary, MAX_RINGS + 1 - level.astype(np.int64), 0)
    keys = None if salience is None else stroke_salience(knots, koff, salience)
    order = order_within_layers(group, color, ordering, rng=r_ord, salience=keys)
    lengths = lengths[order]
    new_off = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=new_off[1:])
    gather = np.arange(new_off[-1]) + np.repeat(koff[:-1][order] - new_off[:-1], lengths)
    placed = knots[gather]
    koff = new_off
    region, boundary, level = region[order], boundary[order], level[order]
    sampled, radius = sampled[order], radius[order]
    color, texture = color[order], texture[order]

    # Undulation, weighted by the dampening between interior and boundary.
    weight = np.where(boundary, params.dampening, 1.0 - params.dampening)
    amplitude = _UNDULATION_MAX * params.undulation * weight * radius
    wavelength = r_und.uniform(3.5, 5.5, size=n) * _SPACING * radius
    phase = r_und.uniform(0.0, 2.0 * np.pi, size=n)
    knots = _undulate(placed, koff, amplitude, wavelength, phase)

    # Jaggedness: dense samples of the blended curve for the B-spline renderer.
    lengths = np.diff(koff)
    dense_len = (lengths - 1) * SUBDIVISIONS + 1
    dense_off = np.zeros(n + 1, np.int64)
    np.cumsum(dense_len, out=dense_off[1:])
    dense = np.empty((dense_off[-1], 2), np.float64)
    _densify(knots, koff, float(params.jaggedness), SUBDIVISIONS, dense_off, dense)

    rgba = np.concatenate([color, np.ones((n, 1))], axis=1)
    strokes = StrokeSet(dense, dense_off, radius, rgba, boundary.astype(np.int16), texture,
                        width=w, height=h)
    ground = mood_transform(prepared.mean_color, params.pleasure,
                            params.arousal)[prepared.regions.labels]
    return SegmentedPlan(strokes=strokes, knots=knots, knot_offsets=koff, placed=placed,
                         region=region, boundary=boundary, level=level, sampled=sampled,
                         ground=ground, ordering=ordering)


# ============================================================== painting
def paint_segmented(prepared, params, *, seed, ordering="random", lighting=True,
                    progress=None, salience=None):
    """Paint one candidate of a prepared image.

    Parameters
    ----------
    prepared : SegmentedImage
        From :func:`prepare`; the painting has its working size.
    params : SegmentationParams
    seed : int
        Seed of every random choice; same seed and inputs give the same
        painting, byte for byte.
    ordering : str or Ordering, optional
        Stroke order within each group (see :func:`plan_segmented`).
    lighting : bool, optional
        Shade the paint relief (bump mapping); otherwise ``canvas`` equals
        ``unlit``.
    progress : callable, optional
        ``progress(fraction, stage)`` after planning, rendering and lighting;
        raising from it cancels the painting.
    salience : (H, W) float ndarray, optional
        A salience map of ``prepared.image`` for the ``salience`` ordering
        (see :func:`plan_segmented`).

    Returns
    -------
    Painting
        ``style`` is ``params``, ``ordering`` the ordering used and ``ground`` the
        region colours the strokes were painted on (also the background of
        its SVG); timings ``strokes``, ``render``, ``lighting`` and ``total``.

    Raises
    ------
    StyleError
        If ``params`` is not a :class:`SegmentationParams`.
    SeedError
        For a seed that is not a non-negative integer.
    ImageError
        If ``prepared`` is not a :class:`SegmentedImage`.
    PaintingCancelled
        If ``progress`` raised.
    """
    t0 = time.perf_counter()
    seed = check_seed(seed)
    report = Progress(progress, 3)
    report("start", 0)
    plan = plan_segmented(prepared, params, rng=seed, ordering=ordering, salience=salience)
    t1 = time.perf_counter()
    report("strokes")
    h, w = prepared.shape
    unlit, height = render_strokes(plan.strokes, canvas=plan.ground,
                                   height=np.zeros((h, w), np.float32), bristle=_BRISTLE,
                                   texture_scale=_TEXTURE_SCALE, brush_height=_BRUSH_HEIGHT,
                                   stroke_height=_STROKE_HEIGHT)
    t2 = time.perf_counter()
    report("rendering")
    canvas = apply_lighting(unlit, height, azimuth=_AZIMUTH) if lighting else unlit.copy()
    t3 = time.perf_counter()
    report("lighting")
    timings = {"strokes": t1 - t0, "render": t2 - t1, "lighting": t3 - t2, "total": t3 - t0}
    return Painting(canvas=canvas, unlit=unlit, height=height, strokes=plan.strokes,
                    timings=timings, style=params, seed=seed, ordering=plan.ordering,
                    ground=plan.ground)


def paint_candidates(prepared, params_list, *, seed, ordering="random", lighting=True):
    """Paint the candidates of one generation (typically 9).

    All candidates use the same ``seed``, so they differ only by their
    parameters.

    Parameters
    ----------
    prepared : SegmentedImage
    params_list : sequence of SegmentationParams
        (a genome sequence or a dict is converted with
        :meth:`SegmentationParams.from_genome` / ``from_dict``).
    seed : int
    ordering : str or Ordering, optional
    lighting : bool, optional

    Returns
    -------
    list of Painting
        In the order of ``params_list``.
    """
    seed = check_seed(seed)
    ordering = parse_ordering(ordering)
    salience = ordering_salience(prepared.image, ordering)   # once for every candidate
    out = []
    for params in params_list:
        if isinstance(params, dict):
            params = SegmentationParams.from_dict(params)
        elif not isinstance(params, SegmentationParams):
            params = SegmentationParams.from_genome(params)
        out.append(paint_segmented(prepared, params, seed=seed, ordering=ordering,
                                   lighting=lighting, salience=salience))
    return out

