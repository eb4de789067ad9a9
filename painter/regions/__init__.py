"""Regions: label maps drawn or uploaded (:mod:`.maps`), automatic
segmentation (:mod:`.segmentation`), per-pixel maps painted by hand
(:mod:`.painted`: a detail weight image, a stipple density) and feathered
region borders (:mod:`.feather`)."""

from .maps import (
    MAX_REGIONS,
    SHAPE_TYPES,
    Region,
    RegionError,
    RegionMap,
    label_boundaries,
    region_palette,
    resize_labels,
)
from .painted import PaintedMapError, check_painted_strokes, paint_weight_map
from .segmentation import (
    METHODS,
    felzenszwalb,
    felzenszwalb_parameters,
    mean_shift,
    mean_shift_parameters,
    segment,
    slic,
    slic_parameters,
)

__all__ = ['paint_weight_map', 'check_painted_strokes', 'PaintedMapError', 'Region', 'RegionMap', 'RegionError', 'region_palette', 'label_boundaries', 'resize_labels', 'MAX_REGIONS', 'SHAPE_TYPES', 'segment', 'mean_shift', 'slic', 'felzenszwalb', 'METHODS', 'mean_shift_parameters', 'slic_parameters', 'felzenszwalb_parameters']
