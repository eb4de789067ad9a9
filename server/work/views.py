"""``GET /api/v1/work/{id}``: a deferred request's status, then its answer."""

from __future__ import annotations

from flask import Blueprint, jsonify

from ..http import owned
from ..models import Work
from .resources import work_resource

__all__ = ["bp"]

bp = Blueprint("work", __name__)


def _result(work):
    if work.kind == "segmentation":
        from ..models import Image
        from ..regions.service import owned_segmentation
        from ..regions.views import segmentation_resource

        image = owned(Image, work.result["image_id"], "image")
        return segmentation_resource(owned_segmentation(image, work.result["segmentation_id"]))
    return work.result


@bp.get("/work/<work_id>")
def get_work(work_id):
    work = owned(Work, work_id, "work")
    body = work_resource(work, _result(work) if work.status == "done" else None)
    headers = {"Retry-After": "1"} if work.status in ("queued", "running") else {}
    return jsonify(body), 200, headers
