"""Designed paintings and their previews, at any working size.

The studio lets a user give regions of a photo styles of their own
(:func:`painter.style.propagation.propagate_styles`) and place design elements that
edit the stroke field (:func:`painter.fields.design.design_field`), all in the
photo's own pixels.  It previews at one size and paints at another, so every
input is taken to the working size here, by one set of rules that a preview
and a painting of the same size share:

* the working size is the one :func:`painter.imageio.resize_to_max` gives
  (:func:`work_shape`, which is :func:`painter.imageio.resized_shape`);
* region labels are resampled by :meth:`painter.regions.maps.RegionMap.resized`;
  a region too small to survive is dropped together with its style, its
  elements and its zero-field flag, and the others are renumbered;
* design elements are scaled, and singularities found at the working size
  mapped back, by :func:`painter.fields.design.scale_elements` and
  :func:`~painter.fields.design.points_to_source` (which
  :func:`painter.fields.design.design_preview` uses too).

=======================  ===============================================
:func:`work_shape`       the size an image is painted or previewed at
:func:`resample_design`  regions, region styles, elements at a size
:func:`painting_style`   the style (or propagated style map) to paint with
:func:`style_map_preview`  one propagated parameter as a colour map
:func:`field_preview`    the designed field over the photo, singularities
:func:`field_report`     the same, with how much the design turns the field
:func:`designed_field`   the designed field at a working size, for any painter
:func:`paint_designed`   a painting with region styles and a designed field
=======================  ===============================================

Example
-------
>>> work_shape((300, 451), 200)
(133, 200)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .fields.design import (
    DesignError,
    as_elements,
    degenerate_points,
    design_field,
    points_to_source,
    scale_elements,
)
from .fields.design.elements import check_region_id
from .fields.lic import field_preview as lic_preview
from .fields.tensor import edge_field
from .imageio import check_image, check_shape, resize_to_max, resized_shape
from .painters.layered.painter import paint
from .regions.maps import RegionMap
from .style.parameters import Style
from .style.propagation import StyleMap, propagate_styles

__all__ = ["work_shape", "ResampledDesign", "resample_design",
           "painting_style", "style_map_preview", "field_preview", "field_report",
           "FieldReport", "designed_field", "paint_designed", "IMAGE_WEIGHT"]


#: The ``(H, W)`` an image of ``shape`` is painted or previewed at for a
#: ``max_size``: what :func:`painter.imageio.resize_to_max` gives it.
work_shape = resized_shape


@dataclass(frozen=True)
class ResampledDesign:
    """Region styles and field design at a working size (see :func:`resample_design`).

    Attributes
    ----------
    shape : (int, int)
        ``(H, W)`` of the working size.
    labels : (H, W) int32 ndarray or None
        Region labels, ids ``0 .. K-1`` (renumbered after the resize).
    region_styles : dict of int to Style
        Styles of the regions that have one, by their id in ``labels``.
    elements : tuple of DesignElement
        Scaled, each with the id of its region in ``labels`` when there are
        regions.
    zero_field_regions : tuple of int
        Ids in ``labels`` (or ``(0,)`` for the whole image without regions).
    """

    shape: tuple
    labels: np.ndarray | None
    region_styles: dict
    elements: tuple
    zero_field_regions: tuple


def resample_design(source_shape, shape, *, regions=None, region_styles=None, elements=(),
                    zero_field_regions=()):
    """Take a design made on an image of ``source_shape`` to ``shape``.

    Every preview and painting of this module goes through here, so the same
    working size sees the same regions, styles and element geometry.

    Parameters
    ----------
    source_shape : (int, int)
        ``(H, W)`` of the image the design was made on.
    shape : (int, int)
        ``(H, W)`` of the working size.
    regions : RegionMap, optional
        At ``source_shape``; without it the whole image is region 0.
    region_styles : mapping of int to Style, optional
        Region id -> style, ids of ``regions``.
    elements : sequence of DesignElement or dict, optional
        In the pixels of the source image.  An element without a region acts
        in the region under its centre in the source image.
    zero_field_regions : iterable of int, optional
        Regions starting from the zero field instead of the image field.

    Returns
    -------
    ResampledDesign

    Raises
    ------
    DesignError
        (a ValueError) naming the field: an element outside the image,
        unknown region ids, a region map of another size.
    """
    source_shape = check_shape(source_shape, "source_shape")
    shape = check_shape(shape, "shape")
    elements = as_elements(elements)
    count = 1
    if regions is not None:
        if not isinstance(regions, RegionMap):
            raise DesignError(f"regions must be a RegionMap, got {type(regions).__name__}",
                              field="regions")
        if tuple(regions.shape) != source_shape:
            raise DesignError(f"regions have shape {tuple(regions.shape)}, the image "
                              f"{source_shape}", field="regions")
        count = regions.count
    # Resolve each element's region in the image it was placed on.
    elements = [replace(e, region=e.validate(source_shape, regions, prefix=f"elements[{i}]."))
                if regions is not None else _checked(e, source_shape, i)
                for i, e in enumerate(elements)]
    styles = {check_region_id(k, count, "region_styles"): s
              for k, s in dict(region_styles or {}).items()}
    for rid, style in styles.items():
        if not isinstance(style, Style):
            raise DesignError(f"region_styles[{rid}] must be a Style, got "
                              f"{type(style).__name__}", field=f"region_styles.{rid}")
    zero = sorted({check_region_id(rid, count, "zero_field_regions") for rid in zero_field_regions})
    scaled = scale_elements(elements, source_shape, shape)
    if regions is None:
        return ResampledDesign(shape, None, styles, tuple(scaled), tuple(zero))
    resized, new_id = regions.resized(shape, return_ids=True)
    return ResampledDesign(
        shape, resized.labels,
        {int(new_id[rid]): s for rid, s in sorted(styles.items()) if new_id[rid] >= 0},
        tuple(replace(e, region=int(new_id[e.region])) for e in scaled
              if new_id[e.region] >= 0),
        tuple(int(new_id[rid]) for rid in zero if new_id[rid] >= 0))


def painting_style(design, style, *, feather=0):
    """What to paint ``design`` with: ``style``, or the region styles propagated.

    Parameters
    ----------
    design : ResampledDesign
    style : Style
        The painting's own style, used everywhere when no region with a
        style survived the resize (or none was given).
    feather : int, optional
        Blend width in pixels across region borders (see
        :func:`painter.style.propagation.propagate_styles`).

    Returns
    -------
    Style or StyleMap
    """
    if not isinstance(style, Style):
        raise ValueError(f"style must be a painter.Style, got {type(style).__name__}")
    if design.labels is None or not design.region_styles:
        return style
    return propagate_styles(design.labels, design.region_styles, feather=feather)


def style_map_preview(style, param, shape, *, regions=None, region_styles=None, feather=0):
    """One parameter of the style a painting of ``shape`` would be painted with.

    Parameters
    ----------
    style : Style
        The painting's own style (see :func:`painting_style`).
    param : str
        A :class:`Style` field.
    shape : (int, int)
        ``(H, W)`` of the preview (the painting's working size).
    regions : RegionMap, optional
        At the source image's size.
    region_styles : mapping of int to Style, optional
    feather : int, optional
        Blend width in pixels (at ``shape``) across region borders.

    Returns
    -------
    image : (H, W, 3) float32 ndarray
        The parameter colour-mapped (:meth:`StyleMap.preview`).
    lo, hi : float
        The range shown.
    """
    shape = check_shape(shape, "shape")
    source = shape if regions is None else tuple(regions.shape)
    design = resample_design(source, shape, regions=regions, region_styles=region_styles)
    chosen = painting_style(design, style, feather=feather)
    if isinstance(chosen, Style):
        chosen = StyleMap.uniform(chosen, shape)
    return chosen.preview(param)


#: The weight of the photo's own field against the elements' (design_field's
#: ``image_weight``: the 95th percentile of its magnitude; an element has 1 at
#: its centre).
IMAGE_WEIGHT = 0.5
#: Directions that differ by more than this (degrees) count as changed by the design.
_CHANGED_DEGREES = 20.0
#: A designed singularity within this many preview pixels of one of the photo's
#: own (of the same kind) is the photo's.
_SAME_POINT = 4.0


def _field(pixels, design, *, image_weight=IMAGE_WEIGHT, base=None):
    """The designed field of ``pixels`` (at ``design.shape``): what previews show
    and paintings paint with."""
    return design_field(pixels, elements=design.elements, regions=design.labels,
                        zero_field_regions=design.zero_field_regions, base=base,
                        image_weight=image_weight)


@dataclass(frozen=True)
class FieldReport:
    """What :func:`field_report` finds about a designed field.

    Attributes
    ----------
    preview : (h, w, 3) float32 ndarray
        The field drawn over the photo (LIC), RGB in [0, 1].
    singularities : list of dict
        The field's degenerate points (:func:`painter.fields.design.degenerate_points`)
        in the pixels of the source photo, each with ``"source"``:
        ``"photo"`` when the photo's own field has one of the same kind there,
        else ``"design"`` (made by the elements or the zero field).
    changed : float
        The fraction of the picture whose stroke direction the design turns
        by more than 20° from the photo's own field (0 without a design).
    """

    preview: np.ndarray
    singularities: list
    changed: float


def _orientation_change(designed, photo):
    """Fraction of pixels where two tensor fields' directions differ by > 20°."""
    a, b = designed.tensor, photo.tensor
    dot = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]
    norm = np.hypot(a[..., 0], a[..., 1]) * np.hypot(b[..., 0], b[..., 1])
    valid = norm > 0
    if not valid.any():
        return 0.0
    # The tensors hold the doubled angle: a turn of d degrees is 2d between them.
    limit = np.cos(np.radians(2 * _CHANGED_DEGREES))
    return float(np.mean(dot[valid] < limit * norm[valid]))


