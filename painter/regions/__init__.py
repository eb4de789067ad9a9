"""Regions: label maps drawn or uploaded (:mod:`.maps`) and automatic
segmentation (:mod:`.segmentation`)."""

from .maps import (
    MAX_REGIONS,
    SHAPE_TYPES,
    Region,
    RegionError,
    RegionMap,
    region_palette,
    resize_labels,
)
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

__all__ = ['Region', 'RegionMap', 'RegionError', 'region_palette', 'resize_labels', 'MAX_REGIONS', 'SHAPE_TYPES', 'segment', 'mean_shift', 'slic', 'felzenszwalb', 'METHODS', 'mean_shift_parameters', 'slic_parameters', 'felzenszwalb_parameters']
