"""Sessions on the web side: start, rate, undo, finish into a painting job, and
hand each generation's renders to the workers.

Rating and undo are conditional updates on the session's ``revision``: of two
racing requests one wins and the other gets 409 ``conflict``.
"""

from __future__ import annotations

import logging

from flask import current_app
from sqlalchemy import select, update

from ..celery_app import PUBLISH_RETRY, celery_app
from ..db import get_db, is_id, new_id
from ..http import conflict, iso, queue_unavailable
from ..identity import ensure_owner
from ..models import Evolution, EvolutionCandidate, Job, utcnow
from ..paintings import service as paintings
from ..quotas import check_job_quota, check_render_quota, check_storage_quota
from .ga import (
    decoded_params,
    history,
    load_ga,
    load_space,
    new_ga,
    parse_space,
    rating_key,
    remember_ga,
    space_name,
    space_painter,
)
from .tasks import EVOLVE_TASK

__all__ = ["start", "rate", "undo", "finish", "current_candidates", "publish"]

log = logging.getLogger(__name__)


def start(owner_id, image, painter, preset, seed, options=None, preview_size=None):
    """A new session on ``image`` searching ``painter``'s parameters from ``preset`` (or
    its defaults) with the search ``options`` (InteractiveGA's keyword options),
    its candidates rendered at ``preview_size`` px (default ``EVOLVE_PREVIEW_SIZE``);
    committed, its first candidates queued and published."""
    ensure_owner(owner_id)
    try:
        ga = new_ga(painter, preset, seed, options)
    except ValueError as exc:
        from ..http import bad_value

        raise bad_value(f"The search options do not fit: {exc}", "search") from None
    check_render_quota(owner_id, len(ga.candidates))
    check_storage_quota(owner_id)
    db = get_db()
    now = utcnow()
    if preview_size is None:
        preview_size = int(current_app.config["EVOLVE_PREVIEW_SIZE"])
    evo = Evolution(id=new_id(), owner_id=owner_id, image_id=image.id,
                    space=space_name(painter, preset), seed=seed,
                    generation=0, revision=0, preview_size=int(preview_size),
                    state=ga.to_dict(), ratings=[], history=history(ga), sets=[0],
                    created_at=now, updated_at=now)
    db.add(evo)
    db.flush()
    rows = _candidate_rows(evo.id, 0, ga)
    db.add_all(rows)
    db.commit()
    remember_ga(evo.id, evo.revision, ga)
    publish([r.id for r in rows])
    return evo


def rate(evo, items):
    """Rate current candidates (or literal settings) in one step: the session moves to
    its next generation.

    Parameters
    ----------
    items : list of (key, score)
        ``key`` a candidate id of the current generation, or a dict of the painter's
        parameters given literally (over the session's preset).

    Raises
    ------
    ApiError
        409 ``stale_candidate`` for a candidate not of the current generation,
        409 ``conflict`` when another rating or undo won the race, 422 for bad
        literal parameters (naming the field), 503.
    """
    _check_open(evo)
    from painter.errors import StyleError

    from ..http import bad_value

    revision, sets = evo.revision, list(evo.sets)
    db = get_db()
    space = load_space(evo)
    now = iso(utcnow())
    engine_items, records = [], []
    for key, score in items:
        if isinstance(key, dict):
            try:
                genome = rating_key(space, space_painter(space), key)
            except (StyleError, ValueError) as exc:
                field = getattr(exc, "field", None)
                raise bad_value(str(exc), f"params.{field}" if field else "params") from None
            engine_items.append((genome, float(score)))
            records.append({"candidate_id": None, "engine_id": None,
                            "genome": genome.tolist(), "params": decoded_params(space, genome),
                            "score": float(score), "generation": evo.generation,
                            "created_at": now})
            continue
        cand = db.get(EvolutionCandidate, key) if is_id(key) else None
        if cand is None or cand.evolution_id != evo.id or cand.set_no != sets[-1]:
            raise conflict("stale_candidate",
                           f"Candidate {key[:40]!r} is not in the current generation "
                           f"{evo.generation} of this session.")
        engine_items.append((cand.engine_id, float(score)))
        records.append({"candidate_id": cand.id, "engine_id": cand.engine_id,
                        "genome": cand.genome, "score": float(score),
                        "generation": cand.generation, "created_at": now})
    ga = load_ga(evo)
    check_render_quota(evo.owner_id, len(ga.candidates))
    ga.rate_many(engine_items)
    new_set = revision + 1
    _advance(evo, revision, ga, [*evo.ratings, *records], [*sets, new_set])
    rows = _candidate_rows(evo.id, new_set, ga)
    db.add_all(rows)
    db.commit()
    remember_ga(evo.id, revision + 1, ga)
    publish([r.id for r in rows])
    db.refresh(evo)


