"""The design element model: :class:`DesignElement`, its checks and its JSON form.

An element (seed 002 §4.2, Fig 4.4) is a kind, a position ``p0 = (x, y)``
in pixels (x = column, y = row, pixel centres at integers), a rotation in
degrees, a decay, a strength and optionally the region it acts in.  Its
pattern is :func:`painter.fields.design.tensors.element_tensor`.

Decay and radius
----------------
The decay ``d`` is in 1/pixel²; the user-facing *radius* ``ρ = 1/sqrt(d)``
is the distance at which the weight has fallen to ``exp(-1)``
(:attr:`DesignElement.radius`, :meth:`DesignElement.from_radius`).

JSON form
---------
A design is a JSON list of objects::

    [{"kind": "center", "x": 120.0, "y": 80.5, "rotation": 0.0,
      "decay": 0.000625, "strength": 1.0, "region": null}, ...]

``kind``, ``x`` and ``y`` are required; ``rotation`` (degrees, default 0),
``strength`` (default 1), ``region`` (default null: the region containing the
element) and either ``decay`` or ``radius`` (pixels; default radius
:data:`DEFAULT_RADIUS`) are optional.

The other modules of :mod:`painter.fields.design` and :mod:`painter.studio`
share :func:`check_number`, :func:`check_region_id`, :func:`region_labels`,
:func:`as_element` and :func:`resolve_elements` (not re-exported by the
package).  An element on a resized image is
:func:`painter.fields.design.scale_elements`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...errors import PainterError
from ...regions.maps import MAX_REGIONS, RegionMap

__all__ = ["DEFAULT_RADIUS", "KINDS", "SINGULAR_KINDS", "DesignElement", "DesignError",
           "as_elements", "elements_from_json", "elements_to_json"]

#: Design element types, in the thesis' order (Fig 4.4).
KINDS = ("wedge", "trisector", "node", "center", "saddle", "regular")
#: The element types that add a degenerate point.
SINGULAR_KINDS = KINDS[:5]
#: Radius (pixels) of an element whose JSON form gives neither decay nor radius.
DEFAULT_RADIUS = 40.0

_FIELDS = ("kind", "x", "y", "rotation", "decay", "strength", "region")


class DesignError(PainterError, ValueError):
    """A design element or design option that is not valid.

    Attributes
    ----------
    field : str or None
        Name of the offending field, e.g. ``"x"`` or ``"elements[2].region"``.
    """

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


def _prefixed(prefix, name):
    return f"{prefix}{name}" if prefix else name


def check_number(value, name, prefix=""):
    """``value`` as a finite float, or a DesignError naming ``prefix + name``."""
    field = _prefixed(prefix, name)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise DesignError(f"{field} must be a number, got {value!r}", field=field)
    value = float(value)
    if not math.isfinite(value):
        raise DesignError(f"{field} must be finite, got {value!r}", field=field)
    return value


def check_region_id(value, count, name):
    """``value`` as a region id ``0 .. count - 1``, or a DesignError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) \
            or not 0 <= value < count:
        raise DesignError(f"{name}: unknown region id {value!r}; ids are 0 .. {count - 1}",
                          field=name)
    return int(value)


