"""Checks of the salience requests: 400 for the wrong shape, 422 for values the
engine cannot accept, both naming the field."""

from __future__ import annotations

import base64
import binascii
import io
import re

from ..http import ApiError, bad_request, bad_value
from ..validation import as_int, check_fields, type_name

__all__ = ["NAME_PATTERN", "CLASS_PATTERN", "MAX_CLASSES", "MAX_EXAMPLES", "GA_FIELDS",
           "GA_LIMITS", "model_request", "decode_mask", "ga_request", "model_field"]

#: A model's name: letters, digits, space, ``_ . -``; 1 to 64 characters.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9 _.\-]{0,63}$"
#: A class name: lowercase letters, digits, ``_ -``; 1 to 32 characters.
CLASS_PATTERN = r"^[a-z][a-z0-9_\-]{0,31}$"
MAX_CLASSES = 8
MAX_EXAMPLES = 8
#: The GA's request fields and their ranges (inclusive).
GA_LIMITS = {"generations": (1, 500), "population": (4, 200), "window": (1, 100)}
GA_FIELDS = ("generations", "population", "window", "tolerance", "salience_model")
RESERVED_CLASSES = ("not-salient", "not_salient", "unlabelled")


def _name(body):
    name = body.get("name")
    if not isinstance(name, str):
        raise bad_request(f"'name' must be a string, not {type_name(name)}.", "name")
    if not re.fullmatch(NAME_PATTERN, name) or name.startswith("builtin"):
        raise bad_value(f"Invalid model name {name[:80]!r}: 1 to 64 letters, digits, spaces, "
                        "'_', '.' or '-', starting with a letter or digit (and not "
                        "'builtin...').", "name")
    return name


def _classes(body):
    classes = body.get("classes")
    if not isinstance(classes, list):
        raise bad_request(f"'classes' must be an array of names, not {type_name(classes)}.",
                          "classes")
    if not 1 <= len(classes) <= MAX_CLASSES:
        raise bad_value(f"'classes' must name 1 to {MAX_CLASSES} salient classes, got "
                        f"{len(classes)}.", "classes")
    for i, name in enumerate(classes):
        if not isinstance(name, str):
            raise bad_request(f"'classes[{i}]' must be a string, not {type_name(name)}.",
                              f"classes[{i}]")
        if not re.fullmatch(CLASS_PATTERN, name) or name in RESERVED_CLASSES:
            raise bad_value(f"Invalid class name 'classes[{i}]' = {name[:40]!r}: 1 to 32 lowercase letters, "
                            "digits, '_' or '-', starting with a letter ('not salient' is "
                            "mask value 1, not a class).", f"classes[{i}]")
    if len(set(classes)) != len(classes):
        raise bad_value("'classes' names a class twice.", "classes")
    return classes


def model_request(body):
    """Validate a ``POST /api/v1/salience/models`` body.

    Returns
    -------
    dict
        ``name``, ``classes`` (list of str) and ``examples``: a list of
        ``{"image_id", "mask"}`` with the mask still base64 text.
    """
    check_fields(body, ("name", "classes", "examples"))
    for field in ("name", "classes", "examples"):
        if field not in body:
            raise bad_request(f"'{field}' is required.", field)
    name, classes = _name(body), _classes(body)
    examples = body["examples"]
    if not isinstance(examples, list):
        raise bad_request(f"'examples' must be an array, not {type_name(examples)}.",
                          "examples")
    if not 1 <= len(examples) <= MAX_EXAMPLES:
        raise bad_value(f"'examples' must hold 1 to {MAX_EXAMPLES} images with their masks, "
                        f"got {len(examples)}.", "examples")
    out = []
    for i, ex in enumerate(examples):
        where = f"examples[{i}]"
        if not isinstance(ex, dict):
            raise bad_request(f"'{where}' must be an object, not {type_name(ex)}.", where)
        check_fields(ex, ("image_id", "mask"), where=where)
        for field in ("image_id", "mask"):
            if not isinstance(ex.get(field), str):
                raise bad_request(f"'{where}.{field}' must be a string, not "
                                  f"{type_name(ex.get(field))}.", f"{where}.{field}")
        out.append({"image_id": ex["image_id"], "mask": ex["mask"]})
    return {"name": name, "classes": classes, "examples": out}


