"""The worker body of a candidate's preview: render it at ``evo.preview_size`` and
store the PNG, idempotently (the update is conditional on the candidate not
being done yet)."""

from __future__ import annotations

import time

from sqlalchemy import update

from ..db import get_db, store_blob
from ..models import Evolution, EvolutionCandidate, Image
from .cache import preview_cache, preview_pixels
from .ga import decoded, load_space, space_painter

__all__ = ["render_candidate", "SEGMENTATION"]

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
    """Render one candidate's preview and store it (idempotent).

    Returns
    -------
    str
        ``"done"``, ``"failed"``, or ``"skipped"`` (missing or done already,
        or stored meanwhile by a duplicate delivery).
    """
    from painter.errors import PainterError

    db = get_db()
    cand = db.get(EvolutionCandidate, candidate_id)
    if cand is None or cand.status == "done":
        return "skipped"
    db.execute(update(EvolutionCandidate)
               .where(EvolutionCandidate.id == candidate_id,
                      EvolutionCandidate.status != "done")
               .values(status="running"))
    db.commit()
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
