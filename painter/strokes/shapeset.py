"""Filled shapes: the vector marks of painters that place dots and tiles.

A :class:`ShapeSet` is to stippling and mosaics what a
:class:`~painter.strokes.strokeset.StrokeSet` is to brush strokes: every mark
of a painting in drawing order, as arrays (struct of arrays), with the colour
they are drawn on.  A shape is a **circle** (one point, its centre, and a
radius) or a **polygon** (its vertices, in order; any simple polygon), each
with one RGBA fill.  Points of all shapes are concatenated in ``points`` and
shape ``i`` owns ``points[offsets[i]:offsets[i + 1]]``; coordinates are
pixels, ``x`` right and ``y`` down, pixel ``[row, col]`` centred at
``x = col, y = row`` (as for strokes).

:func:`painter.render.shapes.render_shapes` rasterises a set (anti-aliased)
and :func:`painter.render.shapes.shapes_to_svg` writes it as SVG
(``<circle>`` and ``<polygon>`` elements); a
:class:`~painter.painters.result.Painting` carrying ``shapes`` exports both.

JSON form (``format`` ``"painterly.shapes"``, ``version`` 1)::

    {
      "format": "painterly.shapes", "version": 1,
      "width": 512, "height": 512,
      "background": [1.0, 1.0, 1.0],          # what the shapes are drawn on
      "shapes": [
        {"type": "circle", "center": [x, y], "radius": 1.5, "fill": [r, g, b, a]},
        {"type": "polygon", "points": [[x, y], ...], "fill": [r, g, b, a]}
      ]
    }

Shapes are listed in drawing order.  :func:`shapes_schema` returns the JSON
Schema.
"""

from __future__ import annotations

import json

import numpy as np

from ..errors import PainterError

__all__ = ["ShapeSet", "shapes_schema", "SHAPES_FORMAT", "SHAPES_VERSION", "CIRCLE",
           "POLYGON", "ShapeDataError"]

SHAPES_FORMAT = "painterly.shapes"
SHAPES_VERSION = 1
#: Values of :attr:`ShapeSet.kind`.
CIRCLE, POLYGON = 0, 1
_KIND_NAMES = ("circle", "polygon")


class ShapeDataError(PainterError, ValueError):
    """Shape JSON or arrays that do not describe a valid shape set."""


def _background(value):
    bg = np.asarray(value, dtype=np.float64)
    if bg.shape != (3,) or not np.all(np.isfinite(bg)) or np.any((bg < 0) | (bg > 1)):
        raise ShapeDataError(f"background must be three numbers in [0, 1], got {value!r}")
    return tuple(float(c) for c in bg)


