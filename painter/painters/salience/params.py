"""Parameters and presets of the salience-adaptive painter."""

from __future__ import annotations

from dataclasses import dataclass

from ...parameters import ParameterSet, param

__all__ = ["SalienceParams", "SaliencePreset", "PRESETS", "REFERENCE_SIZE"]

#: Lengths are in pixels of a canvas whose longest side is this; they scale with it.
REFERENCE_SIZE = 512


@dataclass(frozen=True)
class SalienceParams(ParameterSet):
    """The salience-adaptive painter's parameters (seed 000 §2.2.2).

    Lengths (hops, radii) are pixels at :data:`REFERENCE_SIZE` px on the
    longest side and scale with the canvas.
    """

    kind = "salience painter parameter"

    strokes: int = param(1800, 50, 20000, "strokes", "Strokes",
                         "Number of strokes on a 512 x 512 canvas (scaled by area).",
                         ga=(600, 4000), integer=True, scale="log")
    seed_bias: float = param(0.7, 0.0, 1.0, "strokes", "Salience bias of seeds",
                             "0 scatters seeds uniformly; 1 in proportion to salience.")
    min_radius: float = param(1.5, 0.5, 20.0, "brush", "Thinnest brush",
                              "Radius of the strokes of the most salient features.",
                              ga=(1.0, 4.0), unit="px")
    max_radius: float = param(9.0, 1.0, 40.0, "brush", "Thickest brush",
                              "Radius of the strokes of non-salient regions.",
                              ga=(4.0, 16.0), unit="px")
    min_hop: float = param(1.5, 0.5, 20.0, "strokes", "Shortest hop",
                           "Mean hop length of strokes seeded on the most salient pixels.",
                           ga=(1.0, 4.0), unit="px")
    max_hop: float = param(7.0, 1.0, 40.0, "strokes", "Longest hop",
                           "Mean hop length of strokes seeded on non-salient pixels.",
                           ga=(3.0, 12.0), unit="px")
    max_hops: int = param(6, 0, 40, "strokes", "Hops per end",
                          "Most hops each end of a stroke grows.", ga=(2, 12), integer=True)
    direction_noise: float = param(3.0, 0.0, 45.0, "strokes", "Direction noise",
                                   "σ of the Gaussian noise added to each hop's direction "
                                   "(2-5° for photos).", ga=(1.0, 10.0), unit="°")
    max_turn: float = param(35.0, 1.0, 180.0, "strokes", "Largest turn",
                            "A stroke end stops when its next hop turns by more than this.",
                            ga=(15.0, 90.0), unit="°")
    colour_threshold: float = param(0.18, 0.01, 1.0, "strokes", "Colour stop",
                                    "A stroke end stops at a pixel this far (RGB) from the "
                                    "mean colour of the pixels it visited.", ga=(0.08, 0.4))
    gradient_sigma: float = param(1.5, 0.5, 8.0, "analysis", "Gradient scale",
                                  "σ of the Gaussian derivatives that give stroke directions "
                                  "and the edge maps of the fitness.", ga=(1.0, 3.0), unit="px")
    style_strength: float = param(1.0, 0.0, 1.0, "style", "Edge and ridge styles",
                                  "How much the class probabilities blend the flat stroke "
                                  "style toward the edge and ridge styles.")
    opacity: float = param(1.0, 0.1, 1.0, "style", "Opacity", "Paint opacity of the strokes.",
                           ga=(0.6, 1.0))
    jnd: float = param(0.02, 0.001, 0.5, "analysis", "Just noticeable difference",
                       "τ: the colour change per pixel (RGB) that is just visible.",
                       ga=(0.01, 0.05))
    jnd_spread: float = param(0.01, 0.001, 0.5, "analysis", "JND spread",
                              "σ: the standard deviation of the just noticeable difference.",
                              ga=(0.005, 0.03))


@dataclass(frozen=True)
class SaliencePreset:
    """A named parameter set of the salience painter."""

    name: str
    label: str
    description: str
    source: str
    params: SalienceParams

    def to_dict(self):
        return {"name": self.name, "label": self.label, "description": self.description,
                "source": self.source, "params": self.params.to_dict()}


_SOURCE = "Collomosse and Hall, seed 000 §2.2"

PRESETS = {p.name: p for p in [
    SaliencePreset("sketchy", "Loose and sketchy",
                   "One pass of the defaults: long thick strokes in plain regions, short "
                   "thin ones on salient edges (Fig. 4, right).", _SOURCE, SalienceParams()),
    SaliencePreset("detailed", "Detailed",
                   "More, thinner strokes that follow salient detail closely.", _SOURCE,
                   SalienceParams(strokes=3500, min_radius=1.0, max_radius=6.0, max_hop=5.0,
                                  direction_noise=2.0, seed_bias=0.8)),
    SaliencePreset("bold", "Bold",
                   "Few broad strokes with noisy directions; only the most salient "
                   "features keep detail.", _SOURCE,
                   SalienceParams(strokes=900, min_radius=2.0, max_radius=14.0, max_hop=10.0,
                                  direction_noise=5.0, max_hops=8, colour_threshold=0.25)),
]}
