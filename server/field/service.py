"""The field preview's work, shared by the request (small images) and a worker
(:mod:`server.work`, large ones)."""

from __future__ import annotations

import base64

from ..db import get_db
from ..http import bad_value, not_found
from ..images.service import image_pixels
from ..limits import decode_slot
from ..models import Image, Segmentation
from ..regions.service import load_region_map
from .validation import check_elements

__all__ = ["preview_body"]


def preview_body(params):
    """``{"preview_url", "width", "height", "singularities"}`` of a checked request.

    Parameters
    ----------
    params : dict
        ``image_id``, ``elements`` (their JSON, shape-checked), ``segmentation_id``
        (or None), ``zero_field_regions`` (checked ids), ``max_size``.
    """
    from painter.fields.design import DesignError
    from painter.imageio import encode_png
    from painter.studio import field_preview

    db = get_db()
    image = db.get(Image, params["image_id"])
    if image is None:
        raise not_found("image")
    region_map, labels = None, None
    if params["segmentation_id"] is not None:
        seg = db.get(Segmentation, params["segmentation_id"])
        if seg is None:
            raise not_found("segmentation", "segmentation_id")
        region_map = load_region_map(db, seg)
        labels = region_map.labels
    parsed = check_elements(params["elements"], (image.height, image.width), labels)
    try:
        with decode_slot():
            preview, points = field_preview(image_pixels(image), max_size=params["max_size"],
                                            regions=region_map, elements=parsed,
                                            zero_field_regions=params["zero_field_regions"])
    except DesignError as exc:
        field = exc.field or "elements"
        raise bad_value(f"{field}: {exc}", field) from None
    png = encode_png(preview, compress_level=1)
    return {"preview_url": "data:image/png;base64," + base64.b64encode(png).decode(),
            "width": int(preview.shape[1]), "height": int(preview.shape[0]),
            "singularities": points}