def decode_mask(text, shape, classes, field, *, max_pixels):
    """A label mask from base64 PNG text (a ``data:`` URL prefix is allowed).

    Values: 0 unlabelled, 1 not salient, ``2 + k`` class ``k``.  An 8 or 16
    bit grey or palette PNG holds them as they are; in an RGB(A) PNG (what a
    browser canvas exports) the label is the red channel, and a transparent
    pixel is unlabelled.

    Returns
    -------
    (H, W) uint8 ndarray

    Raises
    ------
    ApiError
        422 naming ``field`` for bad base64, not a PNG, a size other than
        ``shape`` or a value above ``1 + len(classes)``.
    """
    import numpy as np
    from PIL import Image, UnidentifiedImageError

    if text.startswith("data:"):
        text = text.partition(",")[2]
    try:
        data = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise bad_value("The mask is not valid base64.", field) from None
    try:
        with Image.open(io.BytesIO(data)) as im:
            if im.format != "PNG":
                raise bad_value(f"The mask must be a PNG, not {im.format}.", field)
            if im.width * im.height > max_pixels:
                raise bad_value(f"The mask is {im.width} x {im.height}, larger than the "
                                "image.", field)
            if (im.height, im.width) != tuple(shape):
                raise bad_value(f"The mask is {im.width} x {im.height}; it must be the "
                                f"image's size, {shape[1]} x {shape[0]}.", field)
            if im.mode in ("RGB", "RGBA", "LA"):
                rgba = np.asarray(im.convert("RGBA"))
                labels = np.where(rgba[..., 3] > 0, rgba[..., 0], 0).astype(np.int64)
            else:
                labels = np.asarray(im if im.mode in ("L", "P", "I", "I;16") else
                                    im.convert("L")).astype(np.int64)
    except ApiError:
        raise
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
        raise bad_value("The mask is not a readable PNG.", field) from None
    top = int(labels.max(initial=0))
    if top > 1 + len(classes):
        raise bad_value(f"The mask holds the label {top}; labels are 0 (unlabelled), 1 (not "
                        f"salient) and 2..{1 + len(classes)} for {', '.join(classes)}.", field)
    return labels.astype(np.uint8)


def model_field(value, field="salience_model"):
    """A model reference: a string (a built-in name, a stored model's name or id)."""
    if not isinstance(value, str) or not value:
        raise bad_request(f"'{field}' must be a non-empty string, not {type_name(value)}.",
                          field)
    return value


def _int_in(body, field, default):
    value = as_int(body.get(field, default))
    if value is None:
        value = body.get(field, default)
        raise bad_request(f"'{field}' must be an integer, not {type_name(value)}.", field)
    lo, hi = GA_LIMITS[field]
    if not lo <= value <= hi:
        raise bad_value(f"'{field}' must be in [{lo}, {hi}], got {value}.", field)
    return value


def ga_request(body):
    """Split a ``POST /api/v1/salience/paintings`` body into the painting's fields
    (checked by :func:`server.paintings.validation.painting_parameters`) and the
    search's: ``generations``, ``population``, ``window``, ``tolerance`` and
    ``salience_model``.

    Returns
    -------
    (dict, dict)
    """
    if "painter" in body:
        raise bad_request("A salience painting's painter is 'salience'; leave 'painter' out.",
                          "painter")
    if "generations" not in body:
        raise bad_request("'generations' is required (>= 1).", "generations")
    ga = {"generations": _int_in(body, "generations", None),
          "population": _int_in(body, "population", 50),
          "window": _int_in(body, "window", 10)}
    tolerance = body.get("tolerance", 1e-4)
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)):
        raise bad_request(f"'tolerance' must be a number, not {type_name(tolerance)}.",
                          "tolerance")
    if not 0 <= tolerance <= 1:
        raise bad_value(f"'tolerance' must be in [0, 1], got {tolerance}.", "tolerance")
    ga["tolerance"] = float(tolerance)
    ga["salience_model"] = model_field(body.get("salience_model", "default"))
    painting = {k: v for k, v in body.items() if k not in GA_FIELDS}
    painting["painter"] = "salience"
    return painting, ga
