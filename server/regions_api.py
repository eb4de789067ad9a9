"""Regions and field design in the HTTP API v1 (issues 4 and 5), documented in
:mod:`server.openapi`.

Segmentations belong to an image (and so to its owner).  The labels are kept
at the image's full size as a 16-bit label PNG blob (value = region id,
:meth:`painter.regions.RegionMap.to_label_png`), the regions' metadata as
JSON.  A segmentation is made by the engine (``method`` + ``granularity``,
:func:`painter.segmentation.segment`), from drawn shapes
(:meth:`~painter.regions.RegionMap.from_shapes`) or from an uploaded label
PNG, and edited by merging regions.

Also here: the preview of a propagated style parameter (``style-map``) and
the field-design preview (``field-preview``); the painting request's
``regions`` / ``elements`` / ``zero_field_regions`` are checked by
:func:`painting_design` (called by :func:`server.api.post_painting`) and
painted by :func:`server.jobs._paint`.
"""

from __future__ import annotations

import base64
import io
import re

import numpy as np
from flask import Blueprint, current_app, jsonify, request, url_for
from sqlalchemy import delete, select

from .db import get_db, new_id, read_blob, store_blob
from .http import ApiError, bad_request, bad_value, blob_response, iso, not_found, owned
from .models import Blob, Image, Job, Segmentation, utcnow
from .validation import (as_int, check_elements, check_elements_shape, check_id_list_shape,
                         check_region_ids, check_region_styles_shape, check_style_shape,
                         is_number, read_json_object, region_styles, type_name)

__all__ = ["bp", "segmentation_resource", "owned_segmentation", "load_region_map",
           "SEGMENT_MAX_SIZE", "PREVIEW_MAX_SIZE"]

bp = Blueprint("regions_api", __name__, url_prefix="/api/v1")

#: Longest side of the copy the automatic segmentation runs on.
SEGMENT_MAX_SIZE = 512
#: Default and largest longest side of the previews.
PREVIEW_MAX_SIZE = 512
PREVIEW_MAX_LIMIT = 2048

_SEGMENT_FIELDS = ("method", "granularity", "shapes")
_OVERLAY_ALPHA = 115          # ~0.45 of 255


def _owned_image(image_id):
    return owned(Image, image_id, "image")


def owned_segmentation(image, seg_id, field=None):
    seg = owned(Segmentation, seg_id, "segmentation", field)
    if seg.image_id != image.id:
        if field is None:
            raise not_found("segmentation")
        raise ApiError(422, "invalid_value", f"The segmentation in '{field}' belongs to "
                       "another image.", field=field)
    return seg


def _png_response(data, *, headers=None, etag=None, filename=None):
    return blob_response(data, "image/png", etag=etag, cache_control="private, no-cache",
                         filename=filename, headers=headers)


def _image_pixels(image, max_size=None):
    from painter.imageio import load_image, resize_to_max

    data, _, _ = read_blob(get_db(), image.blob_id)
    pixels = load_image(data, max_pixels=current_app.config["MAX_IMAGE_PIXELS"])
    return pixels if max_size is None else resize_to_max(pixels, max_size)


def _encode_png(image):
    from painter.imageio import to_uint8
    from PIL import Image as PILImage

    buffer = io.BytesIO()
    PILImage.fromarray(np.ascontiguousarray(to_uint8(image))).save(buffer, format="PNG",
                                                                   compress_level=1)
    return buffer.getvalue()


# ---------------------------------------------------------- label storage
def load_region_map(session, seg):
    """The :class:`~painter.regions.RegionMap` of a segmentation row (full image size)."""
    from painter.regions import Region, RegionMap

    data, _, _ = read_blob(session, seg.blob_id)
    labels = RegionMap.from_label_png(data, shape=(seg.height, seg.width)).labels
    regions = tuple(Region(r["id"], r["name"], r["color"]) for r in seg.regions)
    return RegionMap(labels, regions)


def _regions_json(region_map):
    areas = region_map.areas()
    return [{**r.to_dict(), "area": int(areas[r.id])} for r in region_map.regions]


def _referenced_by_job(session, seg, blob_id):
    rows = session.scalars(select(Job.design).where(Job.image_id == seg.image_id,
                                                    Job.design.is_not(None))).all()
    return any((d or {}).get("labels_blob_id") == blob_id for d in rows)


