"""Tensor field design: design elements, region-aware field composition, singularities.

Kagaya (seed 002, §4.2) lets users edit the tensor edge field that orients
the strokes by placing *design elements*, after Zhang, Hays & Turk,
"Interactive tensor field design and visualization on surfaces" (IEEE TVCG
2007).  Five elements add a degenerate point (wedge, trisector, node, center,
saddle); the regular element adds a straight flow.

Tensors are stored as in :mod:`painter.fields`: the symmetric traceless
tensor ``[[a, b], [b, -a]] = µ [[cos θ, sin θ], [sin θ, -cos θ]]`` is kept as
its components ``(a, b)`` and its major eigenvector points at angle ``θ/2``.

Coordinates and angles
----------------------
``x`` is the column and ``y`` the row, pixel centres at integers (the
convention of :mod:`painter.regions`).  Angles are measured from ``+x``
towards ``+y``, the convention of :meth:`painter.fields.tensor.EdgeField.angle`;
since rows grow downwards, a positive rotation turns a pattern *clockwise on
screen*.  An element's ``rotation`` is in degrees, like every angle of the
engine's interface (the light azimuth, the hue cut); the formulas below use
it in radians, ``α = rotation · π / 180``, converted in one place
(:func:`_element_tables`).

Element patterns (eqs 4.9-4.14)
-------------------------------
With ``(x, y) = p - p0`` expressed in the element's frame (rotated by
``-α``) and the weight ``w(p) = exp(-d |p - p0|²)``::

    wedge      (4.9)   [[x,  y], [ y, -x]]                          index +1/2
    trisector  (4.10)  [[x, -y], [-y, -x]]                          index -1/2
    node       (4.11)  [[x²-y², 2xy], [2xy, -(x²-y²)]]             index +1
    center     (4.12)  [[y²-x², -2xy], [-2xy, -(y²-x²)]]           index +1
    saddle     (4.13)  [[x²-y², -2xy], [-2xy, -(x²-y²)]]           index -1
    regular    (4.14)  µ [[cos θ, sin θ], [sin θ, -cos θ]], θ = 2α

The extracted thesis text lost the minus signs and matrix layout of eqs
4.9-4.13 (the wedge and the trisector both read "x y y x"; node, center
and saddle keep only their entries' monomials), so the signs above are
Zhang et al.'s basis tensor fields (2007, §4); they agree with every entry
the extraction kept and give the patterns and indices the thesis describes
(tested).  The
thesis' regular element takes a vector ``(V_x, V_y)`` with
``θ = 2 atan(V_y / V_x)`` and ``µ = |V|``; here the direction is the
element's ``rotation`` and ``µ`` its ``strength``.

Two deliberate departures from the raw formulas, both documented on
:func:`element_tensor`:

* the singular patterns are *normalised*: Zhang's polynomials have magnitude
  ``r`` (wedge, trisector) or ``r²`` (node, center, saddle), which depends on
  pixel units and vanishes at ``p0``, where the image field would then win
  and move the singularity.  We divide by that magnitude, so an element's
  magnitude is ``strength × w(p)`` (direction unchanged, 0 exactly at
  ``p0``);
* the rotation is applied as ``T'(p) = R T(R⁻¹ (p - p0)) Rᵀ``: the pattern
  turns rigidly about ``p0``, which adds ``2α`` to ``θ``.

Decay and radius
----------------
The decay ``d`` is in 1/pixel²; the user-facing *radius* ``ρ = 1/sqrt(d)``
is the distance at which the weight has fallen to ``exp(-1)``
(:attr:`DesignElement.radius`, :meth:`DesignElement.from_radius`).

Field composition
-----------------
:func:`design_field` follows Kagaya's ``computeedgefield`` pseudocode: every
region starts from the image-derived field or the zero field (the user's
choice per region), the elements assigned to a region are added inside it
(diffusion flag false: the region is kept fixed), and regions without
elements (flag true) receive their field from their neighbours by the bulk
Laplace solver :func:`painter.fields.diffusion.diffuse` on the two tensor components.

JSON form
---------
A design is a JSON list of objects::

    [{"kind": "center", "x": 120.0, "y": 80.5, "rotation": 0.0,
      "decay": 0.000625, "strength": 1.0, "region": null}, ...]

``kind``, ``x`` and ``y`` are required; ``rotation`` (degrees, default 0),
``strength`` (default 1), ``region`` (default null: the region containing the
element) and either ``decay`` or ``radius`` (pixels; default radius
:data:`DEFAULT_RADIUS`) are optional.
"""

