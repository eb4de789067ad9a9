"""Segmentations of an image (made by the engine, drawn, uploaded as labels,
merged), their label and overlay PNGs, and style-map previews: one propagated
style parameter over region styles, before painting or of a painting."""

from __future__ import annotations

import numpy as np
from flask import Blueprint, current_app, jsonify, request, url_for

from ..db import get_db, read_blob
from ..http import ApiError, bad_request, bad_value, blob_response, iso, owned
from ..limits import decode_slot
from ..models import Image, Job
from ..paintings.stored import LAYERED, stored_painting
from ..quotas import check_storage_quota
from ..storage import delete_segmentation
from ..validation import (
    check_fields,
    preset_and_style,
    preview_size_field,
    read_json_object,
    type_name,
)
from ..work.resources import accepted
from ..work.service import defer, should_defer
from . import service
from .service import load_region_map, owned_segmentation
from .validation import (
    check_base,
    check_id_list_shape,
    check_region_ids,
    check_region_styles_shape,
    check_shapes,
    feather_field,
    region_error,
    region_styles,
    segmentation_request,
    style_param,
)

__all__ = ["bp", "segmentation_resource"]

bp = Blueprint("regions", __name__)

_OVERLAY_ALPHA = 115          # ~0.45 of 255

_STYLE_MAP_FIELDS = ("segmentation_id", "styles", "param", "max_size", "preset", "style",
                     "feather")


def segmentation_resource(seg):
    """The JSON form of a segmentation."""
    def link(endpoint):
        return url_for(f"api.regions.{endpoint}", image_id=seg.image_id, seg_id=seg.id)

    return {"id": seg.id, "image_id": seg.image_id, "method": seg.method,
            "granularity": seg.granularity, "width": seg.width, "height": seg.height,
            "regions": seg.regions, "url": link("get_segmentation"),
            "labels_url": link("get_segmentation_labels"),
            "overlay_url": link("get_segmentation_overlay"),
            "created_at": iso(seg.created_at), "updated_at": iso(seg.updated_at)}


def _png(data, *, headers=None, etag=None, filename=None):
    return blob_response(data, "image/png", etag=etag, cache_control="private, no-cache",
                         filename=filename, headers=headers)


def _owned_image(image_id):
    return owned(Image, image_id, "image")


# ---------------------------------------------------------- segmentations
@bp.post("/images/<image_id>/segmentations")
def post_segmentation(image_id):
    image = _owned_image(image_id)
    check_storage_quota(image.owner_id)
    request_ = segmentation_request(read_json_object())
    if "shapes" in request_:
        region_map = service.from_shapes(request_["shapes"], image, request_.get("base"))
        method, granularity = "shapes", None
    else:
        method, granularity = request_["method"], request_["granularity"]
        if should_defer(image):                    # a large photo: a worker segments it
            return accepted(defer(image.owner_id, "segmentation", {
                "image_id": image.id, "method": method, "granularity": granularity}))
        region_map = service.segment_image(image, method, granularity)
    seg = service.new_segmentation(image, region_map, method=method, granularity=granularity)
    response = jsonify(segmentation_resource(seg))
    response.status_code = 201
    response.headers["Location"] = url_for("api.regions.get_segmentation", image_id=image.id,
                                           seg_id=seg.id)
    return response


@bp.get("/images/<image_id>/segmentations/<seg_id>")
def get_segmentation(image_id, seg_id):
    image = _owned_image(image_id)
    return jsonify(segmentation_resource(owned_segmentation(image, seg_id)))


@bp.put("/images/<image_id>/segmentations/<seg_id>")
def put_segmentation(image_id, seg_id):
    from painter.errors import ImageDecodeError, ImageTooLarge, UnsupportedImageFormat
    from painter.regions import RegionError, RegionMap

    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    if request.mimetype == "image/png":
        data = request.get_data(cache=False)
        try:
            region_map = RegionMap.from_label_png(
                data, shape=(image.height, image.width),
                max_pixels=current_app.config["MAX_IMAGE_PIXELS"])
        except RegionError as exc:
            raise region_error(exc, "labels") from None
        except UnsupportedImageFormat as exc:
            raise ApiError(415, "unsupported_media_type", f"{exc} Send a PNG label image.",
                           field="labels") from None
        except (ImageTooLarge, ImageDecodeError) as exc:
            raise ApiError(422, "invalid_image", f"labels: {exc}", field="labels") from None
        method = "labels"
    else:
        body = read_json_object()
        for key in body:
            if key not in ("shapes", "base"):
                raise bad_request(f"Unknown field {key!r}; a JSON replacement takes only "
                                  "'shapes' and 'base' (or send a label PNG as image/png).",
                                  key)
        if "shapes" not in body:
            raise bad_request("'shapes' is required (or send a label PNG as image/png).",
                              "shapes")
        base = check_base(body["base"]) if "base" in body else None
        if base == seg.id:
            raise bad_value("'base' must be another segmentation: this one is replaced.",
                            "base")
        region_map = service.from_shapes(check_shapes(body["shapes"]), image, base)
        method = "shapes"
    service.save(seg, region_map, method=method, granularity=None)
    return jsonify(segmentation_resource(seg))


@bp.delete("/images/<image_id>/segmentations/<seg_id>")
def delete_segmentation_view(image_id, seg_id):
    """Delete the segmentation and its labels (kept while a painting paints with them)."""
    delete_segmentation(get_db(), owned_segmentation(_owned_image(image_id), seg_id))
    return "", 204


