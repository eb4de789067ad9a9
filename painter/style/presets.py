"""The named presets: Hertzmann's four styles, Kagaya's five, and implicit variants.

Each :class:`Preset` is a :class:`~painter.style.Style` with a label, the
look it gives and its source.  Hertzmann's values are those of his 1998 paper
as his own code (painterJava) runs them; Kagaya's thesis names his presets'
traits without numbers, so those values are ours (see the README).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import StyleError
from .parameters import Style

__all__ = ['Preset', 'PRESETS', 'get_preset']


@dataclass(frozen=True)
class Preset:
    """A named style with a description of its look and its source."""

    name: str
    label: str
    description: str
    source: str
    style: Style

    @property
    def params(self):
        """The preset's parameters (its :attr:`style`), as the registry reads them."""
        return self.style

    def to_dict(self):
        return {"name": self.name, "label": self.label, "description": self.description,
                "source": self.source, "style": self.style.to_dict()}


_HERTZMANN = "Hertzmann 1998"


_KAGAYA = "Kagaya thesis §6.1"


PRESETS = {p.name: p for p in [
    # Hertzmann 1998, the paper's table of styles (T, R, f_c, f_σ, α, f_g,
    # minL, maxL, jitters), as his code (painterJava, Batch.java) runs them:
    # directions from the reference's Sobel gradient; f_σ = 0.15 because the
    # code's gaussianBlur divides σ by 6 and weights exp(-x²/(2π s²)), an
    # effective σ = (√π / 6) · 0.5 · R ≈ 0.15 R; RGB jitter 0.15 because its
    # RGBjitter draws ±j/2 with j = 0.3 where ours draws ±j (Kagaya's rule).
    Preset("impressionist", "Impressionist",
           "Opaque long curved strokes in three sizes (R = 8, 4, 2) that follow "
           "the image's contours; no colour jitter.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=100, curvature_filter=1.0,
                 blur_factor=0.15, opacity=1.0, grid_factor=1.0, min_length=4,
                 max_length=16, direction_source=1, brush_height=0.4,
                 stroke_height=0.5)),
    Preset("expressionist", "Expressionist",
           "Long, straighter, semi-opaque strokes (f_c = 0.25, α = 0.7) with a "
           "strong brightness jitter; a low threshold keeps many strokes.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=50, curvature_filter=0.25,
                 blur_factor=0.15, opacity=0.7, grid_factor=1.0, min_length=10,
                 max_length=16, jitter_value=0.5, direction_source=1,
                 brush_height=0.6, stroke_height=0.6)),
    Preset("colorist-wash", "Colorist Wash",
           "Translucent washes (α = 0.5) with RGB jitter (±0.15) and a high "
           "threshold: loose, layered colour.", _HERTZMANN,
           Style(stroke_size=16, layers=3, threshold=200, curvature_filter=1.0,
                 blur_factor=0.15, opacity=0.5, grid_factor=1.0, min_length=4,
                 max_length=16, jitter_rgb=0.15, direction_source=1, bristle=0.3,
                 brush_height=0.0, stroke_height=0.3)),
    Preset("pointillist", "Pointillist",
           "Dense round dabs (R = 4, 2, f_g = 0.5, no strokes) with strong "
           "value and hue jitter.", _HERTZMANN,
           Style(stroke_size=8, layers=2, threshold=100, curvature_filter=1.0,
                 blur_factor=0.15, opacity=1.0, grid_factor=0.5, min_length=0,
                 max_length=0, jitter_value=1.0, jitter_hue=0.3, direction_source=1,
                 bristle=0.2, brush_height=0.0, stroke_height=0.3)),
    # Kagaya's five presets; the thesis names their traits, values are ours.
    # The thresholds of the two layered ones were 60 on a mean-error scale;
    # 120 and 135 on Hertzmann's summed cell error give the same distance to
    # the photo and the same look.
    Preset("van-gogh", "Van Gogh",
           "Short opaque strokes in a single layer with moderate position and "
           "colour jitter; both stroke edges and bristle texture are lit.", _KAGAYA,
           Style(stroke_size=10, layers=1, threshold=0, curvature_filter=0.9,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.7, min_length=2,
                 max_length=6, jitter_position=0.5, jitter_rgb=0.06, bristle=0.8,
                 texture_scale=1.0, brush_height=1.0, stroke_height=1.0)),
    Preset("kagaya-colorist-wash", "Colorist Wash (Kagaya)",
           "Long semi-translucent strokes in three layers with moderate "
           "jitter; only stroke edges are lit.", _KAGAYA,
           Style(stroke_size=20, layers=3, threshold=135, curvature_filter=1.0,
                 blur_factor=0.5, opacity=0.55, grid_factor=1.0, min_length=6,
                 max_length=24, jitter_position=0.4, jitter_rgb=0.05, bristle=0.3,
                 brush_height=0.0, stroke_height=0.8)),
    Preset("kagaya-impressionism", "Impressionism (Kagaya)",
           "Long opaque strokes in three layers with moderate jitter; edges "
           "and bristle texture are lit.", _KAGAYA,
           Style(stroke_size=16, layers=3, threshold=120, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=1.0, min_length=6,
                 max_length=20, jitter_position=0.4, jitter_rgb=0.05, bristle=0.6,
                 brush_height=0.6, stroke_height=0.6)),
    Preset("kagaya-pointillism", "Pointillism (Kagaya)",
           "Round opaque dabs in one layer with large position jitter and "
           "small colour jitter; flat, unlit paint.", _KAGAYA,
           Style(stroke_size=7, layers=1, threshold=0, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.6, min_length=0,
                 max_length=0, jitter_position=1.0, jitter_rgb=0.03, bristle=0.1,
                 brush_height=0.0, stroke_height=0.0)),
    Preset("fracture", "Fracture",
           "Round opaque dabs in one layer with large position jitter and "
           "small colour jitter, with lit edges and texture: a cracked, "
           "chunky relief.", _KAGAYA,
           Style(stroke_size=12, layers=1, threshold=0, curvature_filter=1.0,
                 blur_factor=0.5, opacity=1.0, grid_factor=0.6, min_length=0,
                 max_length=0, jitter_position=1.0, jitter_rgb=0.03, bristle=0.7,
                 texture_scale=1.5, brush_height=1.2, stroke_height=1.5)),
]}


