"""The Litwinowicz painter's parameters (:class:`LitwinowiczParams`) and presets.

Litwinowicz (1997), as Hertzmann's survey (seed 001, "Single-layer
painterly rendering") describes it: short strokes of one brush on a jittered
grid, each oriented by the orientation field and coloured from the photo,
with random perturbations of colour, intensity and angle, clipped at edges
and drawn in random order.  His paper's defaults: radius 1.5-2 px, length
4-10 px, perturbations of ±15 (of 255) per RGB channel, intensity ×[0.85,
1.15] and angle ±15°.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...parameters import ParameterSet, param
from ..registry import PainterPreset

__all__ = ["LitwinowiczParams", "Preset", "PRESETS", "DIRECTION_SOURCES"]

#: Names of the ``direction_source`` choice, in value order.
DIRECTION_SOURCES = ("gradient", "edge field")


@dataclass(frozen=True)
class LitwinowiczParams(ParameterSet):
    """Parameters of :func:`painter.painters.litwinowicz.painter.paint_litwinowicz`."""

    kind = "litwinowicz parameter"

    # --- strokes -----------------------------------------------------------
    brush_radius: float = param(2.0, 0.5, 16.0, "strokes", "Brush radius",
                                "Radius of every stroke's brush in pixels.",
                                ga=(1.0, 6.0), unit="px", scale="log")
    stroke_length: float = param(10.0, 0.0, 128.0, "strokes", "Stroke length",
                                 "Length of a stroke's centre line before clipping, in "
                                 "pixels (half on each side of its centre; 0 = dabs).",
                                 ga=(3.0, 30.0), unit="px")
    length_jitter: float = param(0.3, 0.0, 1.0, "strokes", "Length jitter",
                                 "Each stroke's length varies by up to ± this fraction.",
                                 ga=(0.0, 0.6))
    spacing: float = param(3.0, 1.0, 64.0, "strokes", "Grid spacing",
                           "Distance between stroke centres on the grid, in pixels.",
                           ga=(1.5, 8.0), unit="px", scale="log")
    jitter_position: float = param(1.0, 0.0, 2.0, "strokes", "Position jitter",
                                   "Random offset of each centre, up to ± half this "
                                   "fraction of the grid spacing.", ga=(0.0, 1.5))
    opacity: float = param(1.0, 0.05, 1.0, "strokes", "Opacity",
                           "1 is opaque paint, lower a translucent wash.", ga=(0.4, 1.0))
    bristle: float = param(0.4, 0.0, 1.0, "strokes", "Bristle texture",
                           "Strength of bristle streaks in the brush opacity map.")
    # --- orientation -------------------------------------------------------
    direction_source: int = param(0, 0, 1, "orientation", "Stroke directions",
                                  "0 = normal of the local image gradient (Litwinowicz), "
                                  "with the base angle where the image is flat; 1 = the "
                                  "tensor edge field, whose strong edges are propagated "
                                  "into flat areas (the smooth fill-in Litwinowicz made by "
                                  "interpolation).", integer=True, choices=DIRECTION_SOURCES)
    base_angle: float = param(45.0, 0.0, 180.0, "orientation", "Base angle",
                              "Direction of strokes where the field gives none, in "
                              "degrees counter-clockwise from the x axis.", unit="°")
    angle_jitter: float = param(15.0, 0.0, 90.0, "orientation", "Angle jitter",
                                "Each stroke turns by a random angle of up to ± this.",
                                ga=(0.0, 40.0), unit="°")
    field_blur: float = param(1.5, 0.0, 16.0, "orientation", "Field blur",
                              "σ of the Gaussian blur before the gradients that orient "
                              "the strokes, in pixels.", ga=(0.5, 6.0), unit="px")
    # --- edges -------------------------------------------------------------
    clip_edges: int = param(1, 0, 1, "edges", "Clip at edges",
                            "Strokes grow from their centre in both directions and stop "
                            "at an edge they would cross: where the Sobel magnitude, "
                            "above the edge threshold, starts to fall.", integer=True,
                            choices=("off", "on"))
    edge_threshold: float = param(0.04, 0.001, 1.0, "edges", "Edge threshold",
                                  "Sobel magnitude (intensity per pixel of the blurred "
                                  "photo) from which a ridge counts as an edge.",
                                  ga=(0.01, 0.15), scale="log")
    edge_blur: float = param(1.0, 0.5, 8.0, "edges", "Edge blur",
                             "σ of the Gaussian blur before the Sobel edges, in pixels.",
                             ga=(0.5, 3.0), unit="px")
    # --- colour ------------------------------------------------------------
    jitter_rgb: float = param(15 / 255, 0.0, 0.5, "colour", "RGB jitter",
                              "Each channel of a stroke's colour moves by up to ± this.",
                              ga=(0.0, 0.2))
    jitter_intensity: float = param(0.15, 0.0, 0.5, "colour", "Intensity jitter",
                                    "A stroke's colour is scaled by a random factor in "
                                    "[1 - j, 1 + j].", ga=(0.0, 0.3))
    # --- lighting ----------------------------------------------------------
    light_azimuth: float = param(135.0, 0.0, 360.0, "lighting", "Light direction",
                                 "Azimuth of the light in degrees (0 = from the right, "
                                 "90 = from the top); the light stands 45° above the "
                                 "canvas.", ga=(135.0, 135.0), unit="°")
    texture_scale: float = param(1.0, 0.1, 8.0, "lighting", "Texture scale",
                                 "Spacing of the bristle texture (larger is coarser).",
                                 ga=(0.5, 3.0))
    brush_height: float = param(0.5, 0.0, 4.0, "lighting", "Brush height",
                                "Relief of the bristle texture inside strokes (0 = none).",
                                ga=(0.0, 1.5))
    stroke_height: float = param(0.5, 0.0, 4.0, "lighting", "Stroke height",
                                 "Relief of each stroke's body, which lights its edges "
                                 "(0 = none).", ga=(0.0, 1.5))


#: A named parameter set of this painter (the registry's own type).
Preset = PainterPreset


_PAPER = "Litwinowicz 1997; Hertzmann's survey (seed 001)"

PRESETS = {p.name: p for p in [
    Preset("classic", "Classic", "The paper's look: radius-2 strokes about 10 px long on a "
           "3 px grid, perturbed by ±15/255 per channel, ×[0.85, 1.15] in intensity and "
           "±15° in angle, clipped at edges.", _PAPER, LitwinowiczParams()),
    Preset("fine", "Fine", "Thin short strokes on a dense grid: detail close to the photo.",
           _PAPER, LitwinowiczParams(brush_radius=1.25, stroke_length=6.0, spacing=2.0,
                                     angle_jitter=10.0, bristle=0.2)),
    Preset("broad", "Broad", "Long, wide strokes with strong perturbations, a sketchy "
           "impressionist surface.", _PAPER,
           LitwinowiczParams(brush_radius=4.0, stroke_length=24.0, spacing=6.0,
                             angle_jitter=25.0, jitter_rgb=0.1, jitter_intensity=0.2,
                             edge_blur=2.0, field_blur=3.0, brush_height=1.0)),
    Preset("flowing", "Flowing", "Strokes follow the smooth tensor edge field, so flat "
           "areas take the direction of the nearby edges.", _PAPER,
           LitwinowiczParams(direction_source=1, stroke_length=14.0, angle_jitter=8.0,
                             field_blur=2.0)),
]}