class ShapeSet:
    """Many filled circles and polygons held as arrays, in drawing order.

    Parameters
    ----------
    kind : (N,) uint8 ndarray
        :data:`CIRCLE` or :data:`POLYGON` per shape.
    points : (P, 2) float32 ndarray
        Points of all shapes, ``x, y`` in pixels: a circle's centre, a
        polygon's vertices.
    offsets : (N + 1,) int64 ndarray
        Shape ``i`` owns ``points[offsets[i]:offsets[i + 1]]``: one point for
        a circle, at least three for a polygon.
    radius : (N,) float32 ndarray
        Circle radii in pixels (> 0); 0 for polygons.
    fill : (N, 4) float32 ndarray
        RGBA in [0, 1]; alpha is the shape's opacity.
    width, height : int
        Size of the canvas.
    background : (3,) sequence of float, optional
        RGB in [0, 1] the shapes are drawn on (white by default).

    Raises
    ------
    ShapeDataError
        For arrays that do not fit together or values out of range.
    """

    __slots__ = ("kind", "points", "offsets", "radius", "fill", "width", "height",
                 "background")

    def __init__(self, kind, points, offsets, radius, fill, *, width, height,
                 background=(1.0, 1.0, 1.0)):
        self.kind = np.ascontiguousarray(kind, dtype=np.uint8).reshape(-1)
        self.points = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 2)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64).reshape(-1)
        self.radius = np.ascontiguousarray(radius, dtype=np.float32).reshape(-1)
        self.fill = np.ascontiguousarray(fill, dtype=np.float32).reshape(-1, 4)
        self.width = int(width)
        self.height = int(height)
        self.background = _background(background)
        n = len(self.kind)
        if self.width < 1 or self.height < 1:
            raise ShapeDataError(f"width and height must be positive, got "
                                 f"{self.width}x{self.height}")
        if (self.offsets.shape != (n + 1,) or self.offsets[0] != 0
                or self.offsets[-1] != len(self.points)):
            raise ShapeDataError("offsets must have one entry per shape and one more, start "
                                 "at 0 and end at len(points)")
        for name in ("radius", "fill"):
            if len(getattr(self, name)) != n:
                raise ShapeDataError(f"{name} has {len(getattr(self, name))} rows, expected {n}")
        if n == 0:
            return
        if np.any(self.kind > POLYGON):
            raise ShapeDataError(f"kind must be {CIRCLE} (circle) or {POLYGON} (polygon)")
        counts = np.diff(self.offsets)
        circle = self.kind == CIRCLE
        if np.any(counts[circle] != 1) or np.any(counts[~circle] < 3):
            raise ShapeDataError("a circle has one point (its centre), a polygon at least three")
        if not (np.all(np.isfinite(self.points)) and np.all(np.isfinite(self.radius))):
            raise ShapeDataError("points and radii must be finite")
        if np.any(self.radius[circle] <= 0) or np.any(self.radius[~circle] != 0):
            raise ShapeDataError("a circle's radius must be positive, a polygon's 0")
        if not np.all(np.isfinite(self.fill)) or self.fill.min() < 0 or self.fill.max() > 1:
            raise ShapeDataError("fill colours must be RGBA values in [0, 1]")

    # ------------------------------------------------------------ basics
    @classmethod
    def empty(cls, *, width, height, background=(1.0, 1.0, 1.0)):
        """A set with no shapes."""
        return cls(np.zeros(0), np.zeros((0, 2)), np.zeros(1), np.zeros(0), np.zeros((0, 4)),
                   width=width, height=height, background=background)

    @classmethod
    def circles(cls, centers, radius, fill, *, width, height, background=(1.0, 1.0, 1.0)):
        """Circles only.

        Parameters
        ----------
        centers : (N, 2) array_like of float
            ``x, y`` of each centre.
        radius : (N,) array_like of float or float
        fill : (N, 4) or (4,) array_like of float
            RGBA per circle, or one for all.
        """
        centers = np.asarray(centers, np.float32).reshape(-1, 2)
        n = len(centers)
        return cls(np.full(n, CIRCLE), centers, np.arange(n + 1),
                   np.broadcast_to(np.asarray(radius, np.float32), (n,)),
                   np.broadcast_to(np.asarray(fill, np.float32), (n, 4)),
                   width=width, height=height, background=background)

    @classmethod
    def polygons(cls, points, offsets, fill, *, width, height, background=(1.0, 1.0, 1.0)):
        """Polygons only: ``points[offsets[i]:offsets[i + 1]]`` are polygon ``i``'s vertices."""
        offsets = np.asarray(offsets, np.int64)
        n = len(offsets) - 1
        return cls(np.full(n, POLYGON), points, offsets, np.zeros(n),
                   np.broadcast_to(np.asarray(fill, np.float32), (n, 4)),
                   width=width, height=height, background=background)

    def __len__(self):
        return len(self.kind)

    @property
    def counts(self):
        """(N,) int64: points per shape."""
        return np.diff(self.offsets)

    # -------------------------------------------------------------- JSON
    def to_dict(self):
        """The versioned JSON-compatible form (see the module docstring)."""
        pts = np.round(self.points.astype(np.float64), 3).tolist()
        fill = np.round(self.fill.astype(np.float64), 5).tolist()
        rad = np.round(self.radius.astype(np.float64), 4).tolist()
        off = self.offsets.tolist()
        shapes = [{"type": "circle", "center": pts[off[i]], "radius": rad[i], "fill": fill[i]}
                  if k == CIRCLE else
                  {"type": "polygon", "points": pts[off[i]:off[i + 1]], "fill": fill[i]}
                  for i, k in enumerate(self.kind.tolist())]
        return {"format": SHAPES_FORMAT, "version": SHAPES_VERSION, "width": self.width,
                "height": self.height, "background": [round(c, 5) for c in self.background],
                "shapes": shapes}

    def to_json(self):
        """Compact JSON text (deterministic)."""
        return json.dumps(self.to_dict(), separators=(",", ":"))

    @classmethod
    def from_dict(cls, data):
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        ShapeDataError
            If the format, version or a shape is invalid.
        """
        if not isinstance(data, dict) or data.get("format") != SHAPES_FORMAT:
            raise ShapeDataError(f"not a {SHAPES_FORMAT!r} document")
        if data.get("version") != SHAPES_VERSION:
            raise ShapeDataError(f"unsupported shape format version {data.get('version')!r}")
        shapes = data.get("shapes")
        if not isinstance(shapes, list):
            raise ShapeDataError("'shapes' must be a list")
        kind, points, counts, radius, fill = [], [], [], [], []
        for s in shapes:
            try:
                k = _KIND_NAMES.index(s["type"])
                pts = [s["center"]] if k == CIRCLE else list(s["points"])
                pts = [(float(x), float(y)) for x, y in pts]
                rgba = [float(c) for c in s["fill"]]
                if len(rgba) != 4:
                    raise ValueError("fill needs 4 components")
                r = float(s["radius"]) if k == CIRCLE else 0.0
            except (KeyError, TypeError, ValueError) as exc:
                raise ShapeDataError(f"invalid shape {s!r:.80}: {exc}") from None
            kind.append(k)
            points.extend(pts)
            counts.append(len(pts))
            radius.append(r)
            fill.append(rgba)
        offsets = np.zeros(len(kind) + 1, np.int64)
        np.cumsum(counts, out=offsets[1:])
        try:
            width, height = int(data["width"]), int(data["height"])
        except (KeyError, TypeError, ValueError):
            raise ShapeDataError("width and height must be integers") from None
        return cls(kind, np.array(points, np.float32).reshape(-1, 2), offsets, radius,
                   np.array(fill, np.float32).reshape(-1, 4), width=width, height=height,
                   background=data.get("background", (1.0, 1.0, 1.0)))

    @classmethod
    def from_json(cls, text):
        try:
            data = json.loads(text)
        except ValueError as exc:
            raise ShapeDataError(f"invalid JSON: {exc}") from None
        return cls.from_dict(data)

    def __eq__(self, other):
        if not isinstance(other, ShapeSet):
            return NotImplemented
        return (self.width == other.width and self.height == other.height
                and self.background == other.background
                and all(np.array_equal(getattr(self, k), getattr(other, k))
                        for k in ("kind", "points", "offsets", "radius", "fill")))

    def __repr__(self):
        circles = int(np.count_nonzero(self.kind == CIRCLE))
        return (f"ShapeSet({circles} circles, {len(self) - circles} polygons, "
                f"{self.width}x{self.height})")


def shapes_schema():
    """JSON Schema (draft 2020-12) of the shape JSON document."""
    point = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
    unit = {"type": "number", "minimum": 0, "maximum": 1}
    rgba = {"type": "array", "items": unit, "minItems": 4, "maxItems": 4}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Painterly shape list",
        "type": "object",
        "required": ["format", "version", "width", "height", "shapes"],
        "properties": {
            "format": {"const": SHAPES_FORMAT},
            "version": {"const": SHAPES_VERSION},
            "width": {"type": "integer", "minimum": 1},
            "height": {"type": "integer", "minimum": 1},
            "background": {"type": "array", "items": unit, "minItems": 3, "maxItems": 3},
            "shapes": {"type": "array", "items": {"oneOf": [
                {"type": "object", "required": ["type", "center", "radius", "fill"],
                 "additionalProperties": False,
                 "properties": {"type": {"const": "circle"}, "center": point,
                                "radius": {"type": "number", "exclusiveMinimum": 0},
                                "fill": rgba}},
                {"type": "object", "required": ["type", "points", "fill"],
                 "additionalProperties": False,
                 "properties": {"type": {"const": "polygon"},
                                "points": {"type": "array", "items": point, "minItems": 3},
                                "fill": rgba}},
            ]}},
        },
    }
