"""Region maps: a canvas divided into disjoint, labelled regions.

A :class:`RegionMap` holds an ``(H, W)`` int32 label image whose values are
the region ids ``0 .. K-1`` (every pixel belongs to exactly one region, and
every id is used) together with one :class:`Region` per id carrying its name
and display colour.  Region maps come from

* automatic segmentation (:mod:`painter.regions.segmentation`),
* an uploaded label image (:meth:`RegionMap.from_label_png`),
* an arbitrary integer label array (:meth:`RegionMap.from_labels`),
* shapes drawn in the UI -- polygons, freehand lassos, brush and eraser
  strokes -- replayed from data (:meth:`RegionMap.from_shapes`),

and are edited by merging regions (:meth:`RegionMap.merge`).

Coordinates follow the engine's convention: pixel ``[row, col]`` has its
centre at ``x = col, y = row``, so an image of width ``W`` and height ``H``
covers ``-0.5 <= x <= W - 0.5`` and ``-0.5 <= y <= H - 0.5``.

Shape JSON (a list, replayed in order, later shapes on top)::

    [
      {"type": "polygon", "points": [[x, y], ...], "name": "sky"},
      {"type": "lasso",   "points": [[x, y], ...]},
      {"type": "brush",   "points": [[x, y], ...], "radius": 6, "region": 1},
      {"type": "eraser",  "points": [[x, y], ...], "radius": 10}
    ]

Every shape may give ``"region"``: ``"new"`` (the default) creates a region,
an int adds the shape's pixels to a region created earlier in the replay
(``0`` is the background, then ``1, 2, ...`` in order of creation).  Eraser
strokes return pixels to the background.  Shapes may also be drawn over an
existing map (``base=``, an automatic segmentation): its regions come first
in the replay, and an eraser gives pixels back to them.  Regions left without pixels are
dropped and the remaining ids renumbered in order.
"""

from __future__ import annotations

import io
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numba
import numpy as np
from PIL import Image

from ..errors import PainterError, UnsupportedImageFormat
from ..imageio import DEFAULT_MAX_PIXELS, _decode, _open

__all__ = ["Region", "RegionMap", "RegionError", "region_palette", "label_boundaries",
           "resize_labels",
           "MAX_REGIONS", "SHAPE_TYPES"]

#: Largest number of regions in a map: ids must fit the 16-bit label PNG.
MAX_REGIONS = 65536
#: Shape types accepted by :meth:`RegionMap.from_shapes`.
SHAPE_TYPES = ("polygon", "lasso", "brush", "eraser")

_GOLDEN = 0.6180339887498949
_SHAPE_KEYS = {
    "polygon": {"type", "points", "name", "region"},
    "lasso": {"type", "points", "name", "region"},
    "brush": {"type", "points", "name", "region", "radius"},
    "eraser": {"type", "points", "radius"},
}
_GRAY_MODES = {"1", "L", "LA", "I", "I;16", "I;16L", "I;16B", "I;16N", "F"}


class RegionError(PainterError, ValueError):
    """Region data (labels, metadata, shapes, label images) that is not valid."""


def region_palette(count):
    """Return ``count`` distinct display colours, the same for every call.

    Hues step by the golden ratio (so neighbouring ids get far-apart hues);
    saturation and value cycle with co-prime periods so that colours whose
    hues come close again still differ.

    Parameters
    ----------
    count : int
        Number of colours.

    Returns
    -------
    colors : ndarray, shape (count, 3), dtype float64
        RGB in [0, 1], rounded to 4 decimals.
    """
    i = np.arange(int(count), dtype=np.float64)
    h = np.mod(0.08 + i * _GOLDEN, 1.0) * 6.0
    s = np.array([0.70, 0.50, 0.88])[np.arange(int(count)) % 3]
    v = np.array([0.95, 0.78])[np.arange(int(count)) % 2]
    sector = np.floor(h).astype(np.int64) % 6
    f = h - np.floor(h)
    p, q, t = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
    table = np.stack([
        np.stack([v, t, p], 1), np.stack([q, v, p], 1), np.stack([p, v, t], 1),
        np.stack([p, q, v], 1), np.stack([t, p, v], 1), np.stack([v, p, q], 1),
    ])
    rgb = table[sector, np.arange(int(count))] if count else np.zeros((0, 3))
    return np.round(rgb, 4)


