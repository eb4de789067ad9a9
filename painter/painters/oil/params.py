"""The oil painter's parameters (:class:`OilParams`) and presets.

Defaults are the paper's (seed 004): abstraction ``k = 10``, stroke densities
0.5 (background) and 0.7 (edges), about 150 rectangles in the partition
(120-200 recommended; 10 x 15 for a 400 x 600 photo), Canny edges thickened
to three pixels, at most four colours mixed in a pixel, edge strokes of
aspect 5 : 1.  The edge detector's smoothing and threshold, the shading
strength and the hole-filling blur are ours (the paper names no values).
"""

from __future__ import annotations

from dataclasses import dataclass

from ...parameters import ParameterSet, param

__all__ = ["OilParams", "OilPreset", "PRESETS"]


@dataclass(frozen=True)
class OilParams(ParameterSet):
    """Parameters of the oil-style painter (seed 004).

    Raises
    ------
    StyleError
        (a ValueError) naming the field, for a value of the wrong type or
        outside its range (e.g. ``k <= 0``).
    """

    kind = "oil parameter"

    k: float = param(10.0, 1.0, 50.0, "abstraction", "Abstraction k",
                     "One stroke per k edge pixels, strokes k times a percent of the "
                     "image long; 10 as in the paper, 10-20 for more abstraction.",
                     ga=(8.0, 22.0))
    background_density: float = param(0.5, 0.05, 1.0, "strokes", "Background density",
                                      "Paint on the brush of a background stroke: "
                                      "random dots per pixel of its mask.",
                                      ga=(0.2, 0.9))
    edge_density: float = param(0.7, 0.05, 1.0, "strokes", "Edge density",
                                "Paint on the brush of an edge stroke.", ga=(0.3, 1.0))
    edge_aspect: float = param(5.0, 1.0, 12.0, "strokes", "Edge stroke aspect",
                               "Length to width of the thin edge strokes (5 : 1).",
                               ga=(3.0, 8.0))
    max_colours: int = param(4, 1, 8, "colour", "Colours per pixel",
                             "At most this many overlapping stroke colours are "
                             "averaged in a pixel.", integer=True, ga=(2, 6))
    shading: float = param(0.6, 0.0, 2.0, "strokes", "Thickness shading",
                           "Relief of the paint: light from the upper left on each "
                           "stroke's dot density.", ga=(0.0, 1.2))
    cells: int = param(150, 1, 10000, "analysis", "Partition",
                       "Number of rectangles the complexity map divides the image "
                       "into (120-200 recommended; 150 gives 10 x 15 on 400 x 600).",
                       integer=True, ga=(120, 200))
    edge_thickness: int = param(3, 1, 9, "analysis", "Edge thickness",
                                "Canny edges are thickened to this many pixels.",
                                integer=True, unit="px", ga=(2, 5))
    edge_sigma: float = param(1.0, 0.0, 5.0, "analysis", "Edge smoothing",
                              "Gaussian blur before Canny edge detection.", unit="px",
                              ga=(0.5, 2.5))
    edge_threshold: float = param(0.12, 0.01, 1.0, "analysis", "Edge threshold",
                                  "Canny's high threshold as a luminance step (the low "
                                  "one is 0.4 of it).", ga=(0.05, 0.3), scale="log")
    fill_blur: float = param(1.0, 0.0, 5.0, "colour", "Hole-filling blur",
                             "Blur of the photo that fills unpainted pixels, in percent "
                             "of the long side at k = 20 (in proportion to k - 10; none "
                             "at k <= 10).", ga=(0.0, 2.0))


@dataclass(frozen=True)
class OilPreset:
    """A named parameter set of the oil painter."""

    name: str
    label: str
    description: str
    source: str
    params: OilParams


PRESETS = {p.name: p for p in (
    OilPreset("oil", "Oil (k = 10)",
              "The paper's default: one stroke per ten edge pixels, large background "
              "strokes in flat areas and thin strokes along the edges.",
              "seed 004 §3-5", OilParams()),
    OilPreset("oil-abstract", "Abstract oil (k = 18)",
              "A more abstract painting: fewer, longer strokes over a blurred photo.",
              "seed 004 §3, §6 (k = 15, 20)", OilParams(k=18.0)),
    OilPreset("oil-dry-brush", "Dry brush",
              "Little paint on the brush: speckled, translucent-looking strokes.",
              "ours, after seed 004 §5.1", OilParams(background_density=0.25,
                                                    edge_density=0.4, shading=0.9)),
)}
