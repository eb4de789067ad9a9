"""Projects in the database: create, save, duplicate, delete, export and import.

A project row holds the studio's document without bytes; its photo is an
``images`` row and its regions a ``segmentations`` row that the document names
(``regions.segmentation_id``).  An exported file embeds both (base64 PNGs) and
the records of the paintings made; an import stores them again as the
importing owner's image and segmentation.
"""

from __future__ import annotations

import copy

from flask import current_app
from sqlalchemy import select

from ..db import get_db, new_id, read_blob, store_blob
from ..errors import ApiError
from ..http import bad_value, not_found, owned
from ..identity import ensure_owner
from ..limits import decode_slot
from ..models import Blob, Image, Job, Project, Segmentation, utcnow
from ..quotas import check_storage_quota
from ..storage import delete_project
from .validation import check_document, project_error

__all__ = [
    "create_project",
    "duplicate_project",
    "export_project",
    "import_project",
    "owned_project",
    "owner_projects",
    "project_paintings",
    "remove_project",
    "save_project",
]


def owned_project(project_id):
    """The requesting owner's project (404 for another owner's or a missing one)."""
    return owned(Project, project_id, "project")


def owner_projects(owner_id):
    """The owner's projects, the latest saved first."""
    return get_db().scalars(select(Project).where(Project.owner_id == owner_id)
                            .order_by(Project.updated_at.desc(), Project.id)).all()


def project_paintings(project):
    """The owner's painting rows the project's document lists, in its order (deleted
    ones left out)."""
    ids = [p.get("id") for p in project.document.get("paintings") or [] if isinstance(p, dict)]
    ids = [i for i in ids if isinstance(i, str)]
    if not ids:
        return []
    rows = {job.id: job for job in get_db().scalars(
        select(Job).where(Job.id.in_(ids), Job.owner_id == project.owner_id,
                          Job.image_id == project.image_id)).all()}
    return [rows[i] for i in ids if i in rows]


def _check_references(image, document):
    seg_id = (document.get("regions") or {}).get("segmentation_id")
    if seg_id is not None:
        seg = get_db().get(Segmentation, seg_id)
        if seg is None or seg.owner_id != image.owner_id:
            raise not_found("segmentation", "document.regions.segmentation_id")
        if seg.image_id != image.id:
            raise bad_value("The segmentation in 'document.regions.segmentation_id' belongs "
                            "to another image.", "document.regions.segmentation_id")


def create_project(owner_id, image, *, name, document=None):
    """A new project of ``image`` (committed)."""
    _, stored = check_document(document or {}, name=name)
    _check_references(image, stored)
    stored["photo"] = {"width": image.width, "height": image.height}
    now = utcnow()
    project = Project(id=new_id(), owner_id=owner_id, image_id=image.id, name=name,
                      document=stored, created_at=now, updated_at=now, revision=0)
    db = get_db()
    db.add(project)
    db.commit()
    return project


def save_project(project, *, name=None, document=None, job_id=..., revision=None):
    """Save a project's new name, document and running job (committed).

    With ``revision``, the save applies only if the project is still at that
    revision (409 ``stale_revision`` otherwise: another tab saved since).
    """
    if revision is not None and revision != project.revision:
        raise ApiError(409, "stale_revision", f"The project was saved since (revision "
                       f"{project.revision}, not {revision}); load it again.")
    image = get_db().get(Image, project.image_id)
    if name is not None:
        project.name = name
    if document is not None:
        _, stored = check_document(document, name=project.name)
        _check_references(image, stored)
        stored["photo"] = {"width": image.width, "height": image.height}
        project.document = stored
    elif name is not None:
        project.document = {**project.document, "name": name}
    if job_id is not ...:
        if job_id is not None:
            owned(Job, job_id, "painting", "job_id")
        project.job_id = job_id
    project.revision += 1
    project.updated_at = utcnow()
    get_db().commit()
    return project


def _copy_segmentation(seg):
    data, media_type, _ = read_blob(get_db(), seg.blob_id)
    blob = store_blob(get_db(), data, kind="segmentation", media_type=media_type)
    now = utcnow()
    return Segmentation(id=new_id(), owner_id=seg.owner_id, image_id=seg.image_id,
                        method=seg.method, granularity=seg.granularity, blob_id=blob.id,
                        width=seg.width, height=seg.height, regions=copy.deepcopy(seg.regions),
                        created_at=now, updated_at=now)


def duplicate_project(project, *, name=None):
    """A copy of ``project`` on the same photo, with a segmentation of its own (so
    editing one's regions leaves the other's alone); committed."""
    db = get_db()
    document = copy.deepcopy(project.document)
    regions = document.get("regions") or {}
    seg_id = regions.get("segmentation_id")
    if seg_id is not None:
        seg = db.get(Segmentation, seg_id)
        if seg is None:
            regions["segmentation_id"] = None
        else:
            check_storage_quota(project.owner_id, db.get(Blob, seg.blob_id).size)
            copied = _copy_segmentation(seg)
            db.add(copied)
            regions["segmentation_id"] = copied.id
    name = name or f"{project.name} (copy)"[:200]
    document["name"] = name
    now = utcnow()
    twin = Project(id=new_id(), owner_id=project.owner_id, image_id=project.image_id,
                   name=name, document=document, created_at=now, updated_at=now, revision=0)
    db.add(twin)
    db.commit()
    return twin


def remove_project(project):
    """Delete a project and what only it uses (:func:`server.storage.delete_project`)."""
    return delete_project(get_db(), project)