from __future__ import annotations

import inspect
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, replace

import cv2
import numba
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import PainterError
from ..imageio import check_image
from ..regions.maps import MAX_REGIONS, RegionMap
from .diffusion import diffuse
from .lic import field_preview
from .tensor import EdgeField, edge_field

__all__ = ["DEFAULT_RADIUS", "KINDS", "SINGULAR_KINDS", "DesignElement", "DesignError",
           "degenerate_points", "design_field", "design_preview", "element_tensor",
           "elements_from_json", "elements_to_json", "preview_base"]

#: Design element types, in the thesis' order (Fig 4.4).
KINDS = ("wedge", "trisector", "node", "center", "saddle", "regular")
#: The element types that add a degenerate point.
SINGULAR_KINDS = KINDS[:5]
#: Radius (pixels) of an element whose JSON form gives neither decay nor radius.
DEFAULT_RADIUS = 40.0

# Weights below exp(-88) are below float32's smallest normal number: elements
# are evaluated only inside the box where d r² <= this.
_CUTOFF = 88.0
# Pixels of a fixed region whose field is below this fraction of the largest
# magnitude of all fixed regions are filled by diffusion instead of kept fixed
# (a zero-field region far from its elements would otherwise have no usable
# direction: the tracer stops where the magnitude is below 1e-9).
_FLOOR = 1e-6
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


def _number(value, name, prefix=""):
    field = _prefixed(prefix, name)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise DesignError(f"{field} must be a number, got {value!r}", field=field)
    value = float(value)
    if not math.isfinite(value):
        raise DesignError(f"{field} must be finite, got {value!r}", field=field)
    return value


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
            object.__setattr__(self, name, _number(getattr(self, name), name))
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
        radius = _number(radius, "radius")
        if radius <= 0:
            raise DesignError(f"radius must be > 0, got {radius!r}", field="radius")
        return cls(kind, x, y, rotation=rotation, decay=1.0 / radius ** 2, strength=strength,
                   region=region)

    def scaled(self, factor):
        """The element on an image resized by ``factor`` (position, radius scale).

        Pixel centres map as ``x' = (x + 0.5) factor - 0.5``; the radius is
        multiplied by ``factor`` (decay divided by ``factor²``).
        """
        factor = _number(factor, "factor")
        if factor <= 0:
            raise DesignError(f"factor must be > 0, got {factor!r}", field="factor")
        return replace(self, x=(self.x + 0.5) * factor - 0.5, y=(self.y + 0.5) * factor - 0.5,
                       decay=self.decay / factor ** 2)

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
        labels, count = _labels(regions, (height, width))
        return self._resolve((height, width), labels, count, prefix)

    def _resolve(self, shape, labels, count, prefix=""):
        height, width = shape
        for name, value, size in (("x", self.x, width), ("y", self.y, height)):
            if not -0.5 <= value <= size - 0.5:
                field = _prefixed(prefix, name)
                raise DesignError(f"{field} = {value!r} is outside the image "
                                  f"(-0.5 .. {size - 0.5})", field=field)
        if self.region is not None:
            if self.region >= count:
                field = _prefixed(prefix, "region")
                raise DesignError(f"{field}: unknown region id {self.region}; ids are "
                                  f"0 .. {count - 1}", field=field)
            return self.region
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
                radius = _number(data["radius"], "radius")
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


def _labels(regions, shape):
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


def _as_element(item, index):
    if isinstance(item, DesignElement):
        return item
    if isinstance(item, Mapping):
        return DesignElement.from_dict(item, prefix=f"elements[{index}].")
    raise DesignError(f"elements[{index}] must be a DesignElement or a dict, got "
                      f"{type(item).__name__}", field=f"elements[{index}]")


# -- element patterns ----------------------------------------------------------


# Singular patterns in polar form: with φ the angle of p - p0, the pattern
# of eqs 4.9-4.13 has θ = k φ (+ π for the center); turning it by α gives
# θ = k (φ - α) + 2α.
_ORDER = {"wedge": 1, "trisector": -1, "node": 2, "center": 2, "saddle": -2}


