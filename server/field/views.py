"""``POST /api/v1/images/{image_id}/field-preview``: the designed stroke field drawn
over the photo, as a painting at the preview's size would paint with it."""

from __future__ import annotations

from flask import Blueprint, jsonify

from ..db import get_db
from ..http import bad_request, owned
from ..models import Image
from ..regions.service import load_region_map, owned_segmentation
from ..regions.validation import check_id_list_shape, check_region_ids
from ..validation import check_fields, preview_size_field, read_json_object, type_name
from ..work.resources import accepted
from ..work.service import defer, should_defer
from .service import preview_body
from .validation import check_elements, check_elements_shape, image_weight_field

__all__ = ["bp"]

bp = Blueprint("field", __name__)

_FIELDS = ("elements", "segmentation_id", "zero_field_regions", "max_size", "image_weight")


@bp.post("/images/<image_id>/field-preview")
def post_field_preview(image_id):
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
    labels, count = None, 1
    if seg_id is not None:
        seg = owned_segmentation(image, seg_id, field="segmentation_id")
        region_map = load_region_map(get_db(), seg)
        labels, count = region_map.labels, region_map.count
    check_elements(elements, (image.height, image.width), labels)      # 422 before any work
    params = {"image_id": image.id, "elements": elements, "segmentation_id": seg_id,
              "zero_field_regions": check_region_ids(zero, count, "zero_field_regions"),
              "max_size": max_size, "image_weight": image_weight}
    if should_defer(image):                       # a large photo: a worker draws it
        return accepted(defer(image.owner_id, "field_preview", params))
    return jsonify(preview_body(params))
