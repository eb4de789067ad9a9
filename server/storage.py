"""What an owner stores, and deleting it: per-owner storage, resource deletion with
its blobs, and the garbage collection of ``painterly gc``.

Blobs are shared bytes without an owner column; a blob belongs to whoever
references it: an image (its PNG), a painting job (its results, and the label
PNG of a segmentation it painted with, named in ``jobs.design``), a
segmentation (its labels) or an evolution's candidate (its preview).
Deleting a resource deletes its rows (the foreign keys cascade from owners and
images down) and then the blobs that nothing references any more.

Retention: an anonymous owner (a browser session, no API token) whose last
activity (its newest image, painting, segmentation, evolution or project save, or its
creation) is older than ``ANONYMOUS_RETENTION_DAYS`` is deleted with all it
made by :func:`collect_garbage` (``painterly gc``); owners with a token are
kept until they delete their resources.  Blobs referenced by nothing (left by
an interrupted request, or the labels of a painting deleted after its
segmentation changed) are swept too, once an hour old.
"""

from __future__ import annotations

import datetime as dt
import logging

from sqlalchemy import delete, func, select, update

from .db import blob_folder, remove_blob_files
from .models import (
    ACTIVE_STATUSES,
    Blob,
    Evolution,
    EvolutionCandidate,
    Image,
    Job,
    Owner,
    Project,
    Result,
    Segmentation,
    Token,
    Work,
    utcnow,
)

__all__ = ["storage_used", "delete_image", "delete_project", "delete_evolution",
           "delete_segmentation",
           "delete_owner", "collect_garbage", "ORPHAN_GRACE"]

log = logging.getLogger(__name__)

#: A blob referenced by nothing is swept only once this old (a request may be
#: between storing it and referencing it).
ORPHAN_GRACE = dt.timedelta(hours=1)


def _size_of(db, query):
    return int(db.scalar(select(func.coalesce(func.sum(Blob.size), 0))
                         .where(Blob.id.in_(query))) or 0)


def _owner_blob_queries(owner_id):
    return (select(Image.blob_id).where(Image.owner_id == owner_id),
            select(Image.thumbnail_blob_id).where(Image.owner_id == owner_id,
                                                  Image.thumbnail_blob_id.is_not(None)),
            select(Image.display_blob_id).where(Image.owner_id == owner_id,
                                                Image.display_blob_id.is_not(None)),
            select(Result.blob_id).join(Job, Job.id == Result.job_id)
            .where(Job.owner_id == owner_id),
            select(Segmentation.blob_id).where(Segmentation.owner_id == owner_id),
            select(EvolutionCandidate.blob_id)
            .join(Evolution, Evolution.id == EvolutionCandidate.evolution_id)
            .where(Evolution.owner_id == owner_id, EvolutionCandidate.blob_id.is_not(None)))


def storage_used(db, owner_id):
    """Bytes of the blobs ``owner_id``'s images, paintings, segmentations and
    candidate previews hold."""
    return sum(_size_of(db, query) for query in _owner_blob_queries(owner_id))


def _label_blob_ids(designs):
    return {d.get("labels_blob_id") for d in designs if d} - {None}


def _referenced(db, blob_ids):
    """The ids among ``blob_ids`` that some row still references."""
    if not blob_ids:
        return set()
    ids = list(blob_ids)
    found = set()
    for column in (Image.blob_id, Image.thumbnail_blob_id, Image.display_blob_id,
                   Result.blob_id, Segmentation.blob_id, EvolutionCandidate.blob_id):
        found |= set(db.scalars(select(column).where(column.in_(ids))).all())
    designs = db.scalars(select(Job.design).where(Job.design.is_not(None))).all()
    return found | (_label_blob_ids(designs) & set(ids))


def _drop_blobs(db, blob_ids):
    """Delete the blobs of ``blob_ids`` nothing references, commit, then remove the
    files of file-backed ones; returns their bytes."""
    blob_ids = set(blob_ids) - {None}
    unused = list(blob_ids - _referenced(db, blob_ids))
    size, paths = 0, []
    if unused:
        size = _size_of(db, select(Blob.id).where(Blob.id.in_(unused)))
        paths = db.scalars(select(Blob.path).where(Blob.id.in_(unused),
                                                   Blob.path.is_not(None))).all()
        db.execute(delete(Blob).where(Blob.id.in_(unused)))
    db.commit()
    remove_blob_files(paths)
    return size


def _blobs_of_jobs(db, where):
    rows = db.execute(select(Result.blob_id).join(Job, Job.id == Result.job_id)
                      .where(where)).scalars().all()
    designs = db.scalars(select(Job.design).where(where, Job.design.is_not(None))).all()
    return set(rows) | _label_blob_ids(designs)


def _blobs_of_evolutions(db, where):
    return set(db.scalars(select(EvolutionCandidate.blob_id)
                          .join(Evolution, Evolution.id == EvolutionCandidate.evolution_id)
                          .where(where, EvolutionCandidate.blob_id.is_not(None))).all())


