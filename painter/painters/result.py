"""What every painter returns: :class:`Painting`, and progress reporting.

A :class:`Painting` holds the canvas (lit and unlit), the paint height map,
its marks in drawing order (brush strokes, or for painters of dots and tiles
filled shapes), timings per stage and what made it (painter, parameters,
seed, ordering); it exports PNG, SVG and the marks' JSON.
:class:`Progress` wraps a caller's ``progress(fraction, stage)`` callback and
turns an exception raised from it into :class:`~painter.errors.PaintingCancelled`.
"""

from __future__ import annotations

import base64

from ..errors import PaintingCancelled
from ..imageio import encode_png
from ..render.shapes import shapes_to_svg
from ..render.svg import strokes_to_svg
from ..strokes.strokeset import StrokeSet

__all__ = ['CANVAS_COLOR', 'Painting', 'Progress']


#: Colour of the bare canvas before the first stroke (white, as in Kagaya).
CANVAS_COLOR = (1.0, 1.0, 1.0)


class Painting:
    """What a painter returns.

    Attributes
    ----------
    canvas : (H, W, 3) float32 ndarray
        The final painting (lit, if lighting was applied).
    unlit : (H, W, 3) float32 ndarray
        The painting before lighting.
    height : (H, W) float32 ndarray or None
        Paint height map written by the renderer (None for painters that
        keep none).
    strokes : StrokeSet or None
        All strokes in drawing order; None for a painter whose result is
        shapes or a raster only.
    shapes : ShapeSet or None
        For a painter whose marks are filled shapes (stipple dots, mosaic
        tiles; :class:`~painter.strokes.shapeset.ShapeSet`), all of them in
        drawing order, with what they are drawn on; its SVG and JSON are the
        shapes'.  None otherwise.  A painting with neither strokes nor shapes
        is a raster only (its SVG embeds the PNG).
    timings : dict of str to float
        Seconds spent per stage (for the layered painter ``reference``,
        ``field``, ``strokes``, ``order``, ``render``, ``lighting``,
        ``total``).
    style : ParameterSet
        The parameters that made it (a :class:`~painter.style.Style` for
        the layered painter); also :attr:`params`.
    seed : int
    ordering : Ordering or None
        The rule that ordered the strokes within each layer or group
        (layers are always drawn from the first to the last).
    ground : (H, W, 3) float32 ndarray or None
        The canvas before the first stroke, when it is not the plain
        :data:`CANVAS_COLOR` (None); e.g. the segmentation painter's region
        colours.  :meth:`to_svg` draws the strokes on it.
    painter : str or None
        Name of the registered painter that made it (set by the registry).
    """

    def __init__(self, *, canvas, unlit, height, strokes, timings, style, seed, ordering,
                 ground=None, painter=None, shapes=None):
        self.canvas = canvas
        self.unlit = unlit
        self.height = height
        self.strokes = strokes
        self.timings = timings
        self.style = style
        self.seed = seed
        self.ordering = ordering
        self.ground = ground
        self.painter = painter
        self.shapes = shapes

    @property
    def params(self):
        """The painter's parameters (the same object as :attr:`style`)."""
        return self.style

    def to_png(self, *, compress_level=1):
        """PNG bytes of :attr:`canvas` (deterministic, lossless).

        ``compress_level`` is :func:`painter.imageio.encode_png`'s: the
        default, 1, is the fast one (5-6 times faster than 6 for about 7 %
        more bytes).
        """
        return encode_png(self.canvas, compress_level=compress_level)

    @property
    def background(self):
        """What the strokes were painted on: :attr:`ground`, or :data:`CANVAS_COLOR`."""
        return CANVAS_COLOR if self.ground is None else self.ground

    @property
    def stroke_count(self):
        """How many marks it has: strokes, or shapes for a painting of shapes (0 for a raster)."""
        if self.strokes is not None:
            return len(self.strokes)
        return 0 if self.shapes is None else len(self.shapes)

    def to_svg(self):
        """SVG text with one path per stroke (unlit colours) over :attr:`background`.

        A painting of shapes is one ``<circle>`` or ``<polygon>`` per shape
        (:func:`painter.render.shapes.shapes_to_svg`); a raster-only painting
        is one embedded PNG image.
        """
        if self.shapes is not None:
            return shapes_to_svg(self.shapes)
        if self.strokes is None:
            h, w = self.canvas.shape[:2]
            data = base64.b64encode(self.to_png()).decode("ascii")
            return (f'<?xml version="1.0" encoding="UTF-8"?>\n'
                    f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
                    f'viewBox="0 0 {w} {h}"><image width="{w}" height="{h}" '
                    f'href="data:image/png;base64,{data}"/></svg>\n')
        return strokes_to_svg(self.strokes, background=self.background)

    def strokes_json(self):
        """Its marks as versioned JSON text: the stroke list (see :mod:`painter.strokes`).

        A painting of shapes gives its shape list instead (format
        ``painterly.shapes``, :mod:`painter.strokes.shapeset`): in stroke-based
        rendering stipples and tiles are its strokes.  The ``format`` key
        says which document it is.
        """
        if self.shapes is not None:
            return self.shapes.to_json()
        if self.strokes is None:
            h, w = self.canvas.shape[:2]
            return StrokeSet.empty(width=w, height=h).to_json()
        return self.strokes.to_json()

    def __repr__(self):
        h, w = self.canvas.shape[:2]
        marks = "shapes" if self.shapes is not None else "strokes"
        return f"Painting({w}x{h}, {self.stroke_count} {marks}, seed={self.seed})"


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