def _default_name(region_id):
    return f"region {region_id + 1}"


def _check_int(value, what):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise RegionError(f"{what} must be an integer, got {value!r}")
    return int(value)


def _check_shape(shape):
    try:
        height, width = shape
    except (TypeError, ValueError):
        raise RegionError(f"shape must be (height, width), got {shape!r}") from None
    height = _check_int(height, "shape height")
    width = _check_int(width, "shape width")
    if height <= 0 or width <= 0:
        raise RegionError(f"shape must be positive, got {height}x{width} (height x width)")
    return height, width


@dataclass(frozen=True)
class Region:
    """Metadata of one region.

    Attributes
    ----------
    id : int
        The region's label value, ``>= 0``.
    name : str
        Display name (non-empty).
    color : tuple of 3 floats
        Display colour, RGB in [0, 1].
    """

    id: int
    name: str
    color: tuple

    def __post_init__(self):
        region_id = _check_int(self.id, "region id")
        if region_id < 0:
            raise RegionError(f"region id must be >= 0, got {region_id}")
        if not isinstance(self.name, str) or not self.name.strip():
            raise RegionError(f"region {region_id}: name must be a non-empty string, "
                              f"got {self.name!r}")
        try:
            color = tuple(float(c) for c in self.color)
        except (TypeError, ValueError):
            raise RegionError(f"region {region_id}: color must be 3 numbers in [0, 1], "
                              f"got {self.color!r}") from None
        if len(color) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in color):
            raise RegionError(f"region {region_id}: color must be 3 numbers in [0, 1], "
                              f"got {self.color!r}")
        object.__setattr__(self, "id", region_id)
        object.__setattr__(self, "color", color)

    def to_dict(self):
        """Return ``{"id", "name", "color"}`` (JSON-compatible)."""
        return {"id": self.id, "name": self.name, "color": list(self.color)}

    @classmethod
    def from_dict(cls, data):
        """Build a region from :meth:`to_dict` output; unknown keys are an error."""
        if not isinstance(data, Mapping):
            raise RegionError(f"a region must be a JSON object, got {type(data).__name__}")
        unknown = sorted(set(data) - {"id", "name", "color"})
        if unknown:
            raise RegionError(f"unknown region field {unknown[0]!r}")
        missing = [k for k in ("id", "name", "color") if k not in data]
        if missing:
            raise RegionError(f"region field {missing[0]!r} is missing")
        return cls(data["id"], data["name"], data["color"])


def _default_regions(count, names=None):
    colors = region_palette(count)
    if names is None:
        names = [_default_name(i) for i in range(count)]
    return tuple(Region(i, names[i], tuple(colors[i])) for i in range(count))


