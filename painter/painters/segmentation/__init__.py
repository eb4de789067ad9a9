"""The fast segmentation-based painter of seed 000 §3.1 (p1..p8)."""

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

__all__ = ['COLOR_BREAK', 'LARGE_REGION_FRACTION', 'MAX_RINGS', 'PARAMETER_NAMES', 'SUBDIVISIONS', 'SegmentationParams', 'SegmentedImage', 'SegmentedPlan', 'mood_offsets', 'mood_transform', 'paint_candidates', 'paint_segmented', 'plan_segmented', 'prepare']