def _element_box(element, shape):
    """Row/column slices of the pixels where the element's weight is not negligible."""
    height, width = shape
    reach = min(math.sqrt(_CUTOFF / element.decay), 4.0 * (height + width))
    c0 = max(0, math.floor(element.x - reach))
    c1 = min(width, math.ceil(element.x + reach) + 1)
    r0 = max(0, math.floor(element.y - reach))
    r1 = min(height, math.ceil(element.y + reach) + 1)
    return slice(r0, max(r0, r1)), slice(c0, max(c0, c1))


def _element_tables(elements, regions, shape):
    """Per-element parameters and separable weight tables for :func:`_accumulate`.

    The Gaussian weight is separable, ``exp(-d r²) = exp(-d dx²) exp(-d dy²)``,
    so each element needs one row table and one column table.
    """
    height, width = shape
    n = len(elements)
    order = np.zeros(n, np.int64)
    params = np.zeros((n, 4), np.float64)           # x, y, cos(shift), sin(shift)
    boxes = np.zeros((n, 4), np.int64)              # r0, r1, c0, c1
    wx = np.zeros((n, width), np.float32)
    wy = np.zeros((n, height), np.float32)
    cols = np.arange(width, dtype=np.float64)
    rows = np.arange(height, dtype=np.float64)
    for j, e in enumerate(elements):
        k = _ORDER.get(e.kind, 0)
        alpha = math.radians(e.rotation)     # the one place degrees become radians
        # θ = k (φ - α) + 2α (+ π for the center); a regular element has θ = 2α.
        shift = (2 - k) * alpha + (math.pi if e.kind == "center" else 0.0)
        order[j] = k
        params[j] = (e.x, e.y, math.cos(shift), math.sin(shift))
        r, c = _element_box(e, shape)
        boxes[j] = (r.start, r.stop, c.start, c.stop)
        wx[j] = np.exp(-e.decay * (cols - e.x) ** 2)
        wy[j] = np.exp(-e.decay * (rows - e.y) ** 2) * e.strength
    return order, params, boxes, wx, wy, np.asarray(regions, np.int64)


@numba.njit(cache=True, nogil=True, parallel=True)
def _accumulate(tensor, labels, use_labels, order, params, boxes, wx, wy, regions):
    # Adds every element's weighted unit pattern to ``tensor`` (in place),
    # masked to its region when ``use_labels``; rows in parallel, one fused
    # pass with no temporaries.
    h = tensor.shape[0]
    n = order.shape[0]
    for r in numba.prange(h):
        for j in range(n):
            if r < boxes[j, 0] or r >= boxes[j, 1]:
                continue
            row_weight = wy[j, r]
            if row_weight == 0.0:
                continue
            k = order[j]
            x0 = params[j, 0]
            dy = r - params[j, 1]
            cs = params[j, 2]
            sn = params[j, 3]
            region = regions[j]
            for c in range(boxes[j, 2], boxes[j, 3]):
                if use_labels and labels[r, c] != region:
                    continue
                weight = row_weight * wx[j, c]
                if weight == 0.0:
                    continue
                if k == 0:
                    ca = 1.0
                    sa = 0.0
                else:
                    dx = c - x0
                    r2 = dx * dx + dy * dy
                    if r2 == 0.0:
                        continue                 # the degenerate point itself
                    if k == 1 or k == -1:
                        inv = 1.0 / math.sqrt(r2)    # (cos φ, sin φ)
                        ca = dx * inv
                        sa = dy * inv
                    else:
                        inv = 1.0 / r2               # (cos 2φ, sin 2φ)
                        ca = (dx * dx - dy * dy) * inv
                        sa = 2.0 * dx * dy * inv
                    if k < 0:
                        sa = -sa                     # θ = -|k| φ
                tensor[r, c, 0] += weight * (cs * ca - sn * sa)
                tensor[r, c, 1] += weight * (sn * ca + cs * sa)


def _add_elements(tensor, elements, regions, labels):
    """Add ``elements`` (masked to ``regions[j]`` when ``labels`` is given) to ``tensor``."""
    if not elements:
        return
    tables = _element_tables(elements, regions, tensor.shape[:2])
    use_labels = labels is not None
    lab = np.ascontiguousarray(labels, np.int32) if use_labels else np.zeros((1, 1), np.int32)
    _accumulate(tensor, lab, use_labels, *tables)