@dataclass(frozen=True, eq=False)
class RegionMap:
    """A partition of an image into labelled regions.

    Attributes
    ----------
    labels : ndarray, shape (H, W), dtype int32
        Region id of every pixel, values ``0 .. K-1``, each id used at least
        once.  Stored as a read-only copy.
    regions : tuple of Region
        One per id, in id order (``regions[i].id == i``).

    Raises
    ------
    RegionError
        (a ValueError) naming the problem: labels not 2-D, empty or not int32,
        ids outside ``0 .. K-1``, ids without pixels, a region list of the
        wrong length or order, more than :data:`MAX_REGIONS` regions.
    """

    labels: np.ndarray
    regions: tuple

    def __post_init__(self):
        labels = self.labels
        if not isinstance(labels, np.ndarray):
            raise RegionError(f"labels must be a numpy array, got {type(labels).__name__}")
        if labels.ndim != 2 or labels.size == 0:
            raise RegionError(f"labels must have shape (H, W) with H, W >= 1, got {labels.shape}")
        if labels.dtype != np.int32:
            raise RegionError(f"labels must be int32, got {labels.dtype} "
                              "(use RegionMap.from_labels to relabel other arrays)")
        regions = tuple(self.regions)
        count = len(regions)
        if count == 0:
            raise RegionError("a region map needs at least one region")
        if count > MAX_REGIONS:
            raise RegionError(f"{count} regions is more than the limit of {MAX_REGIONS}")
        for i, region in enumerate(regions):
            if not isinstance(region, Region):
                raise RegionError(f"regions[{i}] must be a Region, got {type(region).__name__}")
            if region.id != i:
                raise RegionError(f"regions[{i}] has id {region.id}; regions must be listed "
                                  "in id order 0 .. K-1")
        low, high = int(labels.min()), int(labels.max())
        if low < 0 or high >= count:
            bad = low if low < 0 else high
            raise RegionError(f"label {bad} is outside the region ids 0 .. {count - 1}")
        areas = np.bincount(labels.ravel(), minlength=count)
        empty = np.flatnonzero(areas == 0)
        if empty.size:
            raise RegionError(f"region {int(empty[0])} has no pixels; ids must be contiguous")
        labels = np.array(labels, dtype=np.int32, order="C", copy=True)
        labels.setflags(write=False)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "regions", regions)

    # -- basic properties -------------------------------------------------

    @property
    def shape(self):
        """``(H, W)`` of the label image."""
        return self.labels.shape

    @property
    def count(self):
        """Number of regions ``K``."""
        return len(self.regions)

    def __eq__(self, other):
        if not isinstance(other, RegionMap):
            return False
        return self.regions == other.regions and np.array_equal(self.labels, other.labels)

    __hash__ = None

    def areas(self):
        """Pixel count of every region.

        Returns
        -------
        areas : ndarray, shape (K,), dtype int64
        """
        return np.bincount(self.labels.ravel(), minlength=self.count).astype(np.int64)

    def _check_id(self, region_id):
        region_id = _check_int(region_id, "region id")
        if not 0 <= region_id < self.count:
            raise RegionError(f"unknown region id {region_id}; ids are 0 .. {self.count - 1}")
        return region_id

    def mask(self, region_id):
        """Pixels of one region.

        Returns
        -------
        mask : ndarray, shape (H, W), dtype bool
        """
        return self.labels == self._check_id(region_id)

    def boundaries(self):
        """Pixels next to another region, for overlays.

        A pixel is a boundary pixel when one of its 4-neighbours has another
        label, so a boundary between two regions is marked on both sides.

        Returns
        -------
        edges : ndarray, shape (H, W), dtype bool
        """
        return label_boundaries(self.labels)

    def colored(self):
        """Visualisation with every pixel in its region's colour.

        Returns
        -------
        image : ndarray, shape (H, W, 3), dtype float32
        """
        palette = np.array([r.color for r in self.regions], dtype=np.float32)
        return palette[self.labels]

    def to_dict(self):
        """Metadata only: ``{"width", "height", "regions": [Region.to_dict(), ...]}``."""
        height, width = self.shape
        return {"width": int(width), "height": int(height),
                "regions": [r.to_dict() for r in self.regions]}

    # -- label images -----------------------------------------------------

    def to_label_png(self):
        """Encode the ids as a 16-bit grayscale PNG (pixel value = region id).

        Returns
        -------
        png : bytes
            Deterministic (no metadata, fixed compression level).
        """
        buffer = io.BytesIO()
        Image.fromarray(self.labels.astype(np.uint16)).save(buffer, format="PNG", compress_level=6)
        return buffer.getvalue()

    @classmethod
    def from_label_png(cls, data, *, shape=None, max_pixels=DEFAULT_MAX_PIXELS):
        """Read a label image.

        The bytes go through :mod:`painter.imageio`'s guarded decoder (format
        allow-list, pixel cap before decoding); only PNG is accepted.

        * Grayscale (8 or 16 bit): each value is a region; ids follow the
          values in increasing order, so a PNG written by
          :meth:`to_label_png` reads back unchanged.
        * Colour (RGB, palette): each distinct colour is a region; ids follow
          the colours' first appearance in raster order.

        Parameters
        ----------
        data : bytes
            The PNG file.
        shape : (int, int), optional
            Expected ``(H, W)``; a label image of another size is an error.
        max_pixels : int, optional
            Largest accepted ``width * height``.

        Returns
        -------
        region_map : RegionMap
            Regions named ``"region 1"``, ``"region 2"``, ... with palette
            colours.

        Raises
        ------
        RegionError
            Wrong size (naming both sizes) or more than :data:`MAX_REGIONS`
            distinct values.
        UnsupportedImageFormat, ImageTooLarge, ImageDecodeError
            From the guarded decoder, or not a PNG.
        """
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise RegionError(f"label image data must be bytes, got {type(data).__name__}")
        expected = None if shape is None else _check_shape(shape)
        with _open(bytes(data), max_pixels) as im:
            if im.format != "PNG":
                raise UnsupportedImageFormat(f"a label image must be a PNG, got {im.format}")
            if expected is not None and sorted(im.size) != sorted(expected):
                raise RegionError(_size_message(im.size, expected))
            gray = im.mode in _GRAY_MODES
            pixels = _decode(im)
        height, width = pixels.shape[:2]
        if expected is not None and (height, width) != expected:
            raise RegionError(_size_message((width, height), expected))
        if gray:
            _, inverse = np.unique(pixels[:, :, 0].ravel(), return_inverse=True)
            flat = inverse
        else:
            rgb = pixels.astype(np.int64)
            key = (rgb[:, :, 0] << 32) | (rgb[:, :, 1] << 16) | rgb[:, :, 2]
            flat = _first_appearance(key.ravel())
        labels = np.asarray(flat, dtype=np.int64).reshape(height, width)
        count = int(labels.max()) + 1
        if count > MAX_REGIONS:
            raise RegionError(f"the label image has {count} distinct values, more than the "
                              f"limit of {MAX_REGIONS} regions")
        return cls(labels.astype(np.int32), _default_regions(count))

    # -- constructors -----------------------------------------------------

    @classmethod
    def from_labels(cls, labels, *, names=None):
        """Build a region map from any integer label array.

        Parameters
        ----------
        labels : array_like, shape (H, W), integer or bool
            Arbitrary label values; equal values form one region.  Ids
            ``0 .. K-1`` follow the values in increasing order, so labels that
            are already contiguous keep their ids.
        names : sequence of str or mapping, optional
            Names in new-id order (length K), or a mapping from original
            label value to name (values it omits get the default name).
            Default names are ``"region 1"``, ``"region 2"``, ...

        Returns
        -------
        region_map : RegionMap
        """
        arr = np.asarray(labels)
        if arr.ndim != 2 or arr.size == 0:
            raise RegionError(f"labels must have shape (H, W) with H, W >= 1, got {arr.shape}")
        if not (np.issubdtype(arr.dtype, np.integer) or arr.dtype == np.bool_):
            raise RegionError(f"labels must be integers, got dtype {arr.dtype}")
        values, inverse = np.unique(arr.ravel(), return_inverse=True)
        count = len(values)
        if count > MAX_REGIONS:
            raise RegionError(f"{count} distinct labels is more than the limit of "
                              f"{MAX_REGIONS} regions")
        if names is None:
            region_names = None
        elif isinstance(names, Mapping):
            region_names = [names.get(v, _default_name(i))
                            for i, v in enumerate(values.tolist())]
        else:
            region_names = list(names)
            if len(region_names) != count:
                raise RegionError(f"names has {len(region_names)} entries but the labels "
                                  f"have {count} distinct values")
        regions = _default_regions(count, region_names)
        return cls(inverse.reshape(arr.shape).astype(np.int32), regions)

    @classmethod
    def from_shapes(cls, shapes, *, shape, base=None):
        """Rasterise drawn shapes into a region map, or over one.

        Parameters
        ----------
        shapes : sequence of dict
            Replayed in order, later shapes on top (see the module docstring
            for the JSON form):

            * ``{"type": "polygon" | "lasso", "points": [[x, y], ...]}``, at
              least 3 points, filled with ``cv2.fillPoly`` (no anti-aliasing;
              as OpenCV does, vertices snap to the nearest pixel centre and
              the pixels on the outline are included);
            * ``{"type": "brush", "points": [...], "radius": r}``: every
              pixel whose centre lies within ``r`` of the polyline through the
              points (a single point is a round dab);
            * ``{"type": "eraser", "points": [...], "radius": r}``: as a brush
              painting the background.

            Optional keys: ``"name"`` (of a new region) and ``"region"``
            (``"new"`` or the id of a region created earlier in the replay).
        shape : (int, int)
            ``(H, W)`` of the image.
        base : RegionMap, optional
            A map to draw over (an automatic segmentation, say), of ``shape``:
            its regions are ids ``0 .. K-1`` of the replay, with their names
            and colours, new shapes are cut out of them as new regions (or
            added to one of them with ``"region"``), and an eraser gives its
            pixels back to the regions of ``base``.  Not modified.

        Returns
        -------
        region_map : RegionMap
            Pixels no shape covers form region 0, ``"background"`` (with a
            ``base``: keep their region of ``base``); the other regions
            follow in order of creation, default names
            ``"region 1"``, ``"region 2"``, ...  Regions left without pixels
            (covered or erased) are dropped and the ids renumbered in order.

        Raises
        ------
        RegionError
            Naming the shape index and the problem: unknown type or key,
            a point outside the image, too few points, a bad radius or an
            unknown region id.
        """
        height, width = _check_shape(shape)
        if isinstance(shapes, (str, bytes, Mapping)) or not hasattr(shapes, "__iter__"):
            raise RegionError(f"shapes must be a list of shape objects, got {type(shapes).__name__}")
        if base is None:
            canvas = np.zeros((height, width), dtype=np.int32)
            names = ["background"]
            colors = [None]
        else:
            if not isinstance(base, RegionMap):
                raise RegionError(f"base must be a RegionMap, got {type(base).__name__}")
            if base.shape != (height, width):
                raise RegionError(f"base has shape {base.shape}, the image {(height, width)}")
            canvas = np.array(base.labels, dtype=np.int32, copy=True)
            names = [r.name for r in base.regions]
            colors = [r.color for r in base.regions]
        for index, item in enumerate(shapes):
            kind, points, radius, target, name = _parse_shape(index, item, width, height,
                                                              len(names))
            if kind == "eraser" and base is not None:
                erased = np.zeros((height, width), dtype=np.int32)
                _paint_capsules(erased, points, float(radius), np.int32(1))
                hit = erased.astype(bool)
                canvas[hit] = base.labels[hit]
                continue
            if target is None:
                target = len(names)
                names.append(name if name is not None else _default_name(target - 1))
                colors.append(None)
                if len(names) > MAX_REGIONS:
                    raise RegionError(f"shape {index}: more than {MAX_REGIONS} regions")
            if kind in ("polygon", "lasso"):
                vertices = np.floor(points + 0.5).astype(np.int32)
                cv2.fillPoly(canvas, [vertices], color=int(target), lineType=cv2.LINE_8)
            else:
                _paint_capsules(canvas, points, float(radius), np.int32(target))
        areas = np.bincount(canvas.ravel(), minlength=len(names))
        present = areas > 0
        new_ids = (np.cumsum(present) - 1).astype(np.int32)
        kept = [n for n, keep in zip(names, present.tolist()) if keep]
        regions = _default_regions(len(kept), kept)
        if base is not None:
            # Regions of the base keep their colours; new ones take the palette's.
            kept_colors = [c for c, keep in zip(colors, present.tolist()) if keep]
            regions = tuple(Region(r.id, r.name, c if c is not None else r.color)
                            for r, c in zip(regions, kept_colors))
        return cls(new_ids[canvas], regions)

    # -- editing ----------------------------------------------------------

    def merge(self, ids):
        """Merge regions into the smallest of their ids.

        Parameters
        ----------
        ids : iterable of int
            Region ids (at least one; duplicates are ignored).

        Returns
        -------
        region_map : RegionMap
            A new map: the merged region keeps the smallest id's name and
            colour, the other regions keep theirs, and ids are renumbered
            contiguously in their previous order.
        """
        if isinstance(ids, (str, bytes)) or not hasattr(ids, "__iter__"):
            raise RegionError(f"ids must be a list of region ids, got {ids!r}")
        checked = sorted({self._check_id(i) for i in ids})
        if not checked:
            raise RegionError("merge needs at least one region id")
        target = checked[0]
        mapping = np.arange(self.count, dtype=np.int64)
        mapping[checked] = target
        keep = np.ones(self.count, dtype=bool)
        keep[checked[1:]] = False
        new_ids = np.cumsum(keep) - 1
        mapping = new_ids[mapping].astype(np.int32)
        regions = tuple(Region(int(new_ids[r.id]), r.name, r.color)
                        for r in self.regions if keep[r.id])
        return RegionMap(mapping[self.labels], regions)

    def resized(self, shape, *, return_ids=False):
        """Resample the labels to another size with nearest-neighbour lookup.

        Pixel centres are mapped onto the source grid (:func:`resize_labels`),
        so an upscaled map keeps every region; a region that vanishes when
        downscaling is dropped and the others are renumbered in order (names
        and colours kept).

        Parameters
        ----------
        shape : (int, int)
            New ``(H, W)``.
        return_ids : bool, optional
            Also return, for every id of this map, its id in the resized map.

        Returns
        -------
        region_map : RegionMap
        new_ids : (K,) int64 ndarray
            Only with ``return_ids``: ``new_ids[old_id]`` is the region's id
            in ``region_map``, or -1 for a region that vanished; increasing
            over the regions that survive.
        """
        height, width = _check_shape(shape)
        if (height, width) == self.shape:
            return (self, np.arange(self.count)) if return_ids else self
        labels = resize_labels(self.labels, (height, width))
        present = np.bincount(labels.ravel(), minlength=self.count) > 0
        if present.all():
            resized, new_ids = RegionMap(labels, self.regions), np.arange(self.count)
        else:
            renumber = (np.cumsum(present) - 1).astype(np.int32)
            regions = tuple(Region(int(renumber[r.id]), r.name, r.color)
                            for r in self.regions if present[r.id])
            resized = RegionMap(renumber[labels], regions)
            new_ids = np.where(present, renumber, -1).astype(np.int64)
        return (resized, new_ids) if return_ids else resized


