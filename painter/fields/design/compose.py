"""Composing a designed field: elements, regions and the zero field with the image field.

:func:`design_field` follows Kagaya's ``computeedgefield`` pseudocode: every
region starts from the image-derived field or the zero field (the user's
choice per region), the elements assigned to a region are added inside it
(diffusion flag false: the region is kept fixed), and regions without
elements (flag true) receive their field from their neighbours by the bulk
Laplace solver :func:`painter.fields.diffusion.diffuse` on the two tensor
components.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ...imageio import check_image
from ..diffusion import diffuse
from ..tensor import EdgeField, edge_field
from .elements import (
    DesignError,
    check_number,
    check_region_id,
    region_labels,
    resolve_elements,
)
from .tensors import add_elements

__all__ = ["design_field"]

# Pixels of a fixed region whose field is below this fraction of the largest
# magnitude of all fixed regions are filled by diffusion instead of kept fixed
# (a zero-field region far from its elements would otherwise have no usable
# direction: the tracer stops where the magnitude is below 1e-9).
_FLOOR = 1e-6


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
    add_elements(tensor, [e for e, _ in resolved], [rid for _, rid in resolved], labels)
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
        Dicts are parsed with
        :meth:`~painter.fields.design.DesignElement.from_dict`.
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
    labels, count = region_labels(regions, image.shape[:2])
    resolved = resolve_elements(elements, image.shape[:2], labels, count)
    return compose_field(image, resolved, labels, count,
                         zero_field_regions=zero_field_regions, base=base,
                         image_weight=image_weight, keep_image_field=keep_image_field,
                         diffusion_iterations=diffusion_iterations,
                         edge_field_kwargs=edge_field_kwargs)


def _region_set(ids, count, name):
    if isinstance(ids, (str, bytes)) or not hasattr(ids, "__iter__"):
        raise DesignError(f"{name} must be a collection of region ids", field=name)
    return {check_region_id(rid, count, name) for rid in ids}


def compose_field(image, resolved, labels, count, *, zero_field_regions, base, image_weight,
                  keep_image_field, diffusion_iterations, edge_field_kwargs):
    """:func:`design_field` of elements already resolved to their regions.

    ``resolved`` is :func:`~painter.fields.design.elements.resolve_elements`'
    ``[(element, region id), ...]`` and ``labels, count`` are
    :func:`~painter.fields.design.elements.region_labels`' of ``image``; the
    other arguments are :func:`design_field`'s, checked here.
    """
    shape = image.shape[:2]
    zero = _region_set(zero_field_regions, count, "zero_field_regions")
    if image_weight is not None:
        image_weight = check_number(image_weight, "image_weight")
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