def element_tensor(element, shape):
    """Tensor components of one element's pattern over an image.

    The patterns are eqs 4.9-4.14 with Zhang et al.'s (2007) signs (see the
    module docstring): ``strength × exp(-d |p - p0|²)`` times the pattern
    tensor normalised to unit magnitude, turned rigidly by ``rotation``
    about ``p0``.  The magnitude is therefore ``strength`` at ``p0``'s
    neighbourhood and ``strength / e`` at the element's radius; the value at
    ``p0`` itself (a degenerate point, direction undefined) is 0.  The
    element is not masked to its region here (see :func:`design_field`).
    Evaluated by the fused numba kernel that :func:`design_field` uses for
    all its elements at once (separable Gaussian, no temporaries).

    Parameters
    ----------
    element : DesignElement
    shape : (int, int)
        ``(H, W)`` of the image.

    Returns
    -------
    (H, W, 2) float32 ndarray
        ``(µ cos θ, µ sin θ)`` per pixel; exactly 0 where
        ``d |p - p0|² > 88`` (below float32's normal range).
    """
    if not isinstance(element, DesignElement):
        raise DesignError(f"element must be a DesignElement, got {type(element).__name__}",
                          field="element")
    height, width = (int(s) for s in shape[:2])
    if height <= 0 or width <= 0:
        raise DesignError(f"shape must be positive, got {tuple(shape)!r}", field="shape")
    out = np.zeros((height, width, 2), np.float32)
    _add_elements(out, [element], [0], None)
    return out


# -- composition ---------------------------------------------------------------


def _image_scale(tensor, image_weight):
    """Factor that brings the 95th percentile of |T| to ``image_weight``."""
    if image_weight is None:
        return 1.0
    mag = np.sqrt(tensor[..., 0] ** 2 + tensor[..., 1] ** 2)
    step = max(1, int(math.sqrt(mag.size / 250_000)))
    sample = mag[::step, ::step]
    sample = sample[sample > 0]
    if sample.size == 0:
        return 1.0
    level = float(np.percentile(sample, 95))
    return image_weight / level if level > 0 else 1.0


def _region_mask(labels, count, ids, shape):
    """(H, W) bool: pixels whose region is in ``ids``."""
    if labels is None:
        return np.full(shape, 0 in ids, bool)
    table = np.zeros(count, bool)
    table[list(ids)] = True
    return table[labels]


def _compose(image_shape, resolved, labels, count, zero_regions, image_tensor, *,
             keep_image_field, iterations):
    height, width = image_shape
    tensor = np.zeros((height, width, 2), np.float32)
    if image_tensor is not None:
        if zero_regions:
            keep = _region_mask(labels, count, set(range(count)) - zero_regions, image_shape)
            np.copyto(tensor, image_tensor, where=keep[..., None])
        else:
            tensor[:] = image_tensor
    with_elements = {rid for _, rid in resolved}
    _add_elements(tensor, [e for e, _ in resolved], [rid for _, rid in resolved], labels)
    source_regions = set(with_elements)
    if keep_image_field or not source_regions:
        source_regions |= {i for i in range(count) if i not in zero_regions}
    source = _region_mask(labels, count, source_regions, image_shape)
    if not source.any():
        return tensor, source
    # Inside source regions, pixels whose field is negligible (far from the
    # elements of a zero-field region) are filled too.
    mag2 = tensor[..., 0] * tensor[..., 0] + tensor[..., 1] * tensor[..., 1]
    peak2 = float(mag2[source].max())
    fixed = source & (mag2 > (_FLOOR ** 2) * peak2) & (mag2 > 0)
    if fixed.all():
        return tensor, fixed
    if not fixed.any():
        return np.zeros_like(tensor), fixed
    filled = diffuse(tensor, fixed, iterations=iterations)
    np.copyto(filled, tensor, where=fixed[..., None])
    return filled.astype(np.float32, copy=False), fixed


