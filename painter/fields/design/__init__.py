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
engine's interface (the light azimuth, the hue cut).

Modules
-------
=================  ==========================================================
``elements``       :class:`DesignElement`, :class:`DesignError`, :data:`KINDS`,
                   the JSON form (:func:`elements_from_json`)
``tensors``        each element's pattern (eqs 4.9-4.14, :func:`element_tensor`)
                   and the numba kernel that adds them all at once
``compose``        :func:`design_field`: elements, regions and zero-field
                   regions composed with the image field
``singularities``  :func:`degenerate_points`: where the field's singularities
                   lie and their index
``scaling``        :func:`scale_elements`: a design on a resized image, and
                   found points back in the source's pixels
``preview``        :func:`design_preview`, :func:`preview_base`: the field at
                   preview size for live editing
=================  ==========================================================
"""

from .compose import design_field
from .elements import (
    DEFAULT_RADIUS,
    KINDS,
    SINGULAR_KINDS,
    DesignElement,
    DesignError,
    as_elements,
    elements_from_json,
    elements_to_json,
)
from .preview import design_preview, preview_base
from .scaling import points_to_source, scale_elements
from .singularities import degenerate_points
from .tensors import element_tensor

__all__ = ["DEFAULT_RADIUS", "KINDS", "SINGULAR_KINDS", "DesignElement", "DesignError",
           "as_elements", "degenerate_points", "design_field", "design_preview",
           "element_tensor", "elements_from_json", "elements_to_json", "points_to_source",
           "preview_base", "scale_elements"]
