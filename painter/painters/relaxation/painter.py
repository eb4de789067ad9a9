"""The relaxation painter's parameters and its run: :func:`paint_relaxed`.

::

    start      a layered painting of the photo (one of its spline presets)
    relax      ``iterations`` proposals (or until ``time_limit`` seconds):
               each changes one stroke and is kept if the energy falls
    lighting   the lighting post-process on the relaxed height map

The energy trace (seconds, proposals tried, energy after every kept change)
is the painting's ``energy`` attribute; ``timings`` also carries
``energy_start`` and ``energy_end`` (the end recomputed from a full render of
the final strokes) and ``proposals`` / ``accepted`` counts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numba

from ...fields.gradients import blur
from ...fields.tensor import edge_field
from ...imageio import check_image
from ...parameters import ParameterSet, param
from ...render.lighting import apply_lighting
from ...rng import check_random_state, check_seed
from ...style.presets import PRESETS
from ..layered.painter import paint as paint_layered
from ..result import Painting, Progress
from .energy import EnergyWeights, check_weights, default_weights
from .relax import Relaxation

__all__ = ["RelaxationParams", "paint_relaxed", "START_PRESETS"]

#: Layered presets a relaxation may start from (the spline-rendered ones: a
#: change to one stroke is re-rendered on its own pixels).
START_PRESETS = ("impressionist", "expressionist", "colorist-wash", "pointillist",
                 "van-gogh", "kagaya-impressionism", "kagaya-colorist-wash")


@dataclass(frozen=True)
class RelaxationParams(ParameterSet):
    """Parameters of the relaxation painter (ω1..ω4 are eqs 1-4's weights)."""

    kind = "relaxation parameter"

    start: int = param(0, 0, len(START_PRESETS) - 1, "start", "Start from",
                       "The layered preset whose painting the relaxation starts from.",
                       integer=True, choices=START_PRESETS)
    iterations: int = param(1000, 0, 1_000_000, "search", "Proposals",
                            "Changes tried (one stroke each); the same number gives "
                            "the same painting.", integer=True, ga=(1000, 1000),
                            scale="linear")
    time_limit: float = param(0.0, 0.0, 3600.0, "search", "Time limit",
                              "Stop after this many seconds even if proposals remain "
                              "(0 = no limit). A limit makes the result depend on the "
                              "machine's speed.", ga=(0.0, 0.0), unit="s")
    move_size: float = param(0.5, 0.05, 4.0, "search", "Move size",
                             "How far a proposal moves a stroke's control points, in "
                             "brush radii (standard deviation).", ga=(0.2, 1.5))
    appearance_weight: float = param(1.0, 0.0, 10.0, "energy", "Likeness weight",
                                     "ω1: weight of the colour distance to the photo "
                                     "(0-255 scale, per pixel, times w_app).",
                                     ga=(0.5, 2.0))
    flat_weight: float = param(0.2, 0.0, 1.0, "energy", "Detail away from edges",
                               "w_app far from edges (1 at strong edges): lower lets "
                               "flat areas be painted more loosely.", ga=(0.05, 0.8))
    area_weight: float = param(0.5, 0.0, 100.0, "energy", "Paint weight",
                               "ω2: cost of each pixel of paint laid (stroke areas "
                               "summed, overlaps counted again).", ga=(0.0, 3.0))
    stroke_weight: float = param(300.0, 0.0, 100000.0, "energy", "Stroke weight",
                                 "ω3: cost of each stroke.", ga=(0.0, 2000.0),
                                 scale="linear")
    coverage_weight: float = param(500.0, 0.0, 100000.0, "energy", "Bare canvas weight",
                                   "ω4: cost of each pixel left without paint.",
                                   ga=(100.0, 2000.0))

    @property
    def start_preset(self):
        """The :class:`~painter.style.presets.Preset` the relaxation starts from."""
        return PRESETS[START_PRESETS[self.start]]

    @property
    def energy_weights(self):
        return EnergyWeights(self.appearance_weight, self.area_weight, self.stroke_weight,
                             self.coverage_weight)


def paint_relaxed(image, params, *, seed, progress=None, ordering="random", lighting=True,
                  weights=None):
    """Paint ``image`` by relaxation.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1].  Not modified.
    params : RelaxationParams
    seed : int
        The same seed, parameters and image give the same bytes (without a
        ``time_limit``).
    progress : callable, optional
        ``progress(fraction, stage)``; the stage names the current energy.
        Raising from it cancels.
    ordering : str, optional
        Stroke order of the starting painting's layers.
    lighting : bool, optional
        Apply the lighting post-process of the start preset.
    weights : (H, W) array_like of float in [0, 1], optional
        w_app: how much likeness each pixel asks for (e.g. painted by hand to
        attenuate detail).  Default :func:`.energy.default_weights` (edges).

    Returns
    -------
    Painting
        With ``energy``: a list of ``(seconds, proposals, energy)``, the first
        entry the start, then one per kept change (never rising).
    """
    t_start = time.perf_counter()
    image = check_image(image)
    seed = check_seed(seed)
    if not isinstance(params, RelaxationParams):
        params = RelaxationParams.from_dict(dict(params))
    h, w = image.shape[:2]
    w_app = (default_weights(image, flat=params.flat_weight) if weights is None
             else check_weights(weights, (h, w)))
    total = max(1, params.iterations)
    report = Progress(progress, 100)
    report("start painting", 0)
    rng_start, rng_relax = check_random_state(seed).spawn(2)
    style = params.start_preset.style

    def start_progress(fraction, stage):
        report(f"start: {stage}", int(10 * fraction) - report.done)

    start = paint_layered(image, style, seed=int(rng_start.integers(2**31)), ordering=ordering,
                          lighting=False, progress=start_progress)
    t_relax = time.perf_counter()
    timings = {"start": t_relax - t_start}
    tensor = edge_field(image, sigma=2.0).tensor
    # Added strokes take the two finest brushes, each with its layer's reference.
    radii = sorted(set(float(r) for r in style.brush_radii))
    references = {r: blur(image, style.blur_factor * r) for r in radii[:2]}
    relax = Relaxation(
        start.strokes, image, w_app, params.energy_weights,
        render=dict(bristle=style.bristle, texture_scale=style.texture_scale,
                    brush_height=style.brush_height, stroke_height=style.stroke_height),
        tensor=tensor, references=references,
        lengths=(min(style.min_length, style.max_length), style.max_length),
        move_size=params.move_size)
    trace = [(0.0, 0, relax.energy)]
    report(f"relaxing: energy {relax.energy:.6g}", 10 - report.done)
    if params.iterations > 0 and relax.prune():
        trace.append((time.perf_counter() - t_relax, 1, relax.energy))
    # A proposal renders a small crop: one thread does it in a millisecond,
    # where waking a pool costs more than the work (the setting is per thread).
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        tried = _relax(relax, params, rng_relax, trace, report, t_relax, total,
                       tried=min(1, params.iterations))
    finally:
        numba.set_num_threads(threads)
    timings["relax"] = time.perf_counter() - t_relax
    strokes = relax.strokes()
    # The painting is a full render of the final strokes (the crops agree
    # with it to float rounding); its energy is recomputed from it.
    final = Relaxation(strokes, image, w_app, params.energy_weights, render=relax.render,
                       tensor=tensor, references=references, lengths=relax.lengths,
                       move_size=params.move_size)
    unlit, height = final.canvas, final.height
    t0 = time.perf_counter()
    if lighting and style.lighting_enabled:
        canvas = apply_lighting(unlit, height, azimuth=style.light_azimuth)
    else:
        canvas = unlit.copy()
    timings["lighting"] = time.perf_counter() - t0
    report("lighting", 100 - report.done)
    timings.update(energy_start=trace[0][2], energy_end=final.energy,
                   proposals=float(tried), accepted=float(len(trace) - 1),
                   total=time.perf_counter() - t_start)
    painting = Painting(canvas=canvas, unlit=unlit, height=height, strokes=strokes,
                        timings=timings, style=params, seed=seed, ordering=start.ordering)
    painting.energy = trace
    painting.weights = w_app
    return painting


def _relax(relax, params, rng, trace, report, t_relax, total, *, tried):
    """Propose until the iterations or the time run out; returns proposals tried."""
    last_report = time.perf_counter()
    while tried < params.iterations:
        for _, kept, energy in relax.propose(rng, budget=params.iterations - tried):
            tried += 1
            if kept:
                trace.append((time.perf_counter() - t_relax, tried, energy))
        now = time.perf_counter()
        limit_hit = params.time_limit > 0 and now - t_relax >= params.time_limit
        if now - last_report > 0.2 or limit_hit or tried == params.iterations:
            fraction = tried / total
            if params.time_limit > 0:
                fraction = max(fraction, (now - t_relax) / params.time_limit)
            report(f"relaxing: energy {relax.energy:.6g}",
                   10 + int(88 * min(1.0, fraction)) - report.done)
            last_report = now
        if limit_hit:
            break
    return tried