def _tag_sources(points, photo_points):
    """Each designed singularity tagged "photo" or "design" (see :class:`FieldReport`)."""
    out = []
    for p in points:
        own = any(q["kind"] == p["kind"] and math.hypot(q["x"] - p["x"], q["y"] - p["y"])
                  <= _SAME_POINT for q in photo_points)
        out.append({**p, "source": "photo" if own else "design"})
    return out


def field_report(image, *, max_size=512, regions=None, elements=(), zero_field_regions=(),
                 image_weight=IMAGE_WEIGHT):
    """The designed stroke field drawn over the photo, its singularities and how
    much the design changes.

    The field is the one a painting of ``image`` at ``max_size`` paints with
    (:func:`paint_designed`); it is compared with the photo's own field
    (:func:`painter.fields.tensor.edge_field` of the same reduced photo) to
    tell the design's singularities from the photo's and to measure how much
    of the picture the design turns.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        The photo at its own size; elements and regions are in its pixels.
    max_size : int, optional
        Longest side of the preview.
    regions, elements, zero_field_regions
        As for :func:`resample_design`.
    image_weight : float, optional
        Weight of the photo's own field against the elements (> 0; see
        :func:`painter.fields.design.design_field`).

    Returns
    -------
    FieldReport
    """
    image = check_image(image)
    small = resize_to_max(image, max_size)
    design = resample_design(image.shape[:2], small.shape[:2], regions=regions,
                             elements=elements, zero_field_regions=zero_field_regions)
    photo = edge_field(small)
    field = _field(small, design, image_weight=image_weight, base=photo)
    preview = lic_preview(small, field, max_size=max_size)
    points = degenerate_points(field, min_separation=3)
    changed = 0.0
    if design.elements or design.zero_field_regions:
        points = _tag_sources(points, degenerate_points(photo, min_separation=3))
        changed = _orientation_change(field, photo)
    else:
        points = [{**p, "source": "photo"} for p in points]
    return FieldReport(preview, points_to_source(points, image.shape[:2], small.shape[:2]),
                       changed)