def undo(evo):
    """Revert the last rating: the previous generation is current again.

    Raises
    ------
    ApiError
        409 ``nothing_to_undo``, 409 ``conflict`` (a racing request won), 503.
    """
    _check_open(evo)
    if not evo.ratings:
        raise conflict("nothing_to_undo", "There is no rating to undo in this session.")
    revision, sets = evo.revision, list(evo.sets)
    ga = load_ga(evo)
    ga.undo()
    kept = len(ga.ratings)
    _advance(evo, revision, ga, evo.ratings[:kept], sets[:-1])
    db = get_db()
    db.commit()
    remember_ga(evo.id, revision + 1, ga)
    db.refresh(evo)
    # The restored candidates were rendered before; a failed one is tried again.
    retry = [c.id for c in current_candidates(evo) if c.status == "failed"]
    if retry:
        db.execute(update(EvolutionCandidate).where(EvolutionCandidate.id.in_(retry))
                   .values(status="queued", error_message=None, queued_at=utcnow()))
        db.commit()
        publish(retry)


def finish(evo, genome, max_size):
    """Paint ``genome`` (or, for None, the GA's best) at full size as a painting job of
    the session's painter, with the parameters the genome stands for.

    Once: the session is finished by the first call, which claims its
    ``painting_id`` with a conditional update; a repeated (or racing) finish
    answers that same painting and queues nothing.  Only if that painting
    was deleted does a finish paint again.

    Returns
    -------
    Job
        Queued and handed to the workers (503 if the broker refused it).
    """
    db = get_db()
    previous = evo.painting_id
    if previous is not None:
        existing = db.get(Job, previous)
        if existing is not None:
            return existing
    # Before the session is claimed as finished: a 429 leaves it open.
    check_job_quota(evo.owner_id)
    check_storage_quota(evo.owner_id)
    space = load_space(evo)
    if genome is None:
        genome = load_ga(evo).best().tolist()
    _, preset = parse_space(evo.space)
    job_id = new_id()
    unclaimed = (Evolution.painting_id.is_(None) if previous is None
                 else Evolution.painting_id == previous)
    claimed = db.execute(update(Evolution).where(Evolution.id == evo.id, unclaimed)
                         .values(painting_id=job_id, updated_at=utcnow()))
    db.commit()
    if claimed.rowcount != 1:             # another finish won the race: its painting
        db.refresh(evo)
        return db.get(Job, evo.painting_id) or finish(evo, genome, max_size)
    job = paintings.create_job(evo.owner_id, evo.image_id, painter=space_painter(space),
                               params=decoded_params(space, genome), preset=preset,
                               seed=evo.seed, max_size=max_size, ordering="random",
                               lighting=True, job_id=job_id)
    db.refresh(evo)
    paintings.submit(job)
    return job


def _check_open(evo):
    """409 ``finished`` for a session that was finished into a painting."""
    if evo.painting_id is not None:
        raise conflict("finished", "This evolution was finished into a painting; it takes "
                                   "no more ratings or undo. Start a new one to go on.")


def current_candidates(evo):
    """The rows of the session's current generation, in display order."""
    return get_db().scalars(select(EvolutionCandidate)
                            .where(EvolutionCandidate.evolution_id == evo.id,
                                   EvolutionCandidate.set_no == evo.sets[-1])
                            .order_by(EvolutionCandidate.position)).all()


def publish(candidate_ids):
    """Publish one render task per candidate as a Celery group, so several workers
    share a generation; a broker that refuses fails the candidates and answers 503."""
    from celery import group

    try:
        celery = celery_app()
        queue = current_app.config["QUEUE_NAME"]
        group(celery.signature(EVOLVE_TASK, args=[cid], queue=queue, immutable=True)
              for cid in candidate_ids).apply_async(retry=True, retry_policy=PUBLISH_RETRY)
    except Exception as exc:
        log.error("could not publish candidate renders: %s", exc)
        db = get_db()
        db.execute(update(EvolutionCandidate).where(EvolutionCandidate.id.in_(candidate_ids))
                   .values(status="failed", error_message="The broker is unavailable."))
        db.commit()
        raise queue_unavailable() from None


def _candidate_rows(evo_id, set_no, ga):
    now = utcnow()
    return [EvolutionCandidate(
        id=new_id(), evolution_id=evo_id, set_no=set_no, generation=ga.generation,
        position=position, engine_id=cand.id, genome=cand.genome.tolist(),
        fitness=float(cand.fitness), status="queued", created_at=now, queued_at=now)
        for position, cand in enumerate(ga.candidates)]


def _advance(evo, revision, ga, ratings, sets):
    """Write the session's new state if nobody changed it since ``revision``."""
    db = get_db()
    result = db.execute(update(Evolution)
                        .where(Evolution.id == evo.id, Evolution.revision == revision,
                               Evolution.painting_id.is_(None))
                        .values(revision=revision + 1, generation=ga.generation,
                                state=ga.to_dict(), ratings=ratings, history=history(ga),
                                sets=sets, updated_at=utcnow()))
    if result.rowcount != 1:
        db.rollback()
        raise conflict("conflict", "The session changed meanwhile (another rating or undo "
                                   "won); reload it and rate again.")
