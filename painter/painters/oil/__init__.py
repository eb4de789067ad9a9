"""The oil-style painter of seed 004 ("Synthesis of Oil-Style Paintings").

Registered as ``oil``: a complexity map of thickened Canny edges decides
where strokes go (one per ``k`` edge pixels, more where edges are dense) and
how large they are (large in flat areas); an orientation map from 56
directional templates turns them; each stroke is a random mask of dots with
bristle grooves and shading, in the photo's colour at its point, at most
four colours mixed per pixel; thin edge strokes go over the background and
what stays unpainted takes the photo's colour.  Its parameters are the
fields of :class:`OilParams`; presets ``oil`` (the paper's ``k = 10``),
``oil-abstract`` (``k = 18``) and ``oil-dry-brush``.
"""

from ..registry import PainterSpec
from .maps import Partition, complexity_map, edge_map, partition, point_map
from .orientation import directional_templates, edge_orientations, orientation_map
from .painter import (
    BACKGROUND,
    EDGE,
    OilMaps,
    OilStrokes,
    analyse,
    fill_colours,
    paint_oil,
    plan_strokes,
)
from .params import PRESETS, OilParams, OilPreset
from .stamping import compose, stamp_strokes

__all__ = ["BACKGROUND", "EDGE", "OilMaps", "OilParams", "OilPreset", "OilStrokes",
           "PRESETS", "Partition", "analyse", "complexity_map", "compose",
           "directional_templates", "edge_map", "edge_orientations", "fill_colours",
           "orientation_map", "paint_oil", "partition", "plan_strokes", "point_map",
           "stamp_strokes", "PAINTER"]


def _run(image, params, *, seed, progress=None):
    return paint_oil(image, params, seed=seed, progress=progress)


def _fits(params, shape):
    """The partition must not have more rectangles than the image has pixels."""
    partition(shape, params.cells)


def _estimate(params, shape):
    """One stroke per point of the point map: ``round(|B| / k)`` with ``|B|`` the
    edge pixels, at most all of them."""
    h, w = shape
    return int(round(h * w / float(params.k)))


PAINTER = PainterSpec(
    name="oil", label="Oil paint",
    description="Randomly generated oil-paint strokes: large ones in flat areas and "
                "thin ones along the edges, placed by an edge-complexity map, turned "
                "by template-matched edge orientations, with bristle grooves, "
                "shading and at most four colours mixed per pixel; k sets the "
                "abstraction.",
    source="Synthesis of Oil-Style Paintings, seed 004",
    params=OilParams, run=_run, estimate_strokes=_estimate, presets=PRESETS,
    default_preset="oil", rank=20,
    fits=_fits, replayable=False)