def _painting_record(job):
    from ..paintings.stored import stored_painting

    stored = stored_painting(job)
    return {"id": job.id, "status": job.status, "painter": stored.painter,
            "preset": job.preset or None, "params": stored.params, "seed": job.seed,
            "max_size": job.max_size, "ordering": job.ordering, "lighting": job.lighting,
            "created_at": job.created_at.isoformat().replace("+00:00", "Z")}


def export_project(project):
    """The project as one self-contained file (photo and labels embedded, base64)."""
    from painter.project import FORMAT, VERSION, encode_base64

    db = get_db()
    image = db.get(Image, project.image_id)
    data, media_type, _ = read_blob(db, image.blob_id)
    document = copy.deepcopy(project.document)
    out = {"format": FORMAT, "version": VERSION, **document, "name": project.name,
           "photo": {"media_type": media_type, "width": image.width, "height": image.height,
                     "data": encode_base64(data)}}
    regions = out.get("regions")
    if regions is not None:
        seg_id = regions.pop("segmentation_id", None)
        seg = db.get(Segmentation, seg_id) if seg_id else None
        if seg is not None and seg.owner_id == project.owner_id:
            labels, _, _ = read_blob(db, seg.blob_id)
            regions["labels"] = encode_base64(labels)
            regions["regions"] = [{k: r[k] for k in ("id", "name", "color") if k in r}
                                  for r in seg.regions]
            regions.setdefault("method", seg.method)
            if seg.granularity is not None:
                regions.setdefault("granularity", seg.granularity)
    records = {job.id: _painting_record(job) for job in project_paintings(project)}
    out["paintings"] = [records.get(p.get("id"), p) for p in out.get("paintings") or []
                        if isinstance(p, dict)]
    return out


def import_project(owner_id, data):
    """Store an exported project as the owner's: its photo, its regions and the project.

    Returns
    -------
    Project
    """
    from painter.errors import ImageDecodeError, ImageTooLarge, UnsupportedImageFormat
    from painter.imageio import check_upload
    from painter.project import ProjectError, parse_project
    from painter.regions import RegionError, RegionMap

    from ..regions.service import regions_json

    try:
        project = parse_project(data, require_photo=True)
    except ProjectError as exc:
        raise project_error(exc, prefix="") from None
    config = current_app.config
    try:
        with decode_slot():
            # Checked as an upload is, and kept as it is (as uploads are): an
            # exported import exports the same photo bytes again.
            checked = check_upload(project.photo, max_pixels=config["MAX_IMAGE_PIXELS"],
                                   max_frames=config["MAX_IMAGE_FRAMES"],
                                   thumbnail_size=config["IMAGE_THUMBNAIL_SIZE"])
    except UnsupportedImageFormat as exc:
        raise ApiError(415, "unsupported_media_type", f"photo.data: {exc}",
                       field="photo.data") from None
    except (ImageTooLarge, ImageDecodeError) as exc:
        raise ApiError(422, "invalid_image", f"photo.data: {exc}", field="photo.data") from None
    width, height = checked.width, checked.height
    if project.photo_size is not None and project.photo_size != (width, height):
        raise bad_value(f"'photo' says {project.photo_size[0]} x {project.photo_size[1]} px "
                        f"but the image is {width} x {height}.", "photo")
    region_map = None
    if project.labels is not None:
        try:
            with decode_slot():
                region_map = RegionMap.from_label_png(project.labels, shape=(height, width),
                                                      max_pixels=config["MAX_IMAGE_PIXELS"])
        except (RegionError, ImageDecodeError, ImageTooLarge, UnsupportedImageFormat) as exc:
            raise bad_value(f"'regions.labels': {exc}", "regions.labels") from None
    photo = bytes(project.photo)
    check_storage_quota(owner_id, len(photo) + len(checked.thumbnail)
                        + len(project.labels or b""))
    ensure_owner(owner_id)
    db = get_db()
    blob = store_blob(db, photo, kind="upload", media_type=checked.media_type)
    thumbnail = store_blob(db, checked.thumbnail, kind="upload.thumbnail",
                           media_type="image/jpeg")
    db.flush()
    image = Image(id=new_id(), owner_id=owner_id, blob_id=blob.id, width=width, height=height,
                  thumbnail_blob_id=thumbnail.id,
                  display_blob_id=blob.id if checked.browser_ready else None)
    db.add(image)
    document = copy.deepcopy(project.document)
    if region_map is not None:
        from painter.regions import Region

        listed = project.regions.get("regions") or []
        if len(listed) == region_map.count:
            region_map = RegionMap(region_map.labels, tuple(
                Region(r["id"], r["name"], tuple(r["color"])) for r in listed))
        now = utcnow()
        labels = store_blob(db, region_map.to_label_png(), kind="segmentation",
                            media_type="image/png")
        seg = Segmentation(id=new_id(), owner_id=owner_id, image_id=image.id,
                           method=project.regions.get("method") or "labels",
                           granularity=project.regions.get("granularity"), blob_id=labels.id,
                           width=width, height=height, regions=regions_json(region_map),
                           created_at=now, updated_at=now)
        db.add(seg)
        document["regions"]["segmentation_id"] = seg.id
        document["regions"]["regions"] = [{k: r[k] for k in ("id", "name", "color")}
                                          for r in seg.regions]
    elif document.get("regions") is not None:
        document["regions"]["segmentation_id"] = None
    # The paintings of another owner's server are records, not this server's resources.
    document["paintings"] = [{**p, "imported": True} for p in project.paintings]
    document["photo"] = {"width": width, "height": height}
    db.flush()
    now = utcnow()
    row = Project(id=new_id(), owner_id=owner_id, image_id=image.id, name=project.name,
                  document=document, created_at=now, updated_at=now, revision=0)
    db.add(row)
    db.commit()
    return row