@dataclass(frozen=True)
class DesignElement:
    """One design element (seed 002 §4.2, Fig 4.4).

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    x, y : float
        Position ``p0`` in pixels (x = column, y = row).
    rotation : float
        Degrees, from +x towards +y (clockwise on screen).  For ``regular``
        it is the flow direction; singular patterns turn rigidly about p0
        (node and center are rotation invariant).
    decay : float
        ``d`` > 0 in 1/pixel²: the weight is ``exp(-d |p - p0|²)``.
    strength : float
        > 0, multiplies the magnitude µ.
    region : int or None
        Region the element acts in; None means the region containing
        ``(x, y)``.

    Raises
    ------
    DesignError
        (a ValueError) naming the field: unknown kind, non-finite numbers,
        decay or strength not positive, region not a non-negative integer.
        Position and region existence depend on the image and are checked by
        :meth:`validate`.
    """

    kind: str
    x: float
    y: float
    rotation: float = 0.0
    decay: float = 1.0 / DEFAULT_RADIUS ** 2
    strength: float = 1.0
    region: int | None = None

    def __post_init__(self):
        if not isinstance(self.kind, str) or self.kind not in KINDS:
            raise DesignError(f"kind must be one of {', '.join(KINDS)}; got {self.kind!r}",
                              field="kind")
        for name in ("x", "y", "rotation", "decay", "strength"):
            object.__setattr__(self, name, check_number(getattr(self, name), name))
        for name in ("decay", "strength"):
            if getattr(self, name) <= 0:
                raise DesignError(f"{name} must be > 0, got {getattr(self, name)!r}", field=name)
        region = self.region
        if region is not None:
            if isinstance(region, bool) or not isinstance(region, numbers.Integral):
                raise DesignError(f"region must be an integer id or None, got {region!r}",
                                  field="region")
            if region < 0:
                raise DesignError(f"region must be >= 0, got {region!r}", field="region")
            object.__setattr__(self, "region", int(region))

    # -- radius -----------------------------------------------------------

    @property
    def radius(self):
        """Distance (pixels) at which the weight falls to ``exp(-1)``: ``1/sqrt(decay)``."""
        return 1.0 / math.sqrt(self.decay)

    @classmethod
    def from_radius(cls, kind, x, y, radius, *, rotation=0.0, strength=1.0, region=None):
        """Build an element from a radius in pixels instead of a decay (``d = 1/radius²``)."""
        radius = check_number(radius, "radius")
        if radius <= 0:
            raise DesignError(f"radius must be > 0, got {radius!r}", field="radius")
        return cls(kind, x, y, rotation=rotation, decay=1.0 / radius ** 2, strength=strength,
                   region=region)

    # -- validation against an image ----------------------------------------

    def validate(self, shape, regions=None, *, prefix=""):
        """Check the element against an image and return its region id.

        Parameters
        ----------
        shape : (int, int)
            ``(H, W)`` of the image.  The position must satisfy
            ``-0.5 <= x <= W - 0.5`` and ``-0.5 <= y <= H - 0.5``.
        regions : RegionMap or (H, W) int ndarray, optional
            Without regions the whole image is region 0.
        prefix : str, optional
            Prepended to the field names in error messages
            (``"elements[3]."``).

        Returns
        -------
        int
            The region the element acts in.

        Raises
        ------
        DesignError
            Naming ``x``, ``y`` or ``region``.
        """
        height, width = (int(s) for s in shape[:2])
        labels, count = region_labels(regions, (height, width))
        return self._resolve((height, width), labels, count, prefix)

    def _resolve(self, shape, labels, count, prefix=""):
        height, width = shape
        for name, value, size in (("x", self.x, width), ("y", self.y, height)):
            if not -0.5 <= value <= size - 0.5:
                field = _prefixed(prefix, name)
                raise DesignError(f"{field} = {value!r} is outside the image "
                                  f"(-0.5 .. {size - 0.5})", field=field)
        if self.region is not None:
            return check_region_id(self.region, count, _prefixed(prefix, "region"))
        if labels is None:
            return 0
        col = min(max(math.floor(self.x + 0.5), 0), width - 1)
        row = min(max(math.floor(self.y + 0.5), 0), height - 1)
        return int(labels[row, col])

    # -- JSON ----------------------------------------------------------------

    def to_dict(self):
        """JSON-compatible dict (see the module docstring); floats round-trip exactly."""
        return {"kind": self.kind, "x": self.x, "y": self.y, "rotation": self.rotation,
                "decay": self.decay, "strength": self.strength, "region": self.region}

    @classmethod
    def from_dict(cls, data, *, shape=None, regions=None, prefix=""):
        """Build (and, given ``shape``, validate) an element from its JSON form.

        Parameters
        ----------
        data : dict
            ``kind``, ``x``, ``y`` required; ``rotation``, ``strength``,
            ``region`` and one of ``decay`` / ``radius`` optional.  Unknown
            keys are an error.
        shape : (int, int), optional
            If given, the position (and region) are checked with
            :meth:`validate`.
        regions : RegionMap or (H, W) int ndarray, optional
        prefix : str, optional
            Prepended to field names in error messages.

        Raises
        ------
        DesignError
            Naming the offending field.
        """
        if not isinstance(data, Mapping):
            field = prefix.rstrip(".") or None
            raise DesignError(f"{field or 'element'} must be an object, got "
                              f"{type(data).__name__}", field=field)
        unknown = sorted(set(data) - set(_FIELDS) - {"radius"}, key=str)
        if unknown:
            field = _prefixed(prefix, unknown[0])
            raise DesignError(f"unknown design element field {field!r}", field=field)
        for name in ("kind", "x", "y"):
            if name not in data:
                field = _prefixed(prefix, name)
                raise DesignError(f"{field} is required", field=field)
        if "decay" in data and "radius" in data:
            field = _prefixed(prefix, "radius")
            raise DesignError(f"give either decay or radius, not both ({field})", field=field)
        kwargs = {k: data[k] for k in ("rotation", "decay", "strength", "region") if k in data}
        try:
            if "radius" in data:
                radius = check_number(data["radius"], "radius")
                if radius <= 0:
                    raise DesignError(f"radius must be > 0, got {radius!r}", field="radius")
                kwargs["decay"] = 1.0 / radius ** 2
            element = cls(data["kind"], data["x"], data["y"], **kwargs)
        except DesignError as exc:
            field = _prefixed(prefix, exc.field)
            message = str(exc)
            if prefix and not message.startswith(prefix):
                message = f"{prefix}{message}"
            raise DesignError(message, field=field) from None
        if shape is not None:
            element.validate(shape, regions, prefix=prefix)
        return element


