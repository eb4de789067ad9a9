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
    """``{"preview_url", "width", "height", "singularities", "changed",
    "image_weight"}`` of a checked request (:func:`painter.studio.field_report`).

    Parameters
    ----------
    params : dict
        ``image_id``, ``elements`` (their JSON, shape-checked), ``segmentation_id``
        (or None), ``zero_field_regions`` (checked ids), ``max_size``,
        ``image_weight`` (checked; absent in work queued before it existed).
    """
    from painter.fields.design import DesignError
    from painter.imageio import encode_png
    from painter.studio import IMAGE_WEIGHT, field_report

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
    image_weight = params.get("image_weight", IMAGE_WEIGHT)
    try:
        with decode_slot():
            report = field_report(image_pixels(image), max_size=params["max_size"],
                                  regions=region_map, elements=parsed,
                                  zero_field_regions=params["zero_field_regions"],
                                  image_weight=image_weight)
    except DesignError as exc:
        field = exc.field or "elements"
        raise bad_value(f"{field}: {exc}", field) from None
    preview = report.preview
    png = encode_png(preview, compress_level=1)
    return {"preview_url": "data:image/png;base64," + base64.b64encode(png).decode(),
            "width": int(preview.shape[1]), "height": int(preview.shape[0]),
            "singularities": report.singularities,
            "changed": round(report.changed, 4), "image_weight": image_weight}
