"""What every painter returns: :class:`Painting`, and progress reporting.

A :class:`Painting` holds the canvas (lit and unlit), the paint height map,
the strokes in drawing order, timings per stage and what made it (painter,
parameters, seed, ordering); it exports PNG, SVG and stroke JSON.
:class:`Progress` wraps a caller's ``progress(fraction, stage)`` callback and
turns an exception raised from it into :class:`~painter.errors.PaintingCancelled`.
"""

from __future__ import annotations

from ..errors import PaintingCancelled
from ..imageio import encode_png
from ..render.svg import strokes_to_svg

__all__ = ['CANVAS_COLOR', 'Painting', 'Progress']


#: Colour of the bare canvas before the first stroke (white, as in Kagaya).
CANVAS_COLOR = (1.0, 1.0, 1.0)


class Painting:
    """The result of :func:`paint`.

    Attributes
    ----------
    canvas : (H, W, 3) float32 ndarray
        The final painting (lit, if lighting was applied).
    unlit : (H, W, 3) float32 ndarray
        The painting before lighting.
    height : (H, W) float32 ndarray
        Paint height map written by the renderer.
    strokes : StrokeSet
        All strokes in drawing order.
    timings : dict of str to float
        Seconds spent per stage (``reference``, ``field``, ``strokes``,
        ``order``, ``render``, ``lighting``, ``total``).
    style : Style
    seed : int
    ordering : Ordering
    """

    def __init__(self, *, canvas, unlit, height, strokes, timings, style, seed, ordering):
        self.canvas = canvas
        self.unlit = unlit
        self.height = height
        self.strokes = strokes
        self.timings = timings
        self.style = style
        self.seed = seed
        self.ordering = ordering

    def to_png(self):
        """PNG bytes of :attr:`canvas` (deterministic)."""
        return encode_png(self.canvas)

    def to_svg(self):
        """SVG text with one path per stroke (unlit colours)."""
        return strokes_to_svg(self.strokes, background=CANVAS_COLOR)

    def strokes_json(self):
        """Stroke list as versioned JSON text (see :mod:`painter.strokes`)."""
        return self.strokes.to_json()

    def __repr__(self):
        h, w = self.canvas.shape[:2]
        return f"Painting({w}x{h}, {len(self.strokes)} strokes, seed={self.seed})"


class Progress:
    """Calls the user's progress callback and turns an exception into a cancel."""

    def __init__(self, callback, total_steps):
        self.callback = callback
        self.total = max(1, total_steps)
        self.done = 0

    def __call__(self, stage, advance=1):
        self.done += advance
        if self.callback is None:
            return
        try:
            self.callback(min(1.0, self.done / self.total), stage)
        except PaintingCancelled:
            raise
        except Exception as exc:
            raise PaintingCancelled(f"painting cancelled at {stage!r}: {exc}") from exc