def design_field(image, *, elements=(), regions=None, zero_field_regions=(), base=None,
                 image_weight=0.5, keep_image_field=False, diffusion_iterations=40,
                 **edge_field_kwargs):
    """The edge field of an image edited by design elements, region by region.

    Kagaya's ``computeedgefield`` (seed 002, §4.2): each region starts from
    the image-derived field (:func:`painter.fields.tensor.edge_field`, or ``base``)
    or from the zero field (regions in ``zero_field_regions``) and adds the
    weighted tensors of the elements assigned to it, masked to the region.
    Regions with elements are kept fixed; regions without elements receive
    the field of their neighbours by the bulk Laplace solver
    :func:`painter.fields.diffusion.diffuse` on the two tensor components (which,
    unlike diffusing vectors, creates no spurious singularities, Fig 4.2).

    Normalisation: the image field is scaled so that the 95th percentile of
    its magnitude equals ``image_weight`` (0.5), while an element has
    magnitude ``strength`` (1) at its centre and ``strength / e`` at its
    radius; an element of strength 1 therefore overrides even the strongest
    edges within about 0.8 radius and bends the field well beyond it where
    the image is flat.  The scale is relative, so the balance does not
    depend on the image's contrast or resolution (a preview and the
    full-size painting agree); on an image without any structure its faint
    noise is scaled up too (choose the zero field there).

    Details beyond the pseudocode:

    * If no region has elements, regions using the image field keep it and
      only zero-field regions are filled (the pseudocode would have no
      sources).  With ``keep_image_field=True`` element-free image-field
      regions always keep their own field (only element-free zero-field
      regions are filled).
    * Inside fixed regions, pixels whose magnitude is below 1e-6 of the
      largest magnitude of all fixed regions (a zero-field region far from
      its elements, where the Gaussian weight underflows) are filled by
      diffusion as well, so that every pixel but a degenerate point keeps a
      usable direction.
    * The image field is region-independent: it is computed (and
      propagated from its strong edges) over the whole image, then used
      inside the regions that take it.
    * Without ``regions`` the whole image is region 0: the elements add to
      the image (or zero) field everywhere.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].  Only its shape is used when ``base`` is given or
        every region uses the zero field.
    elements : sequence of DesignElement or dict, optional
        Dicts are parsed with :meth:`DesignElement.from_dict`.
    regions : RegionMap or (H, W) int ndarray, optional
        A label array may leave ids without pixels (e.g. a downscaled map).
    zero_field_regions : iterable of int, optional
        Regions starting from the zero field instead of the image field.
    base : EdgeField, optional
        Image-derived field to use instead of computing
        ``edge_field(image, **edge_field_kwargs)``.
    image_weight : float or None, optional
        Magnitude of the image field's 95th percentile after scaling; None
        uses the image field as it is.
    keep_image_field : bool, optional
        See above.
    diffusion_iterations : int, optional
        Jacobi sweeps per multigrid level of the propagation.
    **edge_field_kwargs
        Passed to :func:`painter.fields.tensor.edge_field` (not allowed with
        ``base``).

    Returns
    -------
    EdgeField
        ``tensor`` (H, W, 2) float32; ``strong`` (H, W) bool marks the pixels
        kept fixed (those not filled by diffusion).

    Raises
    ------
    DesignError
        (a ValueError) naming the field: bad elements (``elements[i].x``
        ...), unknown region ids (``zero_field_regions``), shapes that do not
        match (``regions``, ``base``), bad options.
    """
    image = check_image(image)
    labels, count = _labels(regions, image.shape[:2])
    return _design_field(image, elements, labels, count, zero_field_regions, base,
                         image_weight, keep_image_field, diffusion_iterations,
                         edge_field_kwargs)


def _resolve_elements(elements, shape, labels, count):
    if isinstance(elements, (str, bytes, Mapping)) or not hasattr(elements, "__iter__"):
        raise DesignError(f"elements must be a sequence, got {type(elements).__name__}",
                          field="elements")
    resolved = []
    for i, item in enumerate(elements):
        element = _as_element(item, i)
        resolved.append((element, element._resolve(shape, labels, count, f"elements[{i}].")))
    return resolved


def _region_set(ids, count, name):
    if isinstance(ids, (str, bytes)) or not hasattr(ids, "__iter__"):
        raise DesignError(f"{name} must be a collection of region ids", field=name)
    out = set()
    for rid in ids:
        if isinstance(rid, bool) or not isinstance(rid, numbers.Integral) or not 0 <= rid < count:
            raise DesignError(f"{name}: unknown region id {rid!r}; ids are 0 .. {count - 1}",
                              field=name)
        out.add(int(rid))
    return out