def _save(seg, region_map, *, method, granularity):
    """Store ``region_map`` as the labels of ``seg`` (added, committed)."""
    session = get_db()
    old_blob = seg.blob_id
    blob = store_blob(session, region_map.to_label_png(), kind="segmentation",
                      media_type="image/png")
    session.flush()
    seg.blob_id = blob.id
    seg.method = method
    seg.granularity = granularity
    seg.regions = _regions_json(region_map)
    seg.updated_at = utcnow()
    session.add(seg)
    session.flush()
    if old_blob is not None and not _referenced_by_job(session, seg, old_blob):
        session.execute(delete(Blob).where(Blob.id == old_blob))
    session.commit()
    return seg


def segmentation_resource(seg):
    def link(endpoint):
        return url_for(endpoint, image_id=seg.image_id, seg_id=seg.id)

    return {"id": seg.id, "image_id": seg.image_id, "method": seg.method,
            "granularity": seg.granularity, "width": seg.width, "height": seg.height,
            "regions": seg.regions, "url": link("regions_api.get_segmentation"),
            "labels_url": link("regions_api.get_segmentation_labels"),
            "overlay_url": link("regions_api.get_segmentation_overlay"),
            "created_at": iso(seg.created_at), "updated_at": iso(seg.updated_at)}


def _region_error(exc, field):
    """422 for a RegionError; shape errors name ``shapes[i]``."""
    message = str(exc)
    match = re.match(r"shape (\d+)", message)
    if field == "shapes" and match:
        field = f"shapes[{match.group(1)}]"
        message = f"{field}: {message}"
    elif field not in message:
        message = f"{field}: {message}"
    return ApiError(422, "invalid_value", message, field=field)


def _shapes_map(shapes, image):
    from painter.regions import RegionError, RegionMap

    if not isinstance(shapes, list):
        raise bad_request(f"'shapes' must be an array of shape objects, not "
                           f"{type_name(shapes)}.", "shapes")
    for i, item in enumerate(shapes):
        if not isinstance(item, dict):
            raise bad_request(f"'shapes[{i}]' must be an object, not {type_name(item)}.",
                               f"shapes[{i}]")
    try:
        return RegionMap.from_shapes(shapes, shape=(image.height, image.width))
    except RegionError as exc:
        raise _region_error(exc, "shapes") from None


def _segment_map(body, image):
    """(region map, method, granularity) of a create request."""
    from painter.regions import RegionError
    from painter.segmentation import METHODS, segment

    for key in body:
        if key not in _SEGMENT_FIELDS:
            raise bad_request(f"Unknown field {key!r}; known fields: "
                               f"{', '.join(_SEGMENT_FIELDS)}.", key)
    if "shapes" in body:
        for key in ("method", "granularity"):
            if key in body:
                raise bad_request(f"Give either 'shapes' or 'method' and 'granularity', "
                                   f"not both (field {key}).", key)
        return _shapes_map(body["shapes"], image), "shapes", None
    method = body.get("method", "mean_shift")
    if not isinstance(method, str):
        raise bad_request(f"'method' must be a string, not {type_name(method)}.", "method")
    if method not in METHODS:
        raise bad_value(f"Unknown segmentation 'method' {method[:60]!r}; expected one of "
                         f"{', '.join(METHODS)}.", "method")
    granularity = body.get("granularity", 0.5)
    if not is_number(granularity):
        raise bad_request(f"'granularity' must be a number, not {type_name(granularity)}.",
                           "granularity")
    granularity = float(granularity)
    if not 0.0 <= granularity <= 1.0:
        raise bad_value(f"'granularity' must lie in [0, 1], got {granularity!r}.",
                         "granularity")
    try:
        region_map = segment(_image_pixels(image), method=method, granularity=granularity,
                             max_size=SEGMENT_MAX_SIZE)
    except RegionError as exc:
        raise _region_error(exc, "method") from None
    return region_map, method, granularity


