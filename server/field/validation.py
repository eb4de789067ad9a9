"""Checks of design elements (field preview and painting requests): 400 for the
wrong shape, 422 naming e.g. ``elements[2].x`` for values outside the image."""

from __future__ import annotations

from ..http import bad_request, bad_value
from ..validation import as_int, check_fields, is_number, type_name

__all__ = ["check_elements_shape", "check_elements", "image_weight_field", "ELEMENT_FIELDS",
           "IMAGE_WEIGHT_RANGE"]

#: The weights of the photo's own field a request may give (0 would be the zero
#: field, which ``zero_field_regions`` says).
IMAGE_WEIGHT_RANGE = (0.01, 4.0)

ELEMENT_FIELDS = ("kind", "x", "y", "rotation", "radius", "decay", "strength", "region")


def image_weight_field(body):
    """The request's ``image_weight`` (default
    :data:`painter.studio.IMAGE_WEIGHT`): 400 unless a number, 422 outside
    :data:`IMAGE_WEIGHT_RANGE`."""
    from painter.studio import IMAGE_WEIGHT

    if "image_weight" not in body:
        return IMAGE_WEIGHT
    value = body["image_weight"]
    if not is_number(value):
        raise bad_request(f"'image_weight' must be a number, not {type_name(value)}.",
                          "image_weight")
    lo, hi = IMAGE_WEIGHT_RANGE
    if not lo <= value <= hi:
        raise bad_value(f"'image_weight' must lie in [{lo}, {hi}], got {value!r} (to switch "
                        "the photo's field off, give zero_field_regions).", "image_weight")
    return float(value)


def check_elements_shape(elements, name="elements"):
    """400 unless ``elements`` is a list of design element objects of the right types."""
    if not isinstance(elements, list):
        raise bad_request(f"'{name}' must be an array of design elements, not "
                          f"{type_name(elements)}.", name)
    for i, item in enumerate(elements):
        where = f"{name}[{i}]"
        if not isinstance(item, dict):
            raise bad_request(f"'{where}' must be an object, not {type_name(item)}.", where)
        check_fields(item, ELEMENT_FIELDS, where=where)
        for key, value in item.items():
            field = f"{where}.{key}"
            if key == "kind":
                if not isinstance(value, str):
                    raise bad_request(f"'{field}' must be a string, not "
                                      f"{type_name(value)}.", field)
            elif key == "region":
                if value is not None and as_int(value) is None:
                    raise bad_request(f"'{field}' must be an integer region id or null, "
                                      f"got {value!r}.", field)
            elif not is_number(value):
                raise bad_request(f"'{field}' must be a number, not {type_name(value)}.",
                                  field)
        for key in ("kind", "x", "y"):
            if key not in item:
                raise bad_request(f"'{where}.{key}' is required.", f"{where}.{key}")


def check_elements(elements, shape, labels, name="elements"):
    """Parse design elements against the image (422 naming e.g. ``elements[2].x``).

    Returns
    -------
    list of dict
        The elements' canonical JSON (:meth:`DesignElement.to_dict`).
    """
    from painter.fields.design import DesignElement, DesignError

    out = []
    for i, item in enumerate(elements):
        prefix = f"{name}[{i}]."
        try:
            element = DesignElement.from_dict(item, shape=shape, regions=labels, prefix=prefix)
        except DesignError as exc:
            field = exc.field or f"{name}[{i}]"
            message = str(exc)
            last = field.split(".")[-1]
            if last not in message:
                message = f"{field}: {message}"
            raise bad_value(message, field) from None
        out.append(element.to_dict())
    return out