def label_boundaries(labels):
    """Pixels of a label image with a 4-neighbour of another label.

    Parameters
    ----------
    labels : (H, W) int ndarray
        Not modified.

    Returns
    -------
    edges : (H, W) bool ndarray
        A boundary between two labels is marked on both sides.
    """
    labels = np.asarray(labels)
    edges = np.zeros(labels.shape, dtype=bool)
    vertical = labels[1:, :] != labels[:-1, :]
    edges[1:, :] |= vertical
    edges[:-1, :] |= vertical
    horizontal = labels[:, 1:] != labels[:, :-1]
    edges[:, 1:] |= horizontal
    edges[:, :-1] |= horizontal
    return edges


def resize_labels(labels, shape):
    """Nearest-neighbour resampling of a label image, ids kept as they are.

    Each output pixel takes the label under its centre mapped onto the
    source grid (``row = floor((r + 0.5) H / H')``, likewise columns), the
    rule of :meth:`RegionMap.resized`.  Ids that no pixel keeps are simply
    absent (nothing is renumbered).

    Parameters
    ----------
    labels : (H, W) int ndarray
        Not modified.
    shape : (int, int)
        New ``(H', W')``.

    Returns
    -------
    (H', W') ndarray
        Of ``labels``' dtype; a copy when the shape is unchanged.

    Raises
    ------
    RegionError
        If ``labels`` is not a non-empty 2-D integer array or ``shape`` is
        not two positive integers.
    """
    labels = np.asarray(labels)
    if labels.ndim != 2 or labels.size == 0 or not np.issubdtype(labels.dtype, np.integer):
        raise RegionError(f"labels must be a non-empty (H, W) integer array, got "
                          f"{labels.dtype} array of shape {labels.shape}")
    height, width = _check_shape(shape)
    src_h, src_w = labels.shape
    rows = np.minimum(((np.arange(height) + 0.5) * src_h / height).astype(np.int64), src_h - 1)
    cols = np.minimum(((np.arange(width) + 0.5) * src_w / width).astype(np.int64), src_w - 1)
    return labels[rows[:, None], cols[None, :]]