def elements_from_json(data, *, shape=None, regions=None):
    """Parse a JSON list of design elements.

    Parameters
    ----------
    data : list of dict
    shape : (int, int), optional
        Image ``(H, W)``; if given, positions and regions are validated.
    regions : RegionMap or (H, W) int ndarray, optional

    Returns
    -------
    tuple of DesignElement

    Raises
    ------
    DesignError
        Field names are prefixed with the element's index,
        e.g. ``"elements[1].x"``.
    """
    if isinstance(data, (str, bytes, Mapping)) or not hasattr(data, "__iter__"):
        raise DesignError(f"elements must be a list, got {type(data).__name__}",
                          field="elements")
    return tuple(DesignElement.from_dict(item, shape=shape, regions=regions,
                                         prefix=f"elements[{i}].")
                 for i, item in enumerate(data))


def elements_to_json(elements):
    """The JSON list form of a sequence of elements (inverse of :func:`elements_from_json`)."""
    return [e.to_dict() for e in elements]


def region_labels(regions, shape):
    """(labels or None, region count) of ``regions`` checked against ``shape``."""
    if regions is None:
        return None, 1
    if isinstance(regions, RegionMap):
        labels, count = regions.labels, regions.count
    else:
        labels = np.asarray(regions)
        if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
            raise DesignError(f"regions must be a RegionMap or an (H, W) integer label "
                              f"array, got {labels.dtype} array of shape {labels.shape}",
                              field="regions")
        if labels.size and labels.min() < 0:
            raise DesignError("region labels must be >= 0", field="regions")
        count = int(labels.max()) + 1 if labels.size else 0
        if count > MAX_REGIONS:
            raise DesignError(f"region labels must be below {MAX_REGIONS}, got {count - 1}",
                              field="regions")
    if tuple(labels.shape) != tuple(shape[:2]):
        raise DesignError(f"regions have shape {labels.shape}, expected {tuple(shape[:2])}",
                          field="regions")
    return labels, count


def as_element(item, index):
    """``item`` (a DesignElement or its dict) as a DesignElement; ``index`` names it."""
    if isinstance(item, DesignElement):
        return item
    if isinstance(item, Mapping):
        return DesignElement.from_dict(item, prefix=f"elements[{index}].")
    raise DesignError(f"elements[{index}] must be a DesignElement or a dict, got "
                      f"{type(item).__name__}", field=f"elements[{index}]")


def as_elements(elements):
    """A sequence of design elements or their dicts, as a list of DesignElement.

    Parameters
    ----------
    elements : sequence of DesignElement or dict
        Dicts are parsed with :meth:`DesignElement.from_dict` (not checked
        against an image).

    Returns
    -------
    list of DesignElement

    Raises
    ------
    DesignError
        Naming ``elements`` (not a sequence) or the element
        (``elements[2].decay``).
    """
    return list(_parsed(elements))


def resolve_elements(elements, shape, labels, count):
    """``[(element, region id), ...]`` of ``elements`` checked against an image
    of ``shape`` with ``labels`` (:func:`region_labels`), one after the other."""
    return [(element, element._resolve(shape, labels, count, f"elements[{i}]."))
            for i, element in enumerate(_parsed(elements))]


def _parsed(elements):
    """The elements parsed one by one as they are iterated (after checking that
    ``elements`` is a sequence)."""
    if isinstance(elements, (str, bytes, Mapping)) or not hasattr(elements, "__iter__"):
        raise DesignError(f"elements must be a sequence, got {type(elements).__name__}",
                          field="elements")
    return (as_element(item, i) for i, item in enumerate(elements))