def field_preview(image, *, max_size=512, regions=None, elements=(), zero_field_regions=(),
                  image_weight=IMAGE_WEIGHT):
    """The designed stroke field drawn over the photo (LIC), and its singularities.

    :func:`field_report` without the comparison's figure.

    Returns
    -------
    preview : (h, w, 3) float32 ndarray
        RGB in [0, 1].
    singularities : list of dict
        The field's degenerate points in the pixels of ``image``, each with
        its ``"source"`` (see :class:`FieldReport`).
    """
    report = field_report(image, max_size=max_size, regions=regions, elements=elements,
                          zero_field_regions=zero_field_regions, image_weight=image_weight)
    return report.preview, report.singularities


def designed_field(pixels, source_shape, *, elements=(), zero_field_regions=(),
                   image_weight=IMAGE_WEIGHT):
    """The designed field a painter with the ``field`` option follows.

    The same field :func:`field_preview` shows and :func:`paint_designed`
    paints with (without regions: the whole picture is region 0), for the
    painters of the registry that take a ``field`` but no regions.

    Parameters
    ----------
    pixels : (H, W, 3) float32 ndarray
        The photo at the working size.
    source_shape : (int, int)
        ``(H, W)`` of the photo the design was made on.
    elements, zero_field_regions
        As for :func:`resample_design`, in the pixels of the source photo.
    image_weight : float, optional
        Weight of the photo's own field against the elements (> 0).

    Returns
    -------
    EdgeField or None
        None when there is nothing to design (no element, no zero-field
        region): the painter then uses its own field.
    """
    pixels = check_image(pixels)
    design = resample_design(source_shape, pixels.shape[:2], elements=elements,
                             zero_field_regions=zero_field_regions)
    if not (design.elements or design.zero_field_regions):
        return None
    return _field(pixels, design, image_weight=image_weight)


