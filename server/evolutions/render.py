"""The worker body of a candidate's preview: render it at ``evo.preview_size`` and
store the PNG, idempotently (the update is conditional on the candidate not
being done yet).

A render message is a token of the fair scheduler (:func:`server.scheduling.run_token`):
its delivery runs the fairest queued work, a render or a painting of any
owner, which is its own candidate when its owner's turn has come."""

from __future__ import annotations

import datetime as dt
import time

from flask import current_app
from sqlalchemy import and_, or_, update

from ..db import get_db, store_blob
from ..models import Evolution, EvolutionCandidate, Image, utcnow
from .cache import preview_cache, preview_pixels
from .ga import decoded, load_space, space_painter

__all__ = ["render_candidate", "claim_render", "render_claimed", "SEGMENTATION"]

#: The painter whose candidates share the image's cached segmentation.
SEGMENTATION = "segmentation"


def _prepared(image, size):
    from painter.painters.segmentation import prepare

    return preview_cache().get(("segmented", image.id, size),
                               lambda: prepare(preview_pixels(image, size), max_size=size))


def _render(evo, image, genome):
    """PNG bytes of one candidate at preview size, painted by the session's painter.

    The segmentation painter paints from the image's cached segmentation
    (:func:`_prepared`; the same painting :func:`painter.painters.registry.paint_with`
    gives, without segmenting the photo again for every candidate); every other
    painter through the registry.
    """
    from painter.imageio import encode_png
    from painter.painters.registry import paint_with

    space = load_space(evo)
    painter, params = space_painter(space), decoded(space, genome)
    if painter == SEGMENTATION:
        from painter.painters.segmentation import paint_segmented

        painting = paint_segmented(_prepared(image, evo.preview_size), params, seed=evo.seed)
    else:
        painting = paint_with(painter, preview_pixels(image, evo.preview_size), params,
                              seed=evo.seed)
    return encode_png(painting.canvas)


def render_candidate(candidate_id):
    """Render one candidate's preview and store it (idempotent; a message's delivery
    goes through :func:`server.scheduling.run_token`, which picks the fairest work).

    Returns
    -------
    str
        ``"done"``, ``"failed"``, or ``"skipped"`` (missing or done already, being
        rendered, or stored meanwhile by a duplicate delivery).
    """
    if not claim_render(candidate_id, redelivery=True):
        return "skipped"
    return render_claimed(candidate_id)


def claim_render(candidate_id, *, redelivery=False):
    """Mark a queued candidate as rendering (conditional: one claim wins); with
    ``redelivery``, also one that failed or whose render lost its worker (running
    longer than ``JOB_STALE_AFTER``), as a message delivered again may find it."""
    db = get_db()
    now = utcnow()
    cand = EvolutionCandidate
    if redelivery:
        stale = now - dt.timedelta(seconds=current_app.config["JOB_STALE_AFTER"])
        claimable = or_(cand.status.in_(("queued", "failed")),
                        and_(cand.status == "running",
                             or_(cand.started_at.is_(None), cand.started_at < stale)))
    else:
        claimable = cand.status == "queued"
    result = db.execute(update(cand).where(cand.id == candidate_id, claimable)
                        .values(status="running", started_at=now))
    db.commit()
    return result.rowcount == 1


def render_claimed(candidate_id):
    """Render a claimed candidate and store its PNG; returns ``"done"``,
    ``"failed"`` or ``"skipped"`` (gone, or stored meanwhile)."""
    from painter.errors import PainterError

    db = get_db()
    cand = db.get(EvolutionCandidate, candidate_id)
    if cand is None or cand.status == "done":
        return "skipped"
    evo = db.get(Evolution, cand.evolution_id)
    image = db.get(Image, evo.image_id) if evo is not None else None
    if image is None:
        return "skipped"
    started = time.perf_counter()
    try:
        png = _render(evo, image, cand.genome)
    except (PainterError, ValueError) as exc:
        db.rollback()
        db.execute(update(EvolutionCandidate)
                   .where(EvolutionCandidate.id == candidate_id,
                          EvolutionCandidate.status != "done")
                   .values(status="failed", error_message=str(exc)[:2000]))
        db.commit()
        return "failed"
    seconds = time.perf_counter() - started
    blob = store_blob(db, png, kind="evolve.candidate", media_type="image/png")
    db.flush()
    result = db.execute(update(EvolutionCandidate)
                        .where(EvolutionCandidate.id == candidate_id,
                               EvolutionCandidate.status != "done")
                        .values(status="done", blob_id=blob.id,
                                render_seconds=round(seconds, 6), error_message=None))
    if result.rowcount != 1:
        db.rollback()
        return "skipped"
    db.commit()
    return "done"