def _design_field(image, elements, labels, count, zero_field_regions, base, image_weight,
                  keep_image_field, diffusion_iterations, edge_field_kwargs, resolved=None):
    shape = image.shape[:2]
    if resolved is None:
        resolved = _resolve_elements(elements, shape, labels, count)
    zero = _region_set(zero_field_regions, count, "zero_field_regions")
    if image_weight is not None:
        image_weight = _number(image_weight, "image_weight")
        if image_weight <= 0:
            raise DesignError(f"image_weight must be > 0, got {image_weight!r}",
                              field="image_weight")
    if isinstance(diffusion_iterations, bool) or not isinstance(diffusion_iterations,
                                                                numbers.Integral) \
            or diffusion_iterations < 1:
        raise DesignError(f"diffusion_iterations must be an integer >= 1, got "
                          f"{diffusion_iterations!r}", field="diffusion_iterations")
    if base is not None and edge_field_kwargs:
        name = min(edge_field_kwargs)
        raise DesignError(f"edge_field option {name!r} given together with base", field=name)
    image_tensor = None
    if len(zero) < count:
        if base is not None:
            if not isinstance(base, EdgeField):
                raise DesignError(f"base must be an EdgeField, got {type(base).__name__}",
                                  field="base")
            if tuple(base.shape) != tuple(shape):
                raise DesignError(f"base field has shape {tuple(base.shape)}, expected "
                                  f"{tuple(shape)}", field="base")
            image_tensor = np.asarray(base.tensor, np.float32)
        else:
            image_tensor = edge_field(image, **edge_field_kwargs).tensor
        image_tensor = image_tensor * np.float32(_image_scale(image_tensor, image_weight))
    tensor, fixed = _compose(shape, resolved, labels, count, zero, image_tensor,
                             keep_image_field=bool(keep_image_field),
                             iterations=int(diffusion_iterations))
    return EdgeField(tensor=np.ascontiguousarray(tensor, np.float32), strong=fixed)


# -- degenerate points ---------------------------------------------------------


def _wrap(d):
    """Differences of angles in (-π, π], wrapped to (-π, π] (in place)."""
    two_pi = np.float32(2.0 * np.pi)
    d -= two_pi * (d > np.pi)
    d += two_pi * (d <= -np.pi)
    return d


def _windings(theta, valid):
    """Detections ``(x, y, winding)`` of the double angle θ.

    Every 2x2 cell whose four corners have a defined angle contributes the
    winding of θ around it (corners visited in the positive sense of the
    (x, y) frame: +x, +y, -x, -y); the wrapped differences along pixel
    edges are computed once and shared by the two cells of each edge.
    Every pixel with an undefined angle (magnitude 0, e.g. a placed
    element's centre) whose eight neighbours are all defined contributes the
    winding around that ring.  Cells touching such a pixel are skipped, so
    nothing is counted twice.
    """
    h, w = theta.shape
    xs, ys, ws = [], [], []
    two_pi = 2.0 * np.pi
    if h >= 2 and w >= 2:
        horizontal = _wrap(theta[:, 1:] - theta[:, :-1])     # (h, w-1): +x steps
        vertical = _wrap(theta[1:, :] - theta[:-1, :])       # (h-1, w): +y steps
        total = horizontal[:-1] + vertical[:, 1:] - horizontal[1:] - vertical[:, :-1]
        ok = valid[:-1, :-1] & valid[:-1, 1:] & valid[1:, 1:] & valid[1:, :-1]
        hit = ok & (np.abs(total) > np.pi)
        rows, cols = np.nonzero(hit)
        xs.append(cols + 0.5)
        ys.append(rows + 0.5)
        ws.append(np.rint(total[rows, cols] / two_pi).astype(np.int64))
    if h >= 3 and w >= 3:
        rows, cols = np.nonzero(~valid[1:-1, 1:-1])
        if rows.size:
            rows += 1
            cols += 1
            # Ring of the 8 neighbours in the same positive sense.
            ring = [(-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1)]
            angles = np.stack([theta[rows + dr, cols + dc] for dr, dc in ring])
            defined = np.stack([valid[rows + dr, cols + dc] for dr, dc in ring]).all(axis=0)
            total = _wrap(np.roll(angles, -1, axis=0) - angles).sum(axis=0)
            hit = defined & (np.abs(total) > np.pi)
            xs.append(cols[hit].astype(np.float64))
            ys.append(rows[hit].astype(np.float64))
            ws.append(np.rint(total[hit] / two_pi).astype(np.int64))
    if not xs:
        return np.zeros(0), np.zeros(0), np.zeros(0, np.int64)
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(ws)


