"""Stroke data: one :class:`Stroke` and the array-backed :class:`StrokeSet`.

Planners produce, and renderers consume, a :class:`StrokeSet`: a struct of
arrays holding every stroke of a painting in drawing order.  Control points of
all strokes are concatenated in ``points`` and stroke ``i`` owns
``points[offsets[i]:offsets[i + 1]]``.

JSON form (``format`` ``"painterly.strokes"``, ``version`` 1)::

    {
      "format": "painterly.strokes", "version": 1,
      "width": 512, "height": 512,
      "strokes": [
        {"points": [[x, y], ...],      # control points, pixels, x right, y down
         "radius": 4.0,                # brush radius in pixels
         "color": [r, g, b, a],        # colour in [0, 1], a = opacity
         "layer": 0,                   # 0 = bottom (largest brush)
         "texture": 12345}             # seed of the stroke's bristle pattern
      ]
    }

Strokes are listed in drawing order (first drawn first).  A stroke with one
control point is a round dab.  :func:`strokes_schema` returns the JSON Schema.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..errors import PainterError

__all__ = ["Stroke", "StrokeSet", "strokes_schema", "STROKES_FORMAT", "STROKES_VERSION"]

STROKES_FORMAT = "painterly.strokes"
STROKES_VERSION = 1


class StrokeDataError(PainterError, ValueError):
    """Stroke JSON or arrays that do not describe a valid stroke set."""


@dataclass(frozen=True)
class Stroke:
    """One brush stroke.

    Attributes
    ----------
    points : tuple of (float, float)
        Control points ``(x, y)`` in pixels.
    radius : float
        Brush radius in pixels.
    color : tuple of 4 floats
        RGBA in [0, 1]; alpha is the stroke's opacity.
    layer : int
        Layer index, 0 at the bottom.
    texture : int
        Seed of the stroke's bristle pattern.
    """

    points: tuple
    radius: float
    color: tuple
    layer: int = 0
    texture: int = 0

    def to_dict(self):
        return {"points": [[round(float(x), 3), round(float(y), 3)] for x, y in self.points],
                "radius": round(float(self.radius), 4),
                "color": [round(float(c), 5) for c in self.color],
                "layer": int(self.layer), "texture": int(self.texture)}

    @classmethod
    def from_dict(cls, data):
        try:
            pts = tuple((float(x), float(y)) for x, y in data["points"])
            color = tuple(float(c) for c in data["color"])
            if len(color) != 4:
                raise ValueError("color needs 4 components")
            if not pts:
                raise ValueError("a stroke needs at least one point")
            return cls(points=pts, radius=float(data["radius"]), color=color,
                       layer=int(data.get("layer", 0)), texture=int(data.get("texture", 0)))
        except (KeyError, TypeError, ValueError) as exc:
            raise StrokeDataError(f"invalid stroke {data!r:.80}: {exc}") from None


class StrokeSet:
    """Many strokes held as arrays (struct of arrays), in drawing order.

    Parameters
    ----------
    points : (P, 2) float32 ndarray
        Control points of all strokes, ``x, y`` in pixels.
    offsets : (N + 1,) int64 ndarray
        Stroke ``i`` owns ``points[offsets[i]:offsets[i + 1]]``; non-decreasing,
        ``offsets[0] == 0``, ``offsets[-1] == P``; every stroke has >= 1 point.
    radius : (N,) float32 ndarray
    color : (N, 4) float32 ndarray
        RGBA in [0, 1].
    layer : (N,) int16 ndarray
    texture : (N,) uint32 ndarray
    width, height : int
        Size of the canvas the strokes were planned for.
    """

    __slots__ = ("points", "offsets", "radius", "color", "layer", "texture", "width", "height")

    def __init__(self, points, offsets, radius, color, layer, texture, *, width, height):
        self.points = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 2)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64)
        self.radius = np.ascontiguousarray(radius, dtype=np.float32)
        self.color = np.ascontiguousarray(color, dtype=np.float32).reshape(-1, 4)
        self.layer = np.ascontiguousarray(layer, dtype=np.int16)
        self.texture = np.ascontiguousarray(texture, dtype=np.uint32)
        self.width = int(width)
        self.height = int(height)
        n = len(self.radius)
        if (self.offsets.shape != (n + 1,) or self.offsets[0] != 0
                or self.offsets[-1] != len(self.points)
                or np.any(np.diff(self.offsets) < 1)):
            raise StrokeDataError("offsets must start at 0, end at len(points) and "
                                  "give every stroke at least one point")
        for name in ("color", "layer", "texture"):
            if len(getattr(self, name)) != n:
                raise StrokeDataError(f"{name} has {len(getattr(self, name))} rows, expected {n}")

    # ------------------------------------------------------------ basics
    @classmethod
    def empty(cls, *, width, height):
        return cls(np.zeros((0, 2)), np.zeros(1), np.zeros(0), np.zeros((0, 4)),
                   np.zeros(0), np.zeros(0), width=width, height=height)

    def __len__(self):
        return len(self.radius)

    @property
    def lengths(self):
        """(N,) int64: number of control points per stroke."""
        return np.diff(self.offsets)

    def __getitem__(self, i):
        i = range(len(self))[i]
        pts = self.points[self.offsets[i]:self.offsets[i + 1]]
        return Stroke(points=tuple((float(x), float(y)) for x, y in pts),
                      radius=float(self.radius[i]), color=tuple(float(c) for c in self.color[i]),
                      layer=int(self.layer[i]), texture=int(self.texture[i]))

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def take(self, index):
        """Return the strokes at ``index`` (an int array), in that order."""
        index = np.asarray(index, dtype=np.int64)
        lengths = self.lengths[index]
        new_off = np.zeros(len(index) + 1, np.int64)
        np.cumsum(lengths, out=new_off[1:])
        # Gather each stroke's point range without a Python loop.
        starts = np.repeat(self.offsets[:-1][index] - new_off[:-1], lengths)
        gather = np.arange(new_off[-1], dtype=np.int64) + starts
        return StrokeSet(self.points[gather], new_off, self.radius[index], self.color[index],
                         self.layer[index], self.texture[index],
                         width=self.width, height=self.height)

    def take_range(self, start, stop):
        """Return strokes ``start`` to ``stop`` (clipped to the set) as a new set.

        A view of this set's arrays (nothing is copied but the offsets), so a
        writer can walk a large set in pieces.
        """
        start, stop, _ = slice(start, stop).indices(len(self))
        stop = max(start, stop)
        lo, hi = int(self.offsets[start]), int(self.offsets[stop])
        return StrokeSet(self.points[lo:hi], self.offsets[start:stop + 1] - lo,
                         self.radius[start:stop], self.color[start:stop],
                         self.layer[start:stop], self.texture[start:stop],
                         width=self.width, height=self.height)

    @classmethod
    def concatenate(cls, sets, *, width, height):
        """Join stroke sets in order."""
        sets = [s for s in sets if len(s)]
        if not sets:
            return cls.empty(width=width, height=height)
        offs = [np.zeros(1, np.int64)]
        base = 0
        for s in sets:
            offs.append(s.offsets[1:] + base)
            base += len(s.points)
        return cls(np.concatenate([s.points for s in sets]), np.concatenate(offs),
                   np.concatenate([s.radius for s in sets]),
                   np.concatenate([s.color for s in sets]),
                   np.concatenate([s.layer for s in sets]),
                   np.concatenate([s.texture for s in sets]), width=width, height=height)

    @classmethod
    def from_strokes(cls, strokes, *, width, height):
        """Build a set from an iterable of :class:`Stroke`."""
        strokes = list(strokes)
        if not strokes:
            return cls.empty(width=width, height=height)
        lengths = [len(s.points) for s in strokes]
        offsets = np.zeros(len(strokes) + 1, np.int64)
        np.cumsum(lengths, out=offsets[1:])
        return cls(np.array([p for s in strokes for p in s.points], np.float32), offsets,
                   [s.radius for s in strokes], [s.color for s in strokes],
                   [s.layer for s in strokes], [s.texture for s in strokes],
                   width=width, height=height)

    # -------------------------------------------------------------- JSON
    def to_dict(self):
        """Return the versioned JSON-compatible form (see module docstring)."""
        pts = np.round(self.points.astype(np.float64), 3).tolist()
        col = np.round(self.color.astype(np.float64), 5).tolist()
        rad = np.round(self.radius.astype(np.float64), 4).tolist()
        off = self.offsets.tolist()
        lay = self.layer.tolist()
        tex = self.texture.tolist()
        strokes = [{"points": pts[off[i]:off[i + 1]], "radius": rad[i], "color": col[i],
                    "layer": lay[i], "texture": tex[i]} for i in range(len(rad))]
        return {"format": STROKES_FORMAT, "version": STROKES_VERSION,
                "width": self.width, "height": self.height, "strokes": strokes}

    def to_json(self):
        """Serialise to compact JSON text (deterministic)."""
        return json.dumps(self.to_dict(), separators=(",", ":"))

    def iter_json(self, *, chunk=20_000):
        """:meth:`to_json`'s text as pieces of at most ``chunk`` strokes each.

        Joined, the pieces are exactly :meth:`to_json`; writing them as they
        come keeps an export's memory at that of ``chunk`` strokes.

        Parameters
        ----------
        chunk : int, optional
            Strokes per piece, positive.

        Yields
        ------
        str
        """
        chunk = int(chunk)
        if chunk < 1:
            raise ValueError(f"chunk must be a positive number of strokes, got {chunk!r}")
        return self._json_pieces(chunk)

    def _json_pieces(self, chunk):
        head = self.take_range(0, 0).to_dict()
        text = json.dumps(head, separators=(",", ":"))
        assert text.endswith("[]}")            # "strokes" is the last key
        yield text[:-2]
        for start in range(0, len(self), chunk):
            part = json.dumps(self.take_range(start, start + chunk).to_dict()["strokes"],
                              separators=(",", ":"))
            yield ("," if start else "") + part[1:-1]
        yield "]}"

    @classmethod
    def from_dict(cls, data):
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        StrokeDataError
            If the format, version or a stroke is invalid.
        """
        if not isinstance(data, dict) or data.get("format") != STROKES_FORMAT:
            raise StrokeDataError(f"not a {STROKES_FORMAT!r} document")
        if data.get("version") != STROKES_VERSION:
            raise StrokeDataError(f"unsupported stroke format version {data.get('version')!r}")
        try:
            width, height = int(data["width"]), int(data["height"])
        except (KeyError, TypeError, ValueError):
            raise StrokeDataError("width and height must be integers") from None
        strokes = data.get("strokes")
        if not isinstance(strokes, list):
            raise StrokeDataError("'strokes' must be a list")
        return cls.from_strokes((Stroke.from_dict(s) for s in strokes), width=width, height=height)

    @classmethod
    def from_json(cls, text):
        try:
            data = json.loads(text)
        except ValueError as exc:
            raise StrokeDataError(f"invalid JSON: {exc}") from None
        return cls.from_dict(data)

    def __eq__(self, other):
        if not isinstance(other, StrokeSet):
            return NotImplemented
        return (self.width == other.width and self.height == other.height
                and all(np.array_equal(getattr(self, k), getattr(other, k))
                        for k in ("points", "offsets", "radius", "color", "layer", "texture")))

    def __repr__(self):
        return f"StrokeSet({len(self)} strokes, {self.width}x{self.height})"


def strokes_schema():
    """JSON Schema (draft 2020-12) of the stroke JSON document."""
    num = {"type": "number"}
    unit = {"type": "number", "minimum": 0, "maximum": 1}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Painterly stroke list",
        "type": "object",
        "required": ["format", "version", "width", "height", "strokes"],
        "properties": {
            "format": {"const": STROKES_FORMAT},
            "version": {"const": STROKES_VERSION},
            "width": {"type": "integer", "minimum": 1},
            "height": {"type": "integer", "minimum": 1},
            "strokes": {"type": "array", "items": {
                "type": "object",
                "required": ["points", "radius", "color", "layer"],
                "additionalProperties": False,
                "properties": {
                    "points": {"type": "array", "minItems": 1, "items": {
                        "type": "array", "items": num, "minItems": 2, "maxItems": 2}},
                    "radius": {"type": "number", "exclusiveMinimum": 0},
                    "color": {"type": "array", "items": unit, "minItems": 4, "maxItems": 4},
                    "layer": {"type": "integer", "minimum": 0},
                    "texture": {"type": "integer", "minimum": 0},
                },
            }},
        },
    }
