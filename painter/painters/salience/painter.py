"""Salience-adaptive painting, one pass (seed 000 §2.2.2).

:func:`analyse` computes once what every painting of a photo shares (a
:class:`SalienceAnalysis`): the salience map and class probabilities
(:func:`painter.salience.measure_salience`), the Gaussian-derivative gradient
and its tangent directions, a blurred photo for the stroke colour tests, an
integral image for footprint colours, the ground and the scale of the edge
maps.  A painting is then described by a :class:`Genome`: the seed point of
every stroke and a per-stroke noise key.  Everything else follows from the
genome, the analysis and the parameters, deterministically:

* **growth** (:func:`~.growth.grow_strokes`, numba over all strokes): each stroke
  grows from its seed in both directions by hops along the tangent of the
  gradient (perpendicular to it), each direction turned by Gaussian noise
  ``G(0, direction_noise)``; the hop length is Gaussian with mean
  ``L = max_hop / (1 + (max_hop / min_hop - 1) s)`` and standard deviation
  ``L / 4`` (clipped to ``[L / 4, 2 L]``), ``s`` the salience at the seed,
  so it falls as salience rises.  An end stops when its next hop would turn
  by more than ``max_turn``, leave the canvas, or reach a pixel whose colour
  (the photo blurred by 1 px) is more than ``colour_threshold`` (RGB
  distance) from the mean colour of the pixels the stroke visited, or after
  ``max_hops`` hops.  Where the gradient vanishes a hop keeps the previous
  direction (the first one takes a random direction from the stroke's key).
  The noise comes from a counter-based hash of the stroke's key, so a stroke
  grows the same wherever it sits in the genome.
* **strokes**: the visited pixels are the knots of a uniform Catmull-Rom
  curve (end knots mirrored), sampled 3 times per span as the control
  points the renderer takes.  The stroke salience ``s̄`` is the mean salience
  at its knots; its radius ``r = max_radius / (1 + (max_radius / min_radius
  - 1) s̄)``; its colour the mean photo colour of its footprint (box means of
  side ``2 r + 1`` at its knots, from an integral image).
* **styles**: the mean edge and ridge probabilities ``e``, ``g`` at the knots
  (zero for a model without such classes), times ``style_strength``, blend
  three styles: *flat* (weight ``1 - e - g``), *edge* (a crisp body, little
  bristle texture, a high rounded relief and 0.85 of the radius) and *ridge*
  (streaky bristles, 0.7 of the radius and the colour pulled half way to the
  colour on the ridge line itself).  The blend gives each stroke its own
  renderer settings (:func:`painter.render.raster.render_strokes`).
* **rendering**: least salient first (:func:`painter.order.rules.salience_order`),
  over a ground, then lit
  (:func:`painter.render.lighting.apply_lighting`, light from 135°); the
  ground is the photo blurred by the largest radius, posterised to 16 levels
  per channel (:func:`ground`).

Lengths are pixels at 512 px on the longest side, scaled with the canvas;
the stroke count is per 512 x 512 and scales with the area.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np

from ...errors import StyleError
from ...fields.gradients import blur, luminance
from ...imageio import check_image
from ...order.rules import salience_order
from ...render.lighting import apply_lighting
from ...render.raster import render_strokes
from ...rng import check_random_state
from ...salience import SalienceError, SalienceResult, measure_salience
from ...strokes.strokeset import StrokeSet
from ..result import Painting, Progress
from .growth import catmull_rom, footprint_colours, grow_strokes
from .params import REFERENCE_SIZE, SalienceParams

__all__ = ["SalienceAnalysis", "Genome", "PlannedStrokes", "analyse", "random_genome",
           "stroke_count", "grow_strokes", "plan_strokes", "ground", "render_planned",
           "render_genome", "edge_map", "fitness", "evaluate_genome", "paint_salient",
           "SUBDIVISIONS", "STYLES", "GROUND_LEVELS"]

#: Control points per Catmull-Rom span handed to the renderer.
SUBDIVISIONS = 3
#: Renderer settings of the three stroke styles: bristle, brush height,
#: stroke height, radius factor, pull toward the centre-line colour.
STYLES = {"flat": (0.5, 0.4, 0.3, 1.0, 0.0),
          "edge": (0.15, 0.2, 0.9, 0.85, 0.0),
          "ridge": (0.85, 0.8, 0.4, 0.7, 0.5)}
_AZIMUTH = 135.0
_TEXTURE_SCALE = 1.0
_FLAT_GRADIENT = 1e-4        # gradient magnitude below which a pixel has no direction


# ================================================================ analysis
@dataclass(eq=False)
class SalienceAnalysis:
    """What every painting of one photo shares (computed once, :func:`analyse`).

    Attributes
    ----------
    image : (H, W, 3) float32 ndarray
    salience : SalienceResult
    tangent : (H, W, 2) float32 ndarray
        Unit ``(x, y)`` directions perpendicular to the Gaussian-derivative
        gradient (zero where it vanishes).
    smooth : (H, W, 3) float32 ndarray
        The photo blurred by 1 px: colours of the growth test.
    integral : (H + 1, W + 1, 3) float64 ndarray
        Integral image of the photo (footprint colours).
    p_edge, p_ridge : (H, W) float32 ndarray
        Probabilities of the model's ``edge`` and ``ridge`` classes (zeros
        if it has none).
    edge_scale : float
        Gradient magnitude that the edge maps divide by: the 99th percentile
        of the photo's own (at least 1e-3) over the 99th percentile of the
        salience map, so that the photo's edge map and its salience map are
        on one scale.
    gradient_sigma, jnd, jnd_spread : float
        The parameters the analysis was made with.
    scale : float
        Longest side / 512.
    """

    image: np.ndarray
    salience: SalienceResult
    tangent: np.ndarray
    smooth: np.ndarray
    integral: np.ndarray
    p_edge: np.ndarray
    p_ridge: np.ndarray
    edge_scale: float
    gradient_sigma: float
    jnd: float
    jnd_spread: float
    scale: float

    @property
    def shape(self):
        """(H, W)."""
        return self.image.shape[:2]

    def matches(self, params):
        """Whether ``params`` give this analysis (its gradient scale and JND)."""
        return (params.gradient_sigma, params.jnd, params.jnd_spread) == \
            (self.gradient_sigma, self.jnd, self.jnd_spread)


def _gradient_magnitude(gray, sigma):
    smooth = blur(gray, sigma)
    gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3, scale=0.125,
                   borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3, scale=0.125,
                   borderType=cv2.BORDER_REFLECT_101)
    return gx, gy


def analyse(image, params=None, *, model="default", salience=None, seed=0):
    """Analyse a photo once for any number of salience paintings.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].  Not modified.
    params : SalienceParams or dict, optional
        Only ``gradient_sigma``, ``jnd`` and ``jnd_spread`` matter here.
    model : str, path or SalienceModel, optional
        Salience classifier (:func:`painter.salience.load_model`).
    salience : SalienceResult, optional
        A salience already measured for this image (then ``model``, ``jnd``
        and ``jnd_spread`` are not used).
    seed : int, optional
        Seed of the salience measure's sampling.

    Returns
    -------
    SalienceAnalysis
    """
    image = np.ascontiguousarray(check_image(image))
    params = _check_params(params)
    h, w = image.shape[:2]
    if salience is None:
        salience = measure_salience(image, model=model, jnd=params.jnd,
                                    jnd_spread=params.jnd_spread, seed=seed)
    elif not isinstance(salience, SalienceResult) or salience.shape != (h, w):
        got = getattr(salience, "shape", type(salience).__name__)
        raise SalienceError(f"salience must be a SalienceResult of shape {(h, w)}, got {got}",
                            field="salience")
    gx, gy = _gradient_magnitude(luminance(image), params.gradient_sigma)
    mag = np.sqrt(gx * gx + gy * gy)
    inv = np.divide(1.0, mag, out=np.zeros_like(mag), where=mag > _FLAT_GRADIENT)
    tangent = np.stack([-gy * inv, gx * inv], axis=-1).astype(np.float32)
    integral = cv2.integral(image.astype(np.float64))
    # The photo's own edge map gets the 99th percentile of the salience map, so
    # that E and S of eq. 14 are on one scale.
    s99 = max(float(np.percentile(salience.salience, 99)), 1e-3)
    edge_scale = max(float(np.percentile(mag, 99)), 1e-3) / s99
    return SalienceAnalysis(
        image=image, salience=salience, tangent=np.ascontiguousarray(tangent),
        smooth=np.ascontiguousarray(blur(image, 1.0)), integral=integral,
        p_edge=np.ascontiguousarray(salience.probability_of("edge")),
        p_ridge=np.ascontiguousarray(salience.probability_of("ridge")),
        edge_scale=edge_scale, gradient_sigma=params.gradient_sigma, jnd=params.jnd,
        jnd_spread=params.jnd_spread, scale=max(h, w) / REFERENCE_SIZE)


def _check_params(params):
    if params is None:
        return SalienceParams()
    if isinstance(params, SalienceParams):
        return params
    if isinstance(params, dict):
        return SalienceParams.from_dict(params)
    raise StyleError(f"params must be SalienceParams or a dict, got {type(params).__name__}",
                     field="params")


# ================================================================ genomes
@dataclass(frozen=True, eq=False)
class Genome:
    """One painting as plain arrays: its strokes' seeds and noise keys.

    Attributes
    ----------
    seeds : (N, 2) float32 ndarray
        Seed points ``(x, y)`` in pixels.
    keys : (N,) uint32 ndarray
        Each stroke's noise key (its hop noise and first direction).
    """

    seeds: np.ndarray
    keys: np.ndarray

    def __post_init__(self):
        seeds = np.ascontiguousarray(self.seeds, np.float32).reshape(-1, 2)
        keys = np.ascontiguousarray(self.keys, np.uint32).reshape(-1)
        if len(seeds) != len(keys):
            raise StyleError(f"a genome needs one key per seed, got {len(seeds)} seeds and "
                             f"{len(keys)} keys", field="genome")
        object.__setattr__(self, "seeds", seeds)
        object.__setattr__(self, "keys", keys)

    def __len__(self):
        return len(self.keys)

    def take(self, index):
        """The genome of the strokes ``index`` (a mask or indices)."""
        return Genome(self.seeds[index], self.keys[index])

    @staticmethod
    def concatenate(genomes):
        return Genome(np.concatenate([g.seeds for g in genomes]),
                      np.concatenate([g.keys for g in genomes]))

    def to_dict(self):
        """JSON-compatible form: ``{"seeds": [[x, y], ...], "keys": [...]}``."""
        return {"seeds": self.seeds.tolist(), "keys": self.keys.tolist()}

    @classmethod
    def from_dict(cls, data):
        try:
            return cls(np.asarray(data["seeds"], np.float32).reshape(-1, 2),
                       np.asarray(data["keys"], np.uint64).astype(np.uint32))
        except (KeyError, TypeError, ValueError) as exc:
            raise StyleError(f"not a genome: {exc}", field="genome") from None

    def __eq__(self, other):
        return (isinstance(other, Genome) and np.array_equal(self.seeds, other.seeds)
                and np.array_equal(self.keys, other.keys))

    def __repr__(self):
        return f"Genome({len(self)} strokes)"


def stroke_count(params, shape):
    """Strokes of a painting of ``shape``: ``params.strokes`` per 512², by area."""
    h, w = shape
    return max(1, int(round(params.strokes * h * w / REFERENCE_SIZE ** 2)))


def random_genome(analysis, params, *, rng, count=None):
    """Scatter stroke seeds with a bias toward salience.

    Pixel ``p`` is drawn with probability ``(1 - b) / N + b S(p) / Σ S``
    (``b = seed_bias``; uniform where the salience is all zero), the seed
    jittered uniformly within the pixel.

    Parameters
    ----------
    analysis : SalienceAnalysis
    params : SalienceParams
    rng : numpy.random.Generator
    count : int, optional
        Number of strokes (default :func:`stroke_count`).

    Returns
    -------
    Genome
    """
    h, w = analysis.shape
    n = stroke_count(params, (h, w)) if count is None else int(count)
    s = analysis.salience.salience.ravel().astype(np.float64)
    total = s.sum()
    b = params.seed_bias if total > 0 else 0.0
    p = np.full(s.size, (1.0 - b) / s.size)
    if total > 0:
        p += b * s / total
    p /= p.sum()
    idx = rng.choice(s.size, size=n, p=p)
    jitter = rng.uniform(-0.5, 0.5, size=(n, 2))
    seeds = np.stack([idx % w, idx // w], axis=1) + jitter
    seeds[:, 0] = np.clip(seeds[:, 0], 0, w - 1)
    seeds[:, 1] = np.clip(seeds[:, 1], 0, h - 1)
    keys = rng.integers(0, 2 ** 32, size=n, dtype=np.uint32)
    return Genome(seeds.astype(np.float32), keys)


def _mean_at(values, knots, offsets):
    h, w = values.shape[:2]
    cols = np.clip(np.rint(knots[:, 0]), 0, w - 1).astype(np.int64)
    rows = np.clip(np.rint(knots[:, 1]), 0, h - 1).astype(np.int64)
    v = values[rows, cols].astype(np.float64)
    sums = np.add.reduceat(v, offsets[:-1], axis=0)
    counts = np.diff(offsets)
    return sums / (counts if v.ndim == 1 else counts[:, None])


@dataclass(frozen=True, eq=False)
class PlannedStrokes:
    """The strokes of a genome, ready to render (:func:`plan_strokes`).

    Attributes
    ----------
    strokes : StrokeSet
        In drawing order (least salient first).
    order : (N,) int64 ndarray
        ``strokes[j]`` is genome stroke ``order[j]``.
    salience : (N,) float64 ndarray
        Stroke salience in genome order.
    bristle, brush_height, stroke_height : (N,) float32 ndarray
        Renderer settings in drawing order.
    knot_counts : (N,) int64 ndarray
        Knots per stroke, in genome order.
    """

    strokes: StrokeSet
    order: np.ndarray
    salience: np.ndarray
    bristle: np.ndarray
    brush_height: np.ndarray
    stroke_height: np.ndarray
    knot_counts: np.ndarray


def plan_strokes(analysis, params, genome):
    """Grow, colour, style and order the strokes of a genome.

    Returns
    -------
    PlannedStrokes
    """
    h, w = analysis.shape
    knots, offsets = grow_strokes(analysis, params, genome)
    n = len(genome)
    sal = _mean_at(analysis.salience.salience, knots, offsets) if n else np.zeros(0)
    s = analysis.scale
    r_min, r_max = params.min_radius * s, max(params.max_radius, params.min_radius) * s
    radius = r_max / (1.0 + (r_max / r_min - 1.0) * sal)
    if n:
        p_edge = _mean_at(analysis.p_edge, knots, offsets) * params.style_strength
        p_ridge = _mean_at(analysis.p_ridge, knots, offsets) * params.style_strength
        line_colour = _mean_at(analysis.image, knots, offsets)
    else:
        p_edge = p_ridge = np.zeros(0)
        line_colour = np.zeros((0, 3))
    p_flat = np.clip(1.0 - p_edge - p_ridge, 0.0, 1.0)
    styles = np.array([STYLES["flat"], STYLES["edge"], STYLES["ridge"]])
    weights = np.stack([p_flat, p_edge, p_ridge], axis=1)
    weights /= np.maximum(weights.sum(axis=1, keepdims=True), 1e-12)
    mix = weights @ styles                                      # (N, 5)
    radius = np.maximum(radius * mix[:, 3], 0.5).astype(np.float32)
    colour = footprint_colours(knots, offsets, radius, analysis.integral, (h, w))
    pull = mix[:, 4:5]
    colour = (1.0 - pull) * colour + pull * line_colour
    rgba = np.concatenate([np.clip(colour, 0, 1), np.full((n, 1), params.opacity)], axis=1)
    lengths = np.diff(offsets)
    dense, dense_off = catmull_rom(knots, offsets, SUBDIVISIONS)
    order = salience_order(knots, offsets, analysis.salience.salience)
    strokes = StrokeSet(dense, dense_off, radius, rgba, np.zeros(n, np.int16), genome.keys,
                        width=w, height=h).take(order)
    return PlannedStrokes(strokes=strokes, order=order, salience=sal,
                          bristle=mix[order, 0].astype(np.float32),
                          brush_height=mix[order, 1].astype(np.float32),
                          stroke_height=mix[order, 2].astype(np.float32),
                          knot_counts=lengths)


# ================================================================ rendering & fitness
#: Levels per channel of the ground (the blurred photo, posterised).
GROUND_LEVELS = 16


def ground(analysis, params):
    """The canvas before the first stroke.

    The photo blurred by the largest radius and posterised to
    :data:`GROUND_LEVELS` levels per channel: it shows in the gaps between
    strokes (about a sixth of the canvas), and its few colours in long runs
    keep the SVG's background small.

    Returns
    -------
    (H, W, 3) float32 ndarray
    """
    soft = blur(analysis.image, float(params.max_radius * analysis.scale))
    step = GROUND_LEVELS - 1
    return (np.round(soft * step) / step).astype(np.float32)


def render_planned(analysis, params, planned):
    """Unlit canvas and height field of planned strokes."""
    h, w = analysis.shape
    return render_strokes(planned.strokes, canvas=ground(analysis, params),
                          height=np.zeros((h, w), np.float32), bristle=planned.bristle,
                          texture_scale=_TEXTURE_SCALE, brush_height=planned.brush_height,
                          stroke_height=planned.stroke_height)


def edge_map(canvas, analysis):
    """``E(Ψ)`` of eq. 14: the Gaussian-derivative edge map of a painting.

    The gradient magnitude of the luminance blurred by ``gradient_sigma``,
    divided by :attr:`SalienceAnalysis.edge_scale` and clipped to [0, 1].

    Parameters
    ----------
    canvas : (H, W, 3) float32 ndarray
    analysis : SalienceAnalysis

    Returns
    -------
    (H, W) float32 ndarray
    """
    gx, gy = _gradient_magnitude(luminance(canvas), analysis.gradient_sigma)
    return np.clip(np.sqrt(gx * gx + gy * gy) / np.float32(analysis.edge_scale),
                   0.0, 1.0).astype(np.float32)


def fitness(salience, edges):
    """Eq. 14: ``F = 1 - mean |S - E|²``.

    Parameters
    ----------
    salience, edges : (H, W) float32 ndarray

    Returns
    -------
    float
    """
    d = salience.astype(np.float64) - edges
    return float(1.0 - np.mean(d * d))


def evaluate_genome(analysis, params, genome):
    """Render a genome (unlit) and score it.

    Returns
    -------
    fitness : float
        Eq. 14 against the analysis's salience map.
    edges : (H, W) float32 ndarray
        The painting's edge map (:func:`edge_map`).
    """
    planned = plan_strokes(analysis, params, genome)
    unlit, _ = render_planned(analysis, params, planned)
    edges = edge_map(unlit, analysis)
    return fitness(analysis.salience.salience, edges), edges


def render_genome(analysis, params, genome, *, seed=0, lighting=True, timings=None):
    """The :class:`~painter.painters.result.Painting` of a genome.

    Parameters
    ----------
    analysis : SalienceAnalysis
    params : SalienceParams
    genome : Genome
    seed : int, optional
        Recorded in the painting.
    lighting : bool, optional
    timings : dict, optional
        Stage times to start from.

    Returns
    -------
    Painting
    """
    timings = dict(timings or {})
    t0 = time.perf_counter()
    planned = plan_strokes(analysis, params, genome)
    t1 = time.perf_counter()
    unlit, height = render_planned(analysis, params, planned)
    t2 = time.perf_counter()
    canvas = apply_lighting(unlit, height, azimuth=_AZIMUTH) if lighting else unlit.copy()
    t3 = time.perf_counter()
    timings.update({"strokes": t1 - t0, "render": t2 - t1, "lighting": t3 - t2})
    timings["total"] = sum(v for k, v in timings.items() if k != "total")
    return Painting(canvas=canvas, unlit=unlit, height=height, strokes=planned.strokes,
                    timings=timings, style=params, seed=seed, ordering=None,
                    ground=ground(analysis, params), painter="salience")


def paint_salient(image, params=None, *, seed, model="default", salience=None, lighting=True,
                  progress=None):
    """One pass: the "loose and sketchy" salience-adaptive painting.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    params : SalienceParams or dict, optional
    seed : int or numpy.random.Generator
        Seeds the strokes (the salience measure's own sampling uses seed 0,
        so every painting of an image shares its salience map).
    model : str, path or SalienceModel, optional
    salience : SalienceResult, optional
        A measured salience to reuse.
    lighting : bool, optional
    progress : callable, optional
        ``progress(fraction, stage)``; raising cancels.

    Returns
    -------
    Painting
    """
    from ...rng import check_seed

    params = _check_params(params)
    rng = check_random_state(seed, name="seed")
    report = Progress(progress, 4)
    t0 = time.perf_counter()
    report("salience", 0)
    analysis = analyse(image, params, model=model, salience=salience)
    t1 = time.perf_counter()
    report("strokes")
    genome = random_genome(analysis, params, rng=rng)
    report("render")
    result = render_genome(analysis, params, genome,
                           seed=check_seed(seed) if not isinstance(seed, np.random.Generator)
                           else 0, lighting=lighting, timings={"salience": t1 - t0})
    report("done", 2)
    return result