def _cancel_active(db, where):
    db.execute(update(Job).where(where, Job.status.in_(ACTIVE_STATUSES))
               .values(status="cancelled", stage="cancelled", claim=None,
                       finished_at=utcnow()))


#: Prefixes of the cache keys of blobs made of one image: ``<prefix><image id>:...``
#: (``server.salience``'s overlays, ``server.previews``' preset thumbnails).
IMAGE_CACHE_PREFIXES = ("salience:", "preset-thumb:")


def _salience_overlays(db, image_ids):
    """The kept blobs made of images: salience overlays and preset thumbnails (blobs
    keyed ``<prefix><image id>:...``, :data:`IMAGE_CACHE_PREFIXES`)."""
    found = set()
    for image_id in image_ids:
        for prefix in IMAGE_CACHE_PREFIXES:
            found |= set(db.scalars(select(Blob.id).where(
                Blob.cache_key.like(f"{prefix}{image_id}:%"))).all())
    return found


def delete_image(db, image):
    """Delete an image with everything made of it: its paintings (running ones are
    cancelled first), segmentations and evolutions, and their blobs (committed).

    Returns
    -------
    int
        Bytes of blobs freed.
    """
    blobs = ({image.blob_id, image.thumbnail_blob_id, image.display_blob_id}
             | _blobs_of_jobs(db, Job.image_id == image.id))
    blobs |= set(db.scalars(select(Segmentation.blob_id)
                            .where(Segmentation.image_id == image.id)).all())
    blobs |= _blobs_of_evolutions(db, Evolution.image_id == image.id)
    blobs |= _salience_overlays(db, [image.id])
    _cancel_active(db, Job.image_id == image.id)
    db.commit()
    evo_ids = select(Evolution.id).where(Evolution.image_id == image.id)
    db.execute(delete(EvolutionCandidate).where(EvolutionCandidate.evolution_id.in_(evo_ids)))
    db.execute(delete(Evolution).where(Evolution.image_id == image.id))
    job_ids = select(Job.id).where(Job.image_id == image.id)
    db.execute(delete(Result).where(Result.job_id.in_(job_ids)))
    db.execute(delete(Job).where(Job.image_id == image.id))
    db.execute(delete(Segmentation).where(Segmentation.image_id == image.id))
    db.execute(delete(Project).where(Project.image_id == image.id))
    db.execute(delete(Image).where(Image.id == image.id))
    return _drop_blobs(db, blobs)


def _project_references(db, projects):
    """The segmentation and painting ids the documents of ``projects`` name."""
    segs, jobs = set(), set()
    for project in projects:
        document = project.document or {}
        seg = (document.get("regions") or {}).get("segmentation_id")
        if seg:
            segs.add(seg)
        studio = document.get("studio") or {}
        jobs |= {p.get("id") for p in document.get("paintings") or [] if isinstance(p, dict)}
        jobs.add(project.job_id or studio.get("job_id"))
    return segs, jobs - {None}


def delete_project(db, project):
    """Delete a project with what only it uses (committed): with its photo, everything
    made of the photo (:func:`delete_image`), unless another project of the owner keeps
    the photo; then its segmentation and paintings that no other project names.

    Returns
    -------
    int
        Bytes of blobs freed.
    """
    others = db.scalars(select(Project).where(Project.image_id == project.image_id,
                                              Project.id != project.id)).all()
    if not others:
        db.execute(delete(Project).where(Project.id == project.id))
        image = db.get(Image, project.image_id)
        if image is None:
            db.commit()
            return 0
        return delete_image(db, image)
    segs, jobs = _project_references(db, [project])
    kept_segs, kept_jobs = _project_references(db, others)
    segs, jobs = segs - kept_segs, jobs - kept_jobs
    where = (Job.id.in_(jobs) & (Job.owner_id == project.owner_id)
             & (Job.image_id == project.image_id))
    blobs = _blobs_of_jobs(db, where)
    blobs |= set(db.scalars(select(Segmentation.blob_id).where(
        Segmentation.id.in_(segs), Segmentation.image_id == project.image_id)).all())
    _cancel_active(db, where)
    db.commit()
    db.execute(delete(Result).where(Result.job_id.in_(select(Job.id).where(where))))
    db.execute(delete(Job).where(where))
    db.execute(delete(Segmentation).where(Segmentation.id.in_(segs),
                                          Segmentation.image_id == project.image_id))
    db.execute(delete(Project).where(Project.id == project.id))
    return _drop_blobs(db, blobs)


def delete_evolution(db, evo):
    """Delete an evolution, its candidates and their previews (committed); the
    painting it was finished into is a resource of its own and stays."""
    blobs = _blobs_of_evolutions(db, Evolution.id == evo.id)
    db.execute(delete(EvolutionCandidate).where(EvolutionCandidate.evolution_id == evo.id))
    db.execute(delete(Evolution).where(Evolution.id == evo.id))
    return _drop_blobs(db, blobs)


