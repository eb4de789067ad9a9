"""Segmentations: owned by an image's owner, stored as a 16-bit label PNG blob
(value = region id, :meth:`painter.regions.maps.RegionMap.to_label_png`) at the
image's full size, with the regions' metadata as JSON; made by the engine
(:func:`painter.regions.segmentation.segment`) or from drawn shapes."""

from __future__ import annotations

from sqlalchemy import delete, select

from ..db import get_db, read_blob, store_blob
from ..http import ApiError, not_found, owned
from ..limits import check_shape_work, decode_slot
from ..models import Blob, Job, Segmentation, utcnow
from .validation import region_error

__all__ = ["owned_segmentation", "load_region_map", "stored_region_map", "save",
           "regions_json", "from_shapes", "segment_image", "SEGMENT_MAX_SIZE"]

#: Longest side of the copy the automatic segmentation runs on.
SEGMENT_MAX_SIZE = 512


def owned_segmentation(image, seg_id, field=None):
    """The owner's segmentation ``seg_id`` of ``image``.

    Raises
    ------
    ApiError
        404 when it is not the owner's (or, with no ``field``, of another
        image); 422 naming ``field`` when it belongs to another image.
    """
    seg = owned(Segmentation, seg_id, "segmentation", field)
    if seg.image_id != image.id:
        if field is None:
            raise not_found("segmentation")
        raise ApiError(422, "invalid_value", f"The segmentation in '{field}' belongs to "
                       "another image.", field=field)
    return seg


def load_region_map(session, seg):
    """The :class:`~painter.regions.maps.RegionMap` of a segmentation row (full image size)."""
    from painter.regions import Region, RegionMap

    labels = stored_region_map(session, seg.blob_id, (seg.height, seg.width)).labels
    regions = tuple(Region(r["id"], r["name"], r["color"]) for r in seg.regions)
    return RegionMap(labels, regions)


def stored_region_map(session, blob_id, shape):
    """The :class:`~painter.regions.maps.RegionMap` of a stored label PNG (default names)."""
    from painter.regions import RegionMap

    data, _, _ = read_blob(session, blob_id)
    return RegionMap.from_label_png(data, shape=shape)


def regions_json(region_map):
    """The ``regions`` JSON of a segmentation: id, name, colour and area of each."""
    areas = region_map.areas()
    return [{**r.to_dict(), "area": int(areas[r.id])} for r in region_map.regions]


def referenced_by_job(session, seg, blob_id):
    """Whether a painting job paints with the label blob ``blob_id`` (so it is kept)."""
    rows = session.scalars(select(Job.design).where(Job.image_id == seg.image_id,
                                                    Job.design.is_not(None))).all()
    return any((d or {}).get("labels_blob_id") == blob_id for d in rows)


def save(seg, region_map, *, method, granularity):
    """Store ``region_map`` as the labels of ``seg`` (added, committed)."""
    session = get_db()
    old_blob = seg.blob_id
    blob = store_blob(session, region_map.to_label_png(), kind="segmentation",
                      media_type="image/png")
    session.flush()
    seg.blob_id = blob.id
    seg.method = method
    seg.granularity = granularity
    seg.regions = regions_json(region_map)
    seg.updated_at = utcnow()
    session.add(seg)
    session.flush()
    if old_blob is not None and not referenced_by_job(session, seg, old_blob):
        session.execute(delete(Blob).where(Blob.id == old_blob))
    session.commit()
    return seg


def from_shapes(shapes, image, base=None):
    """The region map drawn by ``shapes`` on ``image`` (422 naming the bad shape),
    over the segmentation ``base`` of the image when given (its id; 404 / 422
    naming ``base`` when it is not the owner's or another image's)."""
    from painter.regions import RegionError, RegionMap

    check_shape_work(shapes, (image.height, image.width))
    base_map = None
    if base is not None:
        base_map = load_region_map(get_db(), owned_segmentation(image, base, field="base"))
    try:
        return RegionMap.from_shapes(shapes, shape=(image.height, image.width), base=base_map)
    except RegionError as exc:
        raise region_error(exc, "shapes") from None


def segment_image(image, method, granularity):
    """The automatic segmentation of ``image`` (computed at :data:`SEGMENT_MAX_SIZE`)."""
    from painter.regions import RegionError, segment

    from ..images.service import image_pixels

    try:
        with decode_slot():
            return segment(image_pixels(image), method=method, granularity=granularity,
                           max_size=SEGMENT_MAX_SIZE)
    except RegionError as exc:
        raise region_error(exc, "method") from None


def new_segmentation(image, region_map, *, method, granularity):
    """A new segmentation row of ``image`` holding ``region_map`` (stored, committed)."""
    from ..db import new_id

    now = utcnow()
    seg = Segmentation(id=new_id(), owner_id=image.owner_id, image_id=image.id,
                       width=image.width, height=image.height, created_at=now,
                       updated_at=now, method=method, granularity=granularity, regions=[])
    seg.blob_id = None
    return save(seg, region_map, method=method, granularity=granularity)


def create_segmentation(params):
    """The deferred work of ``POST .../segmentations`` by ``method`` (a worker runs it,
    :mod:`server.work`): ``params`` ``{"image_id", "method", "granularity"}``; returns
    ``{"image_id", "segmentation_id"}`` (the image gone: 404)."""
    from ..models import Image

    image = get_db().get(Image, params["image_id"])
    if image is None:
        raise not_found("image")
    region_map = segment_image(image, params["method"], params["granularity"])
    seg = new_segmentation(image, region_map, method=params["method"],
                           granularity=params["granularity"])
    return {"image_id": image.id, "segmentation_id": seg.id}
