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
:func:`designed_field`   the designed field at a working size, for any painter
:func:`paint_designed`   a painting with region styles and a designed field
=======================  ===============================================

Example
-------
>>> work_shape((300, 451), 200)
(133, 200)
"""

from __future__ import annotations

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
from .imageio import check_image, check_shape, resize_to_max, resized_shape
from .painters.layered.painter import paint
from .regions.maps import RegionMap
from .style.parameters import Style
from .style.propagation import StyleMap, propagate_styles

__all__ = ["work_shape", "ResampledDesign", "resample_design",
           "painting_style", "style_map_preview", "field_preview", "designed_field",
           "paint_designed"]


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


def _field(pixels, design):
    """The designed field of ``pixels`` (at ``design.shape``): what previews show
    and paintings paint with."""
    return design_field(pixels, elements=design.elements, regions=design.labels,
                        zero_field_regions=design.zero_field_regions)


def field_preview(image, *, max_size=512, regions=None, elements=(), zero_field_regions=()):
    """The designed stroke field drawn over the photo (LIC), and its singularities.

    The field is the one a painting of ``image`` at ``max_size`` paints with
    (:func:`paint_designed`).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        The photo at its own size; elements and regions are in its pixels.
    max_size : int, optional
        Longest side of the preview.
    regions, elements, zero_field_regions
        As for :func:`resample_design`.

    Returns
    -------
    preview : (h, w, 3) float32 ndarray
        RGB in [0, 1].
    singularities : list of dict
        :func:`painter.fields.design.degenerate_points` of the field, positions in
        the pixels of ``image``.
    """
    image = check_image(image)
    small = resize_to_max(image, max_size)
    design = resample_design(image.shape[:2], small.shape[:2], regions=regions,
                             elements=elements, zero_field_regions=zero_field_regions)
    field = _field(small, design)
    preview = lic_preview(small, field, max_size=max_size)
    points = degenerate_points(field, min_separation=3)
    return preview, points_to_source(points, image.shape[:2], small.shape[:2])


def designed_field(pixels, source_shape, *, elements=(), zero_field_regions=()):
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
    return _field(pixels, design)


def paint_designed(image, style, *, seed, max_size=None, regions=None, region_styles=None,
                   elements=(), zero_field_regions=(), ordering="random", lighting=True,
                   progress=None, feather=0):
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
    feather : int, optional
        Width in pixels of the painting (at ``max_size``) over which region
        styles blend across borders and strokes of both sides may paint
        (:mod:`painter.regions.feather`); 0 keeps hard borders.

    Returns
    -------
    Painting
    """
    image = check_image(image)
    pixels = image if max_size is None else resize_to_max(image, max_size)
    elements = as_elements(elements)
    zero_field_regions = tuple(zero_field_regions)
    design = resample_design(image.shape[:2], pixels.shape[:2], regions=regions,
                             region_styles=region_styles, elements=elements,
                             zero_field_regions=zero_field_regions)
    field = None
    if elements or zero_field_regions:
        if progress is not None:
            progress(0.02, "field design")
        field = _field(pixels, design)
    return paint(pixels, painting_style(design, style, feather=feather), seed=seed,
                 ordering=ordering, lighting=lighting, progress=progress,
                 regions=design.labels, field=field, feather=feather)


# -- helpers --------------------------------------------------------------------


def _checked(element, shape, index):
    element.validate(shape, prefix=f"elements[{index}].")
    return element
