"""Decorative tile mosaics (Hausner 2001, in Hertzmann's survey, seed 001).

Registered as ``mosaic``: its parameters are the fields of :class:`MosaicParams`.
"""

from ..registry import PainterPreset, PainterSpec
from .features import feature_map, orientation_field
from .painter import MIN_TILE, REFERENCE_SIZE, MosaicParams, MosaicPlan, mosaic, plan_mosaic
from .tiles import initial_centres, relax_tiles, tile_polygons

__all__ = ["MosaicParams", "MosaicPlan", "mosaic", "plan_mosaic", "feature_map",
           "orientation_field", "initial_centres", "relax_tiles", "tile_polygons",
           "REFERENCE_SIZE", "PRESETS", "PAINTER"]

_HAUSNER = "Hausner 2001, in Hertzmann's survey (seed 001)"

PRESETS = {p.name: p for p in [
    PainterPreset("opus-vermiculatum", "Opus vermiculatum", "Tiles in rows that follow "
                  "the photo's main contours, on light grout.", _HAUSNER, MosaicParams()),
    PainterPreset("fine-tesserae", "Fine tesserae", "Small tiles and thin dark grout that "
                  "follow many edges and the borders of colour regions.", _HAUSNER,
                  MosaicParams(tile_size=6.0, grout_width=1.0, grout_red=0.25,
                               grout_green=0.24, grout_blue=0.22, edges=0.7, edge_blur=1.5,
                               region_borders="on", iterations=15)),
    PainterPreset("bold-tiles", "Bold tiles", "Large tiles, wide white grout, only the "
                  "strongest edges.", _HAUSNER,
                  MosaicParams(tile_size=18.0, grout_width=3.0, grout_red=0.95,
                               grout_green=0.95, grout_blue=0.93, edges=0.3, edge_blur=3.0,
                               iterations=10)),
]}


def _run(image, params, *, seed, progress=None):
    return mosaic(image, params, seed=seed, progress=progress)


def _estimate(params, shape):
    """One tile per point of the starting grid of pitch ``tile + grout``
    (``initial_centres``); relaxing and cutting only drop tiles."""
    h, w = shape
    s = max(h, w) / REFERENCE_SIZE
    pitch = max(params.tile_size * s, MIN_TILE) + params.grout_width * s
    return max(1, round(w / pitch)) * max(1, round(h / pitch))


PAINTER = PainterSpec(
    name="mosaic", label="Tile mosaic",
    description="Square tiles laid in rows along the photo's edges by centroidal Voronoi "
                "relaxation, never across an edge, each the mean colour under it, with "
                "grout between them.",
    source="Hausner 2001, in Hertzmann's survey (seed 001)",
    params=MosaicParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    default_preset="opus-vermiculatum",
    rank=40, replayable=False)