# ---------------------------------------------------------- segmentations
@bp.post("/images/<image_id>/segmentations")
def post_segmentation(image_id):
    image = _owned_image(image_id)
    body = read_json_object()
    region_map, method, granularity = _segment_map(body, image)
    now = utcnow()
    seg = Segmentation(id=new_id(), owner_id=image.owner_id, image_id=image.id,
                       width=image.width, height=image.height, created_at=now,
                       updated_at=now, method=method, granularity=granularity, regions=[])
    seg.blob_id = None
    _save(seg, region_map, method=method, granularity=granularity)
    response = jsonify(segmentation_resource(seg))
    response.status_code = 201
    response.headers["Location"] = url_for("regions_api.get_segmentation", image_id=image.id,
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
            raise _region_error(exc, "labels") from None
        except UnsupportedImageFormat as exc:
            raise ApiError(415, "unsupported_media_type", f"{exc} Send a PNG label image.",
                           field="labels") from None
        except (ImageTooLarge, ImageDecodeError) as exc:
            raise ApiError(422, "invalid_image", f"labels: {exc}", field="labels") from None
        method = "labels"
    else:
        body = read_json_object()
        for key in body:
            if key != "shapes":
                raise bad_request(f"Unknown field {key!r}; a JSON replacement takes only "
                                   "'shapes' (or send a label PNG as image/png).", key)
        if "shapes" not in body:
            raise bad_request("'shapes' is required (or send a label PNG as image/png).",
                               "shapes")
        region_map = _shapes_map(body["shapes"], image)
        method = "shapes"
    _save(seg, region_map, method=method, granularity=None)
    return jsonify(segmentation_resource(seg))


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
    session = get_db()
    region_map = load_region_map(session, seg)
    ids = check_region_ids(body["regions"], region_map.count, "regions")
    if not ids:
        raise bad_value("'regions' needs at least one region id.", "regions")
    try:
        merged = region_map.merge(ids)
    except RegionError as exc:
        raise _region_error(exc, "regions") from None
    _save(seg, merged, method=seg.method, granularity=seg.granularity)
    return jsonify(segmentation_resource(seg))


@bp.get("/images/<image_id>/segmentations/<seg_id>/labels.png")
def get_segmentation_labels(image_id, seg_id):
    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    data, _, sha = read_blob(get_db(), seg.blob_id)
    return _png_response(data, etag=sha, filename=f"segmentation-{seg.id}-labels.png")


@bp.get("/images/<image_id>/segmentations/<seg_id>/overlay.png")
def get_segmentation_overlay(image_id, seg_id):
    image = _owned_image(image_id)
    seg = owned_segmentation(image, seg_id)
    region_map = load_region_map(get_db(), seg)
    rgb = np.clip(np.rint(region_map.colored() * 255), 0, 255).astype(np.uint8)
    alpha = np.where(region_map.boundaries(), 255, _OVERLAY_ALPHA).astype(np.uint8)
    from PIL import Image as PILImage

    buffer = io.BytesIO()
    PILImage.fromarray(np.dstack([rgb, alpha]), mode="RGBA").save(buffer, format="PNG",
                                                                  compress_level=1)
    _, _, sha = read_blob(get_db(), seg.blob_id)
    return _png_response(buffer.getvalue(), etag=f"overlay-{sha}",
                         filename=f"segmentation-{seg.id}-overlay.png")


# ------------------------------------------------------------- previews
def _max_size(body):
    value = body.get("max_size", PREVIEW_MAX_SIZE)
    size = as_int(value)
    if size is None:
        raise bad_request(f"'max_size' must be an integer, got {value!r}.", "max_size")
    if not 16 <= size <= PREVIEW_MAX_LIMIT:
        raise bad_value(f"'max_size' must lie in [16, {PREVIEW_MAX_LIMIT}], got {size}.",
                         "max_size")
    return size


def _style_param(name, field="param"):
    from painter.propagation import NUMERIC_FIELDS

    if not isinstance(name, str):
        raise bad_request(f"'{field}' must be a string, not {type_name(name)}.", field)
    if name not in NUMERIC_FIELDS:
        raise bad_value(f"Unknown style parameter {name[:60]!r} in '{field}'; known: "
                         f"{', '.join(NUMERIC_FIELDS)}.", field)
    return name


def _style_map_png(style, param, shape, **design):
    """PNG answer of one parameter of what a painting of ``shape`` is painted with."""
    from painter.studio import style_map_preview

    image, lo, hi = style_map_preview(style, param, shape, **design)
    return _png_response(_encode_png(image), headers=_range_headers(lo, hi))


def _range_headers(lo, hi):
    """``X-Range-Min`` / ``X-Range-Max`` (float32 values, 7 significant digits)."""
    return {"X-Range-Min": f"{float(lo):.7g}", "X-Range-Max": f"{float(hi):.7g}"}


@bp.post("/images/<image_id>/style-map")
def post_style_map(image_id):
    from painter.errors import StyleError
    from painter.studio import work_shape
    from painter.style import Style, get_preset

    image = _owned_image(image_id)
    body = read_json_object()
    known = ("segmentation_id", "styles", "param", "max_size", "preset", "style")
    for key in body:
        if key not in known:
            raise bad_request(f"Unknown field {key!r}; known fields: {', '.join(known)}.",
                               key)
    for key in ("segmentation_id", "styles", "param"):
        if key not in body:
            raise bad_request(f"'{key}' is required.", key)
    if not isinstance(body["segmentation_id"], str):
        raise bad_request("'segmentation_id' must be a string, not "
                           f"{type_name(body['segmentation_id'])}.", "segmentation_id")
    check_region_styles_shape(body["styles"], "styles")
    preset_name = body.get("preset", "impressionist")
    if not isinstance(preset_name, str):
        raise bad_request(f"'preset' must be a string, not {type_name(preset_name)}.",
                           "preset")
    overrides = body.get("style", {})
    check_style_shape(overrides)
    param = _style_param(body["param"])
    max_size = _max_size(body)
    try:
        preset = get_preset(preset_name)
    except StyleError as exc:
        raise bad_value(str(exc), "preset") from None
    try:
        base = Style.from_dict(overrides, base=preset.style)
    except StyleError as exc:
        field = f"style.{exc.field}" if exc.field else "style"
        raise bad_value(str(exc), field) from None
    seg = owned_segmentation(image, body["segmentation_id"], field="segmentation_id")
    region_map = load_region_map(get_db(), seg)
    styles = region_styles(body["styles"], region_map.count, name="styles",
                           preset=preset.name, base_style=base)
    shape = work_shape((image.height, image.width), max_size)
    return _style_map_png(base, param, shape, regions=region_map,
                          region_styles={rid: s for rid, (_, s) in styles.items()})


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
    param = _style_param(request.args["param"])
    if getattr(job, "segmentation", None) is not None:
        raise ApiError(404, "not_found", "This painting was made by the segmentation-based "
                       "painter (from an evolution); it has no style map.")
    design = job.design or {}
    regions = design.get("regions")
    image = get_db().get(Image, job.image_id)
    if job.width and job.height:
        shape = (job.height, job.width)
    else:
        shape = work_shape((image.height, image.width), job.max_size)
    style = Style.from_dict(job.style)
    if not regions or not design.get("labels_blob_id"):
        return _style_map_png(style, param, shape)
    region_map = _job_region_map(get_db(), design, (image.height, image.width))
    styles = {int(k): Style.from_dict(v["style"]) for k, v in regions["styles"].items()}
    return _style_map_png(style, param, shape, regions=region_map, region_styles=styles)


def _job_region_map(session, design, shape):
    from painter.regions import RegionMap

    data, _, _ = read_blob(session, design["labels_blob_id"])
    return RegionMap.from_label_png(data, shape=shape)


@bp.post("/images/<image_id>/field-preview")
def post_field_preview(image_id):
    from painter.design import DesignError
    from painter.studio import field_preview

    image = _owned_image(image_id)
    body = read_json_object()
    known = ("elements", "segmentation_id", "zero_field_regions", "max_size")
    for key in body:
        if key not in known:
            raise bad_request(f"Unknown field {key!r}; known fields: {', '.join(known)}.",
                               key)
    elements = body.get("elements", [])
    check_elements_shape(elements)
    seg_id = body.get("segmentation_id")
    if seg_id is not None and not isinstance(seg_id, str):
        raise bad_request(f"'segmentation_id' must be a string or null, not "
                           f"{type_name(seg_id)}.", "segmentation_id")
    zero = body.get("zero_field_regions", [])
    check_id_list_shape(zero, "zero_field_regions")
    max_size = _max_size(body)
    region_map, labels, count = None, None, 1
    if seg_id is not None:
        seg = owned_segmentation(image, seg_id, field="segmentation_id")
        region_map = load_region_map(get_db(), seg)
        labels, count = region_map.labels, region_map.count
    parsed = check_elements(elements, (image.height, image.width), labels)
    zero = check_region_ids(zero, count, "zero_field_regions")
    try:
        preview, points = field_preview(_image_pixels(image), max_size=max_size,
                                        regions=region_map, elements=parsed,
                                        zero_field_regions=zero)
    except DesignError as exc:
        field = exc.field or "elements"
        raise bad_value(f"{field}: {exc}", field) from None
    png = _encode_png(preview)
    return jsonify({"preview_url": "data:image/png;base64," + base64.b64encode(png).decode(),
                    "width": int(preview.shape[1]), "height": int(preview.shape[0]),
                    "singularities": points})
