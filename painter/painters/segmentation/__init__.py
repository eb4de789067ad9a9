"""The fast segmentation-based painter of seed 000 §3.1 (p1..p8).

Registered as ``segmentation``: its parameters are the fields of
:class:`SegmentationParams`.
"""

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


PAINTER = PainterSpec(
    name="segmentation", label="Segmentation strokes",
    description="The photo is cut into regions of even colour by mean shift; each "
                "region is filled with straight interior strokes along its main axis "
                "and outlined by boundary strokes, with colour moods, jitter, "
                "jaggedness and undulation (eight parameters p1..p8).",
    source="Collomosse, seed 000 §3.1",
    params=SegmentationParams, run=_run,
    options=frozenset({"ordering", "lighting"}), rank=10)