# Fig. 6.1 paints the same styles with both renderers; these are the
# implicit halves of those pairs (and of Hertzmann's Impressionist, which
# warps along Kagaya's edge field as the implicit renderer does).  Strokes
# grow by about warp_steps x warp_length radii each way, near the spline
# strokes' lengths; falloff 0.3 lets the upper layers' faded rims leave the
# paint below alone.
def _implicit(base, name, label, **changes):
    return Preset(name, label, base.description.rstrip(".") + ", grown at once along "
                  "the field by the implicit renderer.", base.source + "; §5.4.2",
                  base.style.replace(renderer=1, **changes))


PRESETS.update({p.name: p for p in [
    _implicit(PRESETS["impressionist"], "impressionist-implicit", "Impressionist (implicit)",
              warp_length=1.0, warp_steps=6, falloff=0.3, direction_source=0),
    _implicit(PRESETS["kagaya-colorist-wash"], "kagaya-colorist-wash-implicit",
              "Colorist Wash (Kagaya, implicit)", warp_length=1.2, warp_steps=8, falloff=0.3),
    _implicit(PRESETS["kagaya-impressionism"], "kagaya-impressionism-implicit",
              "Impressionism (Kagaya, implicit)", warp_length=1.0, warp_steps=8, falloff=0.3),
]})


def get_preset(name):
    """Return the preset called ``name``.

    Raises
    ------
    StyleError
        If there is no such preset; the message lists the known names.
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise StyleError(
            f"unknown preset {name!r}; known presets: {', '.join(PRESETS)}",
            field="preset") from None