def degenerate_points(field, *, min_separation=3):
    """Find and classify the degenerate points (singularities) of a tensor field.

    The tensor index of a degenerate point is half the winding number of the
    double angle θ (the angle of ``(a, b)``) around it, because the
    eigenvector turns by θ/2: a wedge has index +1/2, a trisector -1/2,
    nodes and centers +1, saddles -1.  Windings are summed around every 2x2
    pixel cell (angle differences wrapped to (-π, π]), and around the eight
    neighbours of pixels where the field vanishes; detections closer than
    ``min_separation`` pixels (chained, single linkage) are merged, their
    windings added and their positions averaged.  Merged detections whose
    windings cancel (a wedge-trisector pair) are dropped.  Pixels with a
    magnitude below 1e-7 of the field's largest count as vanishing (zero
    field areas have no isolated singularities and report none).

    Parameters
    ----------
    field : EdgeField or (H, W, 2) ndarray
    min_separation : float, optional
        Merge distance in pixels (0 merges nothing).

    Returns
    -------
    list of dict
        ``{"x": float, "y": float, "kind": "wedge" | "trisector" | "other",
        "index": float}``, sorted by ``(y, x)``; ``x``, ``y`` in pixels,
        ``index`` a multiple of 0.5.
    """
    tensor = field.tensor if isinstance(field, EdgeField) else np.asarray(field)
    if tensor.ndim != 3 or tensor.shape[2] != 2:
        raise DesignError(f"field must be an EdgeField or an (H, W, 2) array, got shape "
                          f"{tensor.shape}", field="field")
    min_separation = _number(min_separation, "min_separation")
    if min_separation < 0:
        raise DesignError(f"min_separation must be >= 0, got {min_separation!r}",
                          field="min_separation")
    a = np.asarray(tensor[..., 0], np.float32)
    b = np.asarray(tensor[..., 1], np.float32)
    mag2 = a * a + b * b
    peak2 = float(mag2.max()) if mag2.size else 0.0
    if not np.isfinite(peak2):
        raise DesignError("field must be finite", field="field")
    if peak2 <= 0:
        return []
    valid = mag2 > 1e-14 * peak2
    theta = np.arctan2(b, a)
    xs, ys, ws = _windings(theta, valid)
    if ws.size == 0:
        return []
    if min_separation > 0 and ws.size > 1:
        points = np.stack([xs, ys], axis=1)
        pairs = cKDTree(points).query_pairs(r=min_separation, output_type="ndarray")
        n = ws.size
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, group = connected_components(graph, directed=False)
    else:
        group = np.arange(ws.size)
    count = int(group.max()) + 1
    weight = np.abs(ws).astype(np.float64)
    total = np.bincount(group, weights=ws.astype(np.float64), minlength=count)
    norm = np.bincount(group, weights=weight, minlength=count)
    cx = np.bincount(group, weights=weight * xs, minlength=count) / norm
    cy = np.bincount(group, weights=weight * ys, minlength=count) / norm
    keep = np.flatnonzero(np.rint(total) != 0)
    keep = keep[np.lexsort((cx[keep], cy[keep]))]
    out = []
    for g in keep:
        index = float(total[g]) / 2.0
        kind = "wedge" if index == 0.5 else "trisector" if index == -0.5 else "other"
        out.append({"x": round(float(cx[g]), 3), "y": round(float(cy[g]), 3), "kind": kind,
                    "index": index})
    return out


# -- preview -------------------------------------------------------------------


def _preview_size(shape, max_size):
    if isinstance(max_size, bool) or not isinstance(max_size, numbers.Integral) or max_size < 1:
        raise DesignError(f"max_size must be a positive integer, got {max_size!r}",
                          field="max_size")
    height, width = shape
    factor = min(1.0, max_size / max(height, width))
    return (max(1, min(max_size, round(height * factor))),
            max(1, min(max_size, round(width * factor))))


def _scaled_edge_kwargs(edge_field_kwargs, scale):
    # As edge_field(scale=...): blur and threshold stay in full-size units.
    defaults = inspect.signature(edge_field).parameters
    out = dict(edge_field_kwargs)
    for name, power in (("sigma", 1.0), ("min_strength", -1.0)):
        out[name] = out.get(name, defaults[name].default) * scale ** power
    return out


def preview_base(image, *, max_size=512, **edge_field_kwargs):
    """The image-derived field at preview size, to cache across preview edits.

    Equivalent to what :func:`design_preview` computes when no ``base`` is
    given: :func:`painter.fields.tensor.edge_field` of the image reduced (area
    averaging) to the preview size, with ``sigma`` and ``min_strength``
    given in full-size pixels.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    max_size : int, optional
    **edge_field_kwargs
        Passed to :func:`painter.fields.tensor.edge_field`.

    Returns
    -------
    EdgeField
        Of shape ``(h, w)``, the preview size.
    """
    image = check_image(image)
    small_h, small_w = _preview_size(image.shape[:2], max_size)
    if (small_h, small_w) == image.shape[:2]:
        return edge_field(image, **edge_field_kwargs)
    scale = math.sqrt(small_w / image.shape[1] * small_h / image.shape[0])
    small = cv2.resize(image, (small_w, small_h), interpolation=cv2.INTER_AREA)
    return edge_field(small, **_scaled_edge_kwargs(edge_field_kwargs, scale))