def _size_message(got_wh, expected_hw):
    return (f"the label image is {got_wh[0]}x{got_wh[1]} pixels (width x height) but the "
            f"image is {expected_hw[1]}x{expected_hw[0]}")


def _first_appearance(flat):
    """Relabel a 1-D array to 0.. in order of first appearance."""
    _, first, inverse = np.unique(flat, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rank[inverse.ravel()]


def _parse_shape(index, item, width, height, n_regions):
    """Validate one shape dict; return (kind, points, radius, target, name)."""
    where = f"shape {index}"
    if not isinstance(item, Mapping):
        raise RegionError(f"{where}: must be an object, got {type(item).__name__}")
    kind = item.get("type")
    if kind not in _SHAPE_KEYS:
        raise RegionError(f"{where}: unknown type {kind!r}; expected one of "
                          f"{', '.join(SHAPE_TYPES)}")
    unknown = sorted(set(item) - _SHAPE_KEYS[kind], key=str)
    if unknown:
        raise RegionError(f"{where}: unknown key {unknown[0]!r} for a {kind}")
    try:
        points = np.asarray(item.get("points"), dtype=np.float64)
    except (TypeError, ValueError):
        raise RegionError(f"{where}: points must be a list of [x, y] numbers") from None
    if points.size == 0:
        points = points.reshape(0, 2)
    if points.ndim != 2 or points.shape[1] != 2:
        raise RegionError(f"{where}: points must be a list of [x, y] pairs")
    minimum = 3 if kind in ("polygon", "lasso") else 1
    if len(points) < minimum:
        raise RegionError(f"{where}: a {kind} needs at least {minimum} points, "
                          f"got {len(points)}")
    finite = np.isfinite(points).all(axis=1)
    inside = (finite & (points[:, 0] >= -0.5) & (points[:, 0] <= width - 0.5)
              & (points[:, 1] >= -0.5) & (points[:, 1] <= height - 0.5))
    if not inside.all():
        j = int(np.flatnonzero(~inside)[0])
        x, y = item["points"][j]
        raise RegionError(f"{where}: point {j} ({x}, {y}) lies outside the {width}x{height} "
                          f"image (x in [-0.5, {width - 0.5}], y in [-0.5, {height - 0.5}])")
    radius = None
    if kind in ("brush", "eraser"):
        radius = item.get("radius")
        if (isinstance(radius, bool) or not isinstance(radius, numbers.Real)
                or not math.isfinite(radius) or radius <= 0):
            raise RegionError(f"{where}: radius must be a positive number, got {radius!r}")
    name = item.get("name")
    if name is not None and (not isinstance(name, str) or not name.strip()):
        raise RegionError(f"{where}: name must be a non-empty string, got {name!r}")
    if kind == "eraser":
        return kind, points, radius, 0, None
    target = item.get("region", "new")
    if target == "new":
        target = None
    else:
        if isinstance(target, bool) or not isinstance(target, numbers.Integral):
            raise RegionError(f"{where}: region must be \"new\" or a region id, got {target!r}")
        if not 0 <= int(target) < n_regions:
            raise RegionError(f"{where}: unknown region id {int(target)}; ids so far are "
                              f"0 .. {n_regions - 1}")
        target = int(target)
    return kind, points, radius, target, name


@numba.njit(cache=True, nogil=True)
def _paint_capsules(canvas, points, radius, value):
    """Set every pixel whose centre is within ``radius`` of the polyline."""
    height, width = canvas.shape
    r2 = radius * radius
    n = points.shape[0]
    segments = max(n - 1, 1)
    for s in range(segments):
        ax, ay = points[s, 0], points[s, 1]
        if n > 1:
            bx, by = points[s + 1, 0], points[s + 1, 1]
        else:
            bx, by = ax, ay
        x0 = max(int(math.floor(min(ax, bx) - radius)), 0)
        x1 = min(int(math.ceil(max(ax, bx) + radius)), width - 1)
        y0 = max(int(math.floor(min(ay, by) - radius)), 0)
        y1 = min(int(math.ceil(max(ay, by) + radius)), height - 1)
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                px, py = x - ax, y - ay
                t = 0.0
                if length2 > 0.0:
                    t = min(max((px * dx + py * dy) / length2, 0.0), 1.0)
                ex, ey = px - t * dx, py - t * dy
                if ex * ex + ey * ey <= r2:
                    canvas[y, x] = value