def paint_designed(image, style, *, seed, max_size=None, regions=None, region_styles=None,
                   elements=(), zero_field_regions=(), ordering="random", lighting=True,
                   progress=None, source_shape=None, feather=0, image_weight=IMAGE_WEIGHT):
    """Paint with region styles and a designed field, both given at the photo's size.

    The image is reduced to ``max_size`` and the design taken there by
    :func:`resample_design`; region styles are propagated over the other
    regions (:func:`painting_style`), and when elements or zero-field regions
    are given the strokes follow the designed field of
    :func:`painter.fields.design.design_field`.  Without any design this is
    :func:`painter.painters.layered.painter.paint` of the reduced image.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        The photo at its own size.
    style : Style
        The painting's style (everywhere without region styles).
    seed : int
    max_size : int, optional
        Longest side of the painting; default the image's size.
    regions, region_styles, elements, zero_field_regions
        As for :func:`resample_design`.
    ordering, lighting, progress
        As for :func:`painter.painters.layered.painter.paint`.
    source_shape : (int, int), optional
        ``(H, W)`` of the photo the design was made on, when ``image`` is a
        reduced copy of it (a preview reuses the photo it keeps at its
        size); default ``image``'s own.
    feather : int, optional
        Width in pixels of the painting (at ``max_size``) over which region
        styles blend across borders and strokes of both sides may paint
        (:mod:`painter.regions.feather`); 0 keeps hard borders.
    image_weight : float, optional
        Weight of the photo's own field against the elements (> 0; see
        :func:`painter.fields.design.design_field`).

    Returns
    -------
    Painting
    """
    image = check_image(image)
    pixels = image if max_size is None else resize_to_max(image, max_size)
    elements = as_elements(elements)
    zero_field_regions = tuple(zero_field_regions)
    source_shape = image.shape[:2] if source_shape is None else source_shape
    design = resample_design(source_shape, pixels.shape[:2], regions=regions,
                             region_styles=region_styles, elements=elements,
                             zero_field_regions=zero_field_regions)
    field = None
    if elements or zero_field_regions:
        if progress is not None:
            progress(0.02, "field design")
        field = _field(pixels, design, image_weight=image_weight)
    return paint(pixels, painting_style(design, style, feather=feather), seed=seed,
                 ordering=ordering, lighting=lighting, progress=progress,
                 regions=design.labels, field=field, feather=feather)


# -- helpers --------------------------------------------------------------------


def _checked(element, shape, index):
    element.validate(shape, prefix=f"elements[{index}].")
    return element
