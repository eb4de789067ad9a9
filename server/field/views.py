"""``POST /api/v1/images/{image_id}/field-preview``: the designed stroke field drawn
over the photo, as a painting at the preview's size would paint with it."""

from __future__ import annotations

import base64

from flask import Blueprint, jsonify

from ..db import get_db
from ..http import bad_request, bad_value, owned
from ..images.service import image_pixels
from ..limits import decode_slot
from ..models import Image
from ..regions.service import load_region_map, owned_segmentation
from ..regions.validation import check_id_list_shape, check_region_ids
from ..validation import check_fields, preview_size_field, read_json_object, type_name
from .validation import check_elements, check_elements_shape, image_weight_field

__all__ = ["bp"]

bp = Blueprint("field", __name__)

_FIELDS = ("elements", "segmentation_id", "zero_field_regions", "max_size", "image_weight")


@bp.post("/images/<image_id>/field-preview")
def post_field_preview(image_id):
    from painter.fields.design import DesignError
    from painter.imageio import encode_png
    from painter.studio import field_report

    image = owned(Image, image_id, "image")
    body = read_json_object()
    check_fields(body, _FIELDS)
    elements = body.get("elements", [])
    check_elements_shape(elements)
    seg_id = body.get("segmentation_id")
    if seg_id is not None and not isinstance(seg_id, str):
        raise bad_request(f"'segmentation_id' must be a string or null, not "
                          f"{type_name(seg_id)}.", "segmentation_id")
    zero = body.get("zero_field_regions", [])
    check_id_list_shape(zero, "zero_field_regions")
    max_size = preview_size_field(body)
    image_weight = image_weight_field(body)
    region_map, labels, count = None, None, 1
    if seg_id is not None:
        seg = owned_segmentation(image, seg_id, field="segmentation_id")
        region_map = load_region_map(get_db(), seg)
        labels, count = region_map.labels, region_map.count
    parsed = check_elements(elements, (image.height, image.width), labels)
    zero = check_region_ids(zero, count, "zero_field_regions")
    try:
        with decode_slot():
            report = field_report(image_pixels(image), max_size=max_size,
                                  regions=region_map, elements=parsed,
                                  zero_field_regions=zero, image_weight=image_weight)
    except DesignError as exc:
        field = exc.field or "elements"
        raise bad_value(f"{field}: {exc}", field) from None
    preview = report.preview
    png = encode_png(preview, compress_level=1)
    return jsonify({"preview_url": "data:image/png;base64," + base64.b64encode(png).decode(),
                    "width": int(preview.shape[1]), "height": int(preview.shape[0]),
                    "singularities": report.singularities,
                    "changed": round(report.changed, 4), "image_weight": image_weight})
