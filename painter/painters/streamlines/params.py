"""The streamline painter's parameters (:class:`StreamlineParams`) and presets."""

from __future__ import annotations

from dataclasses import dataclass

from ...parameters import ParameterSet, param
from ..registry import PainterPreset
from .placement import INTEGRATORS

__all__ = ["StreamlineParams", "Preset", "PRESETS", "COLOR_SOURCES"]

#: Names of the ``color_source`` choice, in value order.
COLOR_SOURCES = ("photo", "ink")


@dataclass(frozen=True)
class StreamlineParams(ParameterSet):
    """Parameters of :func:`painter.painters.streamlines.painter.paint_streamlines`."""

    kind = "streamlines parameter"

    # --- lines -------------------------------------------------------------
    d_sep: float = param(8.0, 2.0, 128.0, "lines", "Separation",
                         "d_sep: distance between neighbouring lines, in pixels (new lines "
                         "are seeded this far from the existing ones).", ga=(3.0, 24.0),
                         unit="px", scale="log")
    d_test: float = param(0.5, 0.05, 1.0, "lines", "Test distance",
                          "d_test as a fraction of d_sep: a growing line stops when it "
                          "comes this close to another.", ga=(0.3, 0.9))
    step: float = param(1.0, 0.1, 8.0, "lines", "Integration step",
                        "Length of one integration step, in pixels (at most half of "
                        "d_test is used, so that no line can step over another).",
                        ga=(0.5, 2.0), unit="px", scale="log")
    integrator: int = param(1, 0, 1, "lines", "Integrator",
                            "rk2: the midpoint rule (two field samples per step); rk4: "
                            "classical Runge-Kutta (four).", integer=True,
                            choices=INTEGRATORS, ga=(1, 1))
    min_length: float = param(12.0, 0.0, 1024.0, "lines", "Minimum length",
                              "Lines shorter than this (in pixels) are dropped.",
                              ga=(0.0, 60.0), unit="px")
    max_length: float = param(2000.0, 4.0, 100000.0, "lines", "Maximum length",
                              "Longest line, in pixels.", ga=(40.0, 2000.0), unit="px",
                              scale="log")
    field_blur: float = param(2.0, 0.0, 16.0, "lines", "Field blur",
                              "σ of the blur before the gradients of the edge field, in "
                              "pixels (larger gives smoother, calmer lines).",
                              ga=(1.0, 8.0), unit="px")
    # --- strokes -----------------------------------------------------------
    width: float = param(5.0, 0.5, 64.0, "strokes", "Line width",
                         "Width of a line's brush in pixels.", ga=(1.0, 16.0), unit="px",
                         scale="log")
    taper: float = param(16.0, 0.0, 512.0, "strokes", "Taper",
                         "Length over which a line thins to a point at each end, in "
                         "pixels (at most half the line; 0 = blunt ends).", ga=(0.0, 48.0),
                         unit="px")
    tone: float = param(0.0, 0.0, 1.0, "strokes", "Tone",
                        "How much a line thins where the photo is light (1 = to a "
                        "hairline in white areas, as in hatching).")
    opacity: float = param(1.0, 0.05, 1.0, "strokes", "Opacity",
                           "1 is opaque paint or ink, lower a translucent wash.",
                           ga=(0.4, 1.0))
    bristle: float = param(0.3, 0.0, 1.0, "strokes", "Bristle texture",
                           "Strength of bristle streaks in the brush opacity map.")
    # --- colour ------------------------------------------------------------
    color_source: int = param(0, 0, 1, "colour", "Colour",
                              "photo: each piece of a line takes the photo's colour along "
                              "it; ink: every line has the ink colour.", integer=True,
                              choices=COLOR_SOURCES, ga=(0, 0))
    # The colour source and the ink are the user's choice: the search keeps
    # its base's (a preset's).
    ink_red: float = param(0.08, 0.0, 1.0, "colour", "Ink red", "Red of the ink colour.",
                           ga=(0.08, 0.08))
    ink_green: float = param(0.08, 0.0, 1.0, "colour", "Ink green",
                             "Green of the ink colour.", ga=(0.08, 0.08))
    ink_blue: float = param(0.12, 0.0, 1.0, "colour", "Ink blue", "Blue of the ink colour.",
                            ga=(0.12, 0.12))
    # --- lighting ----------------------------------------------------------
    light_azimuth: float = param(135.0, 0.0, 360.0, "lighting", "Light direction",
                                 "Azimuth of the light in degrees (0 = from the right, "
                                 "90 = from the top); the light stands 45° above the "
                                 "canvas.", ga=(135.0, 135.0), unit="°")
    texture_scale: float = param(1.0, 0.1, 8.0, "lighting", "Texture scale",
                                 "Spacing of the bristle texture (larger is coarser).",
                                 ga=(0.5, 3.0))
    brush_height: float = param(0.3, 0.0, 4.0, "lighting", "Brush height",
                                "Relief of the bristle texture inside strokes (0 = none).",
                                ga=(0.0, 1.5))
    stroke_height: float = param(0.4, 0.0, 4.0, "lighting", "Stroke height",
                                 "Relief of each line's body, which lights its edges "
                                 "(0 = none).", ga=(0.0, 1.5))

    @property
    def test_distance(self):
        """d_test in pixels."""
        return self.d_test * self.d_sep

    @property
    def integration_step(self):
        """The step used, in pixels: ``step``, at most half of d_test."""
        return min(self.step, 0.5 * self.test_distance)


#: A named parameter set of this painter (the registry's own type).
Preset = PainterPreset


_SOURCE = "Jobard and Lefer 1997, in Hertzmann's survey (seed 001)"

PRESETS = {p.name: p for p in [
    Preset("brushed", "Brushed", "Tapered brush lines in the photo's colours, close "
           "enough to cover the canvas, flowing along the edges.", _SOURCE,
           StreamlineParams()),
    Preset("pen-and-ink", "Pen and ink", "Dark ink lines on white paper whose width "
           "follows the photo's tone, as in streamline hatching.", _SOURCE,
           StreamlineParams(d_sep=5.0, d_test=0.6, width=2.4, taper=10.0, tone=0.9,
                            color_source=1, bristle=0.0, brush_height=0.0,
                            stroke_height=0.0, min_length=8.0)),
    Preset("fine-flow", "Fine flow", "Dense thin lines in the photo's colours: the "
           "field's flow at a glance.", _SOURCE,
           StreamlineParams(d_sep=4.0, d_test=0.5, width=2.4, taper=8.0, bristle=0.1,
                            brush_height=0.2, stroke_height=0.3, min_length=6.0)),
    Preset("sparse", "Sparse strokes", "Few, wide, widely spaced strokes with a strong "
           "taper and visible bristles.", _SOURCE,
           StreamlineParams(d_sep=16.0, d_test=0.7, width=10.0, taper=40.0, bristle=0.6,
                            field_blur=4.0, brush_height=1.0, min_length=24.0)),
]}