def delete_segmentation(db, seg):
    """Delete a segmentation and its label PNG, unless a painting paints with it
    (committed)."""
    blob_id = seg.blob_id
    db.execute(delete(Segmentation).where(Segmentation.id == seg.id))
    return _drop_blobs(db, {blob_id})


def delete_owner(db, owner_id):
    """Delete an owner and all it made, blobs included (committed); returns bytes freed."""
    blobs = set()
    for query in _owner_blob_queries(owner_id):
        blobs |= set(db.scalars(query).all())
    blobs |= _blobs_of_jobs(db, Job.owner_id == owner_id)
    blobs |= _salience_overlays(db, db.scalars(select(Image.id)
                                               .where(Image.owner_id == owner_id)).all())
    _cancel_active(db, Job.owner_id == owner_id)
    db.commit()
    evo_ids = select(Evolution.id).where(Evolution.owner_id == owner_id)
    db.execute(delete(EvolutionCandidate).where(EvolutionCandidate.evolution_id.in_(evo_ids)))
    db.execute(delete(Evolution).where(Evolution.owner_id == owner_id))
    job_ids = select(Job.id).where(Job.owner_id == owner_id)
    db.execute(delete(Result).where(Result.job_id.in_(job_ids)))
    db.execute(delete(Job).where(Job.owner_id == owner_id))
    db.execute(delete(Segmentation).where(Segmentation.owner_id == owner_id))
    db.execute(delete(Project).where(Project.owner_id == owner_id))
    db.execute(delete(Image).where(Image.owner_id == owner_id))
    db.execute(delete(Token).where(Token.owner_id == owner_id))
    db.execute(delete(Work).where(Work.owner_id == owner_id))
    db.execute(delete(Owner).where(Owner.id == owner_id))
    return _drop_blobs(db, blobs)


def _last_activity(db, owner_id, created_at):
    times = [created_at]
    for column, owner in ((Image.created_at, Image.owner_id), (Job.created_at, Job.owner_id),
                          (Segmentation.updated_at, Segmentation.owner_id),
                          (Evolution.updated_at, Evolution.owner_id),
                          (Project.updated_at, Project.owner_id)):
        times.append(db.scalar(select(func.max(column)).where(owner == owner_id)))
    return max(t for t in times if t is not None)


def collect_garbage(db, *, retention_days, now=None, dry_run=False):
    """Delete expired anonymous owners and unreferenced blobs (``painterly gc``).

    Parameters
    ----------
    db : sqlalchemy.orm.Session
    retention_days : float
        An owner without an API token inactive for longer is deleted.
    now : datetime, optional
    dry_run : bool
        Count, delete nothing.

    Returns
    -------
    dict
        ``owners`` (ids deleted), ``orphan_blobs`` (count), ``bytes_freed``.
    """
    now = now or utcnow()
    cutoff = now - dt.timedelta(days=float(retention_days))
    with_token = select(Token.owner_id)
    candidates = db.execute(select(Owner.id, Owner.created_at)
                            .where(Owner.id.not_in(with_token), Owner.created_at < cutoff)).all()
    expired = [owner_id for owner_id, created_at in candidates
               if _last_activity(db, owner_id, created_at) < cutoff]
    freed = 0
    if not dry_run:
        for owner_id in expired:
            freed += delete_owner(db, owner_id)
    orphans = db.scalars(select(Blob.id).where(Blob.cache_key.is_(None),
                                               Blob.created_at < now - ORPHAN_GRACE)).all()
    orphans = set(orphans) - _referenced(db, orphans)
    if orphans:
        if dry_run:
            freed += _size_of(db, select(Blob.id).where(Blob.id.in_(list(orphans))))
        else:
            freed += _drop_blobs(db, orphans)
    files, file_bytes = _orphan_files(db, now, dry_run)
    freed += file_bytes
    if expired or orphans or files:
        log.info("gc: %d expired owner(s), %d unreferenced blob(s), %d stray file(s), %d bytes",
                 len(expired), len(orphans), files, freed)
    return {"owners": expired, "orphan_blobs": len(orphans), "orphan_files": files,
            "bytes_freed": freed, "dry_run": bool(dry_run)}


def _orphan_files(db, now, dry_run):
    """Files of the blob folder no blob row names (a worker that died between
    writing an export and committing its row), once ``ORPHAN_GRACE`` old."""
    import os

    folder = blob_folder()
    if not os.path.isdir(folder):
        return 0, 0
    known = set(db.scalars(select(Blob.path).where(Blob.path.is_not(None))).all())
    cutoff = (now - ORPHAN_GRACE).timestamp()
    count = size = 0
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            if os.path.relpath(path, folder) in known:
                continue
            stat = os.stat(path)
            if stat.st_mtime >= cutoff:
                continue
            count += 1
            size += stat.st_size
            if not dry_run:
                os.unlink(path)
    return count, size
