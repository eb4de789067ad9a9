"""The designed field at preview size, for live editing.

:func:`preview_base` computes the image-derived field at preview size once
(to cache across edits); :func:`design_preview` composes the elements over
it and draws the result with line integral convolution, with the
singularities mapped back to the full image.
"""

from __future__ import annotations

import inspect
import math
import numbers

import cv2
import numpy as np

from ...imageio import check_image, resize_to_max, resized_shape
from ...regions.maps import resize_labels
from ..lic import field_preview
from ..tensor import EdgeField, edge_field
from .compose import compose_field
from .elements import DesignError, region_labels, resolve_elements
from .scaling import points_to_source, scale_elements
from .singularities import degenerate_points

__all__ = ["preview_base", "design_preview"]


def _preview_size(shape, max_size):
    if isinstance(max_size, bool) or not isinstance(max_size, numbers.Integral) or max_size < 1:
        raise DesignError(f"max_size must be a positive integer, got {max_size!r}",
                          field="max_size")
    return resized_shape(shape, max_size)


def _scaled_edge_kwargs(edge_field_kwargs, shape, small_shape):
    # As edge_field(scale=...): blur and threshold stay in full-size units,
    # scaled as a radius is (the geometric mean of the two axes' factors).
    scale = math.sqrt((small_shape[1] / shape[1]) * (small_shape[0] / shape[0]))
    defaults = inspect.signature(edge_field).parameters
    out = dict(edge_field_kwargs)
    for name, power in (("sigma", 1.0), ("min_strength", -1.0)):
        out[name] = out.get(name, defaults[name].default) * scale ** power
    return out


def preview_base(image, *, max_size=512, **edge_field_kwargs):
    """The image-derived field at preview size, to cache across preview edits.

    Equivalent to what :func:`design_preview` computes when no ``base`` is
    given: :func:`painter.fields.tensor.edge_field` of the image reduced
    (:func:`painter.imageio.resize_to_max`) to the preview size, with
    ``sigma`` and ``min_strength`` given in full-size pixels.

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
    small_shape = _preview_size(image.shape[:2], max_size)
    if small_shape == image.shape[:2]:
        return edge_field(image, **edge_field_kwargs)
    small = resize_to_max(image, max_size)
    return edge_field(small, **_scaled_edge_kwargs(edge_field_kwargs, image.shape[:2],
                                                   small_shape))


def design_preview(image, *, elements=(), regions=None, zero_field_regions=(), base=None,
                   max_size=512, alpha=0.6, length=15, seed=0, min_separation=3,
                   image_weight=0.5, keep_image_field=False, diffusion_iterations=40,
                   **edge_field_kwargs):
    """Field preview for live editing: the designed field at preview size.

    The elements are validated against the full image (and their regions
    resolved there), then the image (:func:`painter.imageio.resize_to_max`),
    the region labels (:func:`painter.regions.resize_labels`, ids kept) and
    the elements (:func:`~painter.fields.design.scale_elements`) are reduced
    so the longest side is at most ``max_size``, by the rules
    :mod:`painter.studio` takes a design to a working size with;
    :func:`~painter.fields.design.design_field` runs at that size and the
    result is drawn with :func:`painter.fields.lic.field_preview`.  For
    repeated previews of one image, pass
    ``base=preview_base(image, max_size=...)`` to skip recomputing the image
    field (about a quarter of the time).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    elements, regions, zero_field_regions, image_weight, keep_image_field,
    diffusion_iterations, **edge_field_kwargs
        As for :func:`painter.fields.design.design_field`, in full-image units.
    base : EdgeField, optional
        Image field of the full image (reduced here) or of the preview size
        (:func:`preview_base`, used as it is).
    max_size : int, optional
        Longest side of the preview.
    alpha, length, seed
        As for :func:`painter.fields.lic.field_preview`.
    min_separation : float, optional
        For :func:`~painter.fields.design.degenerate_points`, in preview pixels.

    Returns
    -------
    preview : (h, w, 3) float32 ndarray
        RGB in [0, 1].
    singularities : list of dict
        :func:`~painter.fields.design.degenerate_points` of the preview
        field, positions converted back to full-image pixels.
    """
    image = check_image(image)
    shape = image.shape[:2]
    labels, count = region_labels(regions, shape)
    resolved = resolve_elements(elements, shape, labels, count)
    small_shape = _preview_size(shape, max_size)
    small_h, small_w = small_shape
    if base is not None and not isinstance(base, EdgeField):
        raise DesignError(f"base must be an EdgeField, got {type(base).__name__}", field="base")
    small = image
    if small_shape != shape:
        small = resize_to_max(image, max_size)
        if labels is not None:
            labels = resize_labels(labels, small_shape)
        scaled = scale_elements([e for e, _ in resolved], shape, small_shape)
        resolved = [(e, rid) for e, (_, rid) in zip(scaled, resolved)]
        if base is not None and tuple(base.shape) == tuple(shape):
            base = EdgeField(
                tensor=cv2.resize(base.tensor, (small_w, small_h), interpolation=cv2.INTER_AREA),
                strong=cv2.resize(base.strong.astype(np.uint8), (small_w, small_h),
                                  interpolation=cv2.INTER_NEAREST).astype(bool))
        elif base is None:
            edge_field_kwargs = _scaled_edge_kwargs(edge_field_kwargs, shape, small_shape)
    if base is not None and tuple(base.shape) != small_shape:
        raise DesignError(f"base field has shape {tuple(base.shape)}; expected the image's "
                          f"{tuple(shape)} or the preview's {small_shape}", field="base")
    field = compose_field(small, resolved, labels, count,
                          zero_field_regions=zero_field_regions, base=base,
                          image_weight=image_weight, keep_image_field=keep_image_field,
                          diffusion_iterations=diffusion_iterations,
                          edge_field_kwargs=edge_field_kwargs)
    preview = field_preview(small, field, max_size=max_size, alpha=alpha, length=length,
                            seed=seed)
    points = degenerate_points(field, min_separation=min_separation)
    return preview, points_to_source(points, shape, small_shape)