@bp.post("/images/<image_id>/segmentations/<seg_id>/merge")
def merge_segmentation(image_id, seg_id):
    from painter.regions import RegionError

    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    body = read_json_object()
    for key in body:
        if key != "regions":
            raise bad_request(f"Unknown field {key!r}; a merge takes only 'regions'.", key)
    if "regions" not in body:
        raise bad_request("'regions' is required: the ids of the regions to merge.",
                          "regions")
    check_id_list_shape(body["regions"], "regions")
    region_map = load_region_map(get_db(), seg)
    ids = check_region_ids(body["regions"], region_map.count, "regions")
    if not ids:
        raise bad_value("'regions' needs at least one region id.", "regions")
    try:
        merged = region_map.merge(ids)
    except RegionError as exc:
        raise region_error(exc, "regions") from None
    service.save(seg, merged, method=seg.method, granularity=seg.granularity)
    return jsonify(segmentation_resource(seg))


@bp.get("/images/<image_id>/segmentations/<seg_id>/labels.png")
def get_segmentation_labels(image_id, seg_id):
    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    data, _, sha = read_blob(get_db(), seg.blob_id)
    return _png(data, etag=sha, filename=f"segmentation-{seg.id}-labels.png")


@bp.get("/images/<image_id>/segmentations/<seg_id>/overlay.png")
def get_segmentation_overlay(image_id, seg_id):
    """The region picture the studio draws over the photo (scaled to it), at most
    ``OVERLAY_MAX_SIZE`` px on its longest side: its work is bounded whatever the
    photo's size (a 25 Mpx photo's full-size overlay took 3.5 s and 1.3 GB)."""
    from painter.imageio import encode_png, resized_shape
    from painter.regions import label_boundaries, resize_labels

    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    with decode_slot():
        region_map = load_region_map(get_db(), seg)
        labels = region_map.labels
        shape = resized_shape(labels.shape, current_app.config["OVERLAY_MAX_SIZE"])
        if shape != labels.shape:
            labels = resize_labels(labels, shape)
        # The palette in uint8, then indexed: the same bytes as colored() * 255 without
        # its float32 image (12 bytes a pixel; 300 MB at 25 Mpx).
        palette = np.array([r.color for r in region_map.regions], dtype=np.float32)
        rgb = np.clip(np.rint(palette * 255), 0, 255).astype(np.uint8)[labels]
        alpha = np.where(label_boundaries(labels), 255, _OVERLAY_ALPHA).astype(np.uint8)
        png = encode_png(np.dstack([rgb, alpha]), compress_level=1)
    _, _, sha = read_blob(get_db(), seg.blob_id)
    return _png(png, etag=f"overlay-{sha}", filename=f"segmentation-{seg.id}-overlay.png")


# ------------------------------------------------------------ style maps
def _style_map_png(style, param, shape, **design):
    """PNG answer of one parameter of what a painting of ``shape`` is painted with,
    with ``X-Range-Min`` / ``X-Range-Max`` (float32 values, 7 significant digits)."""
    from painter.imageio import encode_png
    from painter.studio import style_map_preview

    with decode_slot():
        image, lo, hi = style_map_preview(style, param, shape, **design)
    return _png(encode_png(image, compress_level=1),
                headers={"X-Range-Min": f"{float(lo):.7g}", "X-Range-Max": f"{float(hi):.7g}"})


@bp.post("/images/<image_id>/style-map")
def post_style_map(image_id):
    from painter.studio import work_shape

    image = _owned_image(image_id)
    body = read_json_object()
    check_fields(body, _STYLE_MAP_FIELDS)
    for key in ("segmentation_id", "styles", "param"):
        if key not in body:
            raise bad_request(f"'{key}' is required.", key)
    if not isinstance(body["segmentation_id"], str):
        raise bad_request("'segmentation_id' must be a string, not "
                          f"{type_name(body['segmentation_id'])}.", "segmentation_id")
    check_region_styles_shape(body["styles"], "styles")
    preset, base = preset_and_style(body)
    param = style_param(body["param"])
    max_size = preview_size_field(body)
    feather = feather_field(body)
    seg = owned_segmentation(image, body["segmentation_id"], field="segmentation_id")
    with decode_slot():
        region_map = load_region_map(get_db(), seg)
    styles = region_styles(body["styles"], region_map.count, name="styles",
                           preset=preset.name, base_style=base)
    shape = work_shape((image.height, image.width), max_size)
    return _style_map_png(base, param, shape, regions=region_map,
                          region_styles={rid: s for rid, (_, s) in styles.items()},
                          feather=feather)


@bp.get("/paintings/<painting_id>/style-map")
def get_painting_style_map(painting_id):
    from painter.studio import work_shape
    from painter.style import Style

    job = owned(Job, painting_id, "painting")
    for key in request.args:
        if key != "param":
            raise bad_request(f"Unknown query parameter {key!r}; only 'param'.", key)
    if "param" not in request.args:
        raise bad_request("The query parameter 'param' is required.", "param")
    param = style_param(request.args["param"])
    stored = stored_painting(job)
    if stored.painter != LAYERED:
        raise ApiError(404, "not_found", f"This painting was made by the {stored.painter!r} "
                       "painter; only the layered painter's paintings have a style map.")
    design = job.design or {}
    regions = design.get("regions")
    image = get_db().get(Image, job.image_id)
    if job.width and job.height:
        shape = (job.height, job.width)
    else:
        shape = work_shape((image.height, image.width), job.max_size)
    style = Style.from_dict(stored.params)
    if not regions or not design.get("labels_blob_id"):
        return _style_map_png(style, param, shape)
    with decode_slot():
        region_map = service.stored_region_map(get_db(), design["labels_blob_id"],
                                               (image.height, image.width))
    styles = {int(k): Style.from_dict(v["style"]) for k, v in regions["styles"].items()}
    return _style_map_png(style, param, shape, regions=region_map, region_styles=styles,
                          feather=regions.get("feather", 0))