def design_preview(image, *, elements=(), regions=None, zero_field_regions=(), base=None,
                   max_size=512, alpha=0.6, length=15, seed=0, min_separation=3,
                   image_weight=0.5, keep_image_field=False, diffusion_iterations=40,
                   **edge_field_kwargs):
    """Field preview for live editing: the designed field at preview size.

    The elements are validated against the full image (and their regions
    resolved there), then the image, region labels (nearest neighbour) and
    elements (position and radius, as :meth:`DesignElement.scaled`) are
    reduced so the longest side is at most ``max_size``;
    :func:`design_field` runs at that size and the result is drawn with
    :func:`painter.fields.lic.field_preview`.  For repeated previews of one image,
    pass ``base=preview_base(image, max_size=...)`` to skip recomputing the
    image field (about a quarter of the time).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    elements, regions, zero_field_regions, image_weight, keep_image_field,
    diffusion_iterations, **edge_field_kwargs
        As for :func:`design_field`, in full-image units.
    base : EdgeField, optional
        Image field of the full image (reduced here) or of the preview size
        (:func:`preview_base`, used as it is).
    max_size : int, optional
        Longest side of the preview.
    alpha, length, seed
        As for :func:`painter.fields.lic.field_preview`.
    min_separation : float, optional
        For :func:`degenerate_points`, in preview pixels.

    Returns
    -------
    preview : (h, w, 3) float32 ndarray
        RGB in [0, 1].
    singularities : list of dict
        :func:`degenerate_points` of the preview field, positions converted
        back to full-image pixels.
    """
    image = check_image(image)
    shape = image.shape[:2]
    labels, count = _labels(regions, shape)
    resolved = _resolve_elements(elements, shape, labels, count)
    small_h, small_w = _preview_size(shape, max_size)
    height, width = shape
    if base is not None and not isinstance(base, EdgeField):
        raise DesignError(f"base must be an EdgeField, got {type(base).__name__}", field="base")
    if (small_h, small_w) != (height, width):
        fx, fy = small_w / width, small_h / height
        small = cv2.resize(image, (small_w, small_h), interpolation=cv2.INTER_AREA)
        if labels is not None:
            labels = cv2.resize(np.ascontiguousarray(labels, np.int32), (small_w, small_h),
                                interpolation=cv2.INTER_NEAREST)
        scale = math.sqrt(fx * fy)
        resolved = [(replace(e, x=(e.x + 0.5) * fx - 0.5, y=(e.y + 0.5) * fy - 0.5,
                             decay=e.decay / scale ** 2), rid) for e, rid in resolved]
        if base is not None and tuple(base.shape) == tuple(shape):
            base = EdgeField(
                tensor=cv2.resize(base.tensor, (small_w, small_h), interpolation=cv2.INTER_AREA),
                strong=cv2.resize(base.strong.astype(np.uint8), (small_w, small_h),
                                  interpolation=cv2.INTER_NEAREST).astype(bool))
        elif base is None:
            edge_field_kwargs = _scaled_edge_kwargs(edge_field_kwargs, scale)
    else:
        fx = fy = 1.0
        small = image
    if base is not None and tuple(base.shape) != (small_h, small_w):
        raise DesignError(f"base field has shape {tuple(base.shape)}; expected the image's "
                          f"{tuple(shape)} or the preview's {(small_h, small_w)}", field="base")
    field = _design_field(small, None, labels, count, zero_field_regions, base, image_weight,
                          keep_image_field, diffusion_iterations, edge_field_kwargs,
                          resolved=resolved)
    preview = field_preview(small, field, max_size=max_size, alpha=alpha, length=length,
                            seed=seed)
    points = degenerate_points(field, min_separation=min_separation)
    for p in points:
        p["x"] = round((p["x"] + 0.5) / fx - 0.5, 3)
        p["y"] = round((p["y"] + 0.5) / fy - 0.5, 3)
    return preview, points
