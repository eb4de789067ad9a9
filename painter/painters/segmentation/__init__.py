"""The fast segmentation-based painter of seed 000 §3.1 (p1..p8).

Registered as ``segmentation``: its parameters are the fields of
:class:`SegmentationParams`.
"""

import math
import time

import numpy as np

from ..registry import PainterSpec
from ..result import Progress
from .painter import (
    COLOR_BREAK,
    LARGE_REGION_FRACTION,
    MAX_RINGS,
    PARAMETER_NAMES,
    SUBDIVISIONS,
    SegmentationParams,
    SegmentedImage,
    SegmentedPlan,
    mood_offsets,
    mood_transform,
    paint_candidates,
    paint_segmented,
    plan_segmented,
    prepare,
)

__all__ = ['COLOR_BREAK', 'LARGE_REGION_FRACTION', 'MAX_RINGS', 'PARAMETER_NAMES', 'SUBDIVISIONS', 'SegmentationParams', 'SegmentedImage', 'SegmentedPlan', 'mood_offsets', 'mood_transform', 'paint_candidates', 'paint_segmented', 'plan_segmented', 'prepare', 'PAINTER']


def _run(image, params, *, seed, progress=None, ordering="random", lighting=True):
    """Segment ``image`` at its own size, then paint it with ``params``."""
    t0 = time.perf_counter()
    report = Progress(progress, 10)
    report("segmentation", 0)
    prepared = prepare(image, max_size=max(8, max(np.shape(image)[:2])))
    segmented = time.perf_counter() - t0
    report("segmentation", 3)

    def rest(fraction, stage):
        report(stage, 3 + round(7 * fraction) - report.done)

    result = paint_segmented(prepared, params, seed=seed, ordering=ordering,
                             lighting=lighting, progress=rest)
    result.timings = {"segmentation": segmented, **result.timings,
                      "total": time.perf_counter() - t0}
    return result


def _estimate(params, shape):
    """Every stroke holds a control point.  Regions have at least 4 pixels, brush
    radii are at least ``r = max(1, 1.5 s)`` inside and ``r_b = max(1, 1.25 s)`` on
    the boundary (``s`` = long side / 384): interior points lie ``1.5 r`` apart
    in rows ``1.5 r`` apart (a row re-entering a region starts a stroke: one per
    4 pixels at most); each of the ``1 + round(8 p3)`` boundary levels walks
    contours (one per 4 pixels at most) of at most twice the pixels, with a
    point every ``1.5 r_b``."""
    h, w = shape
    s = max(h, w) / 384.0
    r, r_b = max(1.0, 1.5 * s), max(1.0, 1.25 * s)
    levels = 1 + int(round(8 * params.turbulence))
    per_pixel = 1.0 / (1.5 * r) ** 2 + 0.25 + levels * (0.25 + 2.0 / (1.5 * r_b))
    return int(math.ceil(h * w * per_pixel)) + levels


PAINTER = PainterSpec(
    name="segmentation", label="Segmentation strokes",
    description="The photo is cut into regions of even colour by mean shift; each "
                "region is filled with straight interior strokes along its main axis "
                "and outlined by boundary strokes, with colour moods, jitter, "
                "jaggedness and undulation (eight parameters p1..p8).",
    source="Collomosse, seed 000 §3.1",
    params=SegmentationParams, run=_run, estimate_strokes=_estimate,
    options=frozenset({"ordering", "lighting"}), rank=10)
