"""A design taken to another image size: elements there, found points back.

Previews and paintings work on the photo reduced to a working size
(:func:`painter.imageio.resized_shape`), while elements are placed, and
singularities reported, in the photo's own pixels.  Both directions go
through here, with one rule for every non-square size: positions map pixel
centres along each axis, as the resize does; a radius scales by the
geometric mean of the two factors.
"""

from __future__ import annotations

from dataclasses import replace

from ...imageio import check_shape
from .elements import as_elements

__all__ = ["scale_elements", "points_to_source"]


def _factors(source_shape, shape):
    """``(W'/W, H'/H)`` of checked shapes, and the shapes."""
    (h0, w0) = check_shape(source_shape, "source_shape")
    (h1, w1) = check_shape(shape, "shape")
    return w1 / w0, h1 / h0, (h0, w0), (h1, w1)


def scale_elements(elements, source_shape, shape):
    """Design elements placed on an image of ``source_shape``, on it resized to ``shape``.

    Positions map pixel centres along each axis, as the resize does
    (``x' = (x + 0.5) W'/W - 0.5``, ``y' = (y + 0.5) H'/H - 0.5``, kept inside
    the image); the radius scales by the geometric mean of the two factors
    (``decay' = decay / (W'/W · H'/H)``).  Both factors are the same up to the
    rounding of the short side, so an element keeps its place and size on
    any non-square image.  Every other field (kind, rotation, strength,
    region) is kept.

    Parameters
    ----------
    elements : sequence of DesignElement or dict
        Dicts are parsed with
        :meth:`~painter.fields.design.DesignElement.from_dict`.
    source_shape, shape : (int, int)
        ``(H, W)`` before and after the resize.

    Returns
    -------
    list of DesignElement
        The elements themselves when the shapes are equal.

    Raises
    ------
    DesignError
        (a ValueError) for an element that is not valid, naming it
        (``elements[1].x``).
    ValueError
        For a shape that is not two positive integers.

    Examples
    --------
    >>> from painter.fields.design import DesignElement
    >>> [(round(e.x, 3), round(e.y, 3)) for e in scale_elements(
    ...     [DesignElement("wedge", 99.5, 10.0)], (300, 451), (133, 200))]
    [(43.846, 4.155)]
    """
    fx, fy, source_shape, (height, width) = _factors(source_shape, shape)
    elements = as_elements(elements)
    if source_shape == (height, width):
        return elements
    return [replace(e, x=min(max((e.x + 0.5) * fx - 0.5, -0.5), width - 0.5),
                    y=min(max((e.y + 0.5) * fy - 0.5, -0.5), height - 0.5),
                    decay=e.decay / (fx * fy))
            for e in elements]


def points_to_source(points, source_shape, shape):
    """Points found on the resized image, in the pixels of the source image.

    The inverse of :func:`scale_elements`' position mapping, for
    :func:`~painter.fields.design.degenerate_points` of a field computed at
    ``shape``: ``x = (x' + 0.5) W/W' - 0.5``, likewise ``y``, rounded to
    1/1000 pixel.

    Parameters
    ----------
    points : sequence of dict
        Each with ``"x"`` and ``"y"`` at ``shape``; not modified.
    source_shape, shape : (int, int)
        ``(H, W)`` of the source image and of the resized one.

    Returns
    -------
    list of dict
        Copies of ``points`` with ``x`` and ``y`` at ``source_shape``.
    """
    fx, fy, _, _ = _factors(source_shape, shape)
    return [{**p, "x": round((p["x"] + 0.5) / fx - 0.5, 3),
             "y": round((p["y"] + 0.5) / fy - 0.5, 3)} for p in points]
