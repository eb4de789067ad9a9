"""Interactive genetic search sessions ("evolutions", issue 6): API, storage, rendering.

A session is a row of ``evolutions`` holding the state of a
:class:`painter.evolution.InteractiveGA` (seed, options, every rating with the
genome it rated) and rows of ``evolution_candidates``: the candidates shown,
each rendered at preview size (``EVOLVE_PREVIEW_SIZE``, 384 px) by a Celery
task of its own; the nine tasks of a generation are published as one Celery
``group``, so several workers share a generation.

* ``POST /api/v1/evolutions`` ``{image_id, space, seed?}`` -> 201, the first
  candidates (queued; poll ``GET`` until they are ``done``);
* ``POST .../ratings`` ``{candidate_id, score}`` -> 200, the next generation;
  a candidate not of the current generation -> 409 ``stale_candidate``; a
  score outside [-1, 1] or NaN -> 422; of two racing ratings (or undos) one
  wins and the other gets 409: both are conditional updates on the session's
  ``revision``;
* ``POST .../undo`` -> 200, the previous generation (its candidates are shown
  again, renderings included); 409 ``nothing_to_undo``;
* ``POST .../finish`` ``{candidate_id?, max_size?}`` -> 202, a painting job of
  the existing paintings machinery at full size: the chosen candidate (or the
  GA's best genome) painted by the preset's painter, or by
  :func:`painter.segpaint.paint_segmented` for the ``segmentation`` space
  (the job's ``segmentation`` column; :mod:`server.paintings.worker` reads it);
* ``GET .../candidates/{candidate_id}.png`` -> the preview (409 until done).

The render task is thin and idempotent: it loads the candidate by id, skips it
when done, renders, and stores the PNG blob with an update conditional on the
candidate not being done yet.  The work every candidate of an image shares
(the decoded preview-size photo and, for the segmentation space, its
:func:`painter.segpaint.prepare` result) is kept in a small per-process LRU
cache on the app (``app.extensions["painterly.evolve_cache"]``).
"""

from __future__ import annotations

import collections
import logging
import math
import secrets
import threading
import time

from flask import Blueprint, current_app, jsonify, url_for
from sqlalchemy import select, update

from .celery_app import PUBLISH_RETRY
from .db import get_db, is_id, new_id, read_blob, store_blob
from .http import (IMMUTABLE, bad_request, bad_value, blob_response, conflict, iso, not_found,
                   owned, queue_unavailable)
from .identity import current_owner_id
from .models import Evolution, EvolutionCandidate, Image, utcnow
from .validation import max_size_field, read_json_object, seed_field

__all__ = ["bp", "init_app", "EVOLVE_TASK", "render_candidate", "PreviewCache",
           "evolution_resource", "SEGMENTATION_SPACE"]

log = logging.getLogger(__name__)

bp = Blueprint("evolutions", __name__, url_prefix="/api/v1")

EVOLVE_TASK = "painterly.evolve_candidate"
SEGMENTATION_SPACE = "segmentation"
CONFIG_DEFAULTS = {
    "EVOLVE_PREVIEW_SIZE": 384,     # longest side of the candidate previews
    "EVOLVE_POPULATION": 1000,      # GA population size (seed 000)
    "EVOLVE_CACHE_SIZE": 8,         # prepared images kept per process
}


def init_app(app):
    """Register the blueprint, the config defaults and the per-process cache."""
    for key, value in CONFIG_DEFAULTS.items():
        app.config.setdefault(key, value)
    app.extensions["painterly.evolve_cache"] = PreviewCache(app.config["EVOLVE_CACHE_SIZE"])
    app.register_blueprint(bp)


# ---------------------------------------------------------------- cache
class PreviewCache:
    """A thread-safe LRU of values computed once per key (one computation at a time per key).

    Parameters
    ----------
    capacity : int
        Entries kept; the least recently used is dropped beyond it.
    """

    def __init__(self, capacity):
        self.capacity = max(1, int(capacity))
        self._items = collections.OrderedDict()
        self._lock = threading.Lock()
        self._key_locks = {}
        self.hits = 0
        self.misses = 0

    def get(self, key, compute):
        """The value of ``key``, calling ``compute()`` if it is not cached."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                self.hits += 1
                return self._items[key]
            key_lock = self._key_locks.setdefault(key, threading.Lock())
        with key_lock:
            with self._lock:
                if key in self._items:
                    self._items.move_to_end(key)
                    self.hits += 1
                    return self._items[key]
            value = compute()
            with self._lock:
                self.misses += 1
                self._items[key] = value
                self._items.move_to_end(key)
                while len(self._items) > self.capacity:
                    self._items.popitem(last=False)
                self._key_locks.pop(key, None)
            return value


def _cache(app=None):
    return (app or current_app).extensions["painterly.evolve_cache"]


# ---------------------------------------------------------- engine glue
def _space_for(name):
    """``(ParameterSpace, around)`` of a space name: "segmentation" or a preset."""
    from painter.evolution import ParameterSpace
    from painter.style import get_preset

    if name == SEGMENTATION_SPACE:
        return ParameterSpace.segmentation(), None
    preset = get_preset(name)
    return ParameterSpace.for_style(preset.style), preset.style


def _new_ga(space_name, seed):
    from painter.evolution import InteractiveGA

    space, around = _space_for(space_name)
    return InteractiveGA(space, seed=seed, around=around,
                         population_size=current_app.config["EVOLVE_POPULATION"])


def _load_ga(evo):
    from painter.evolution import InteractiveGA

    return InteractiveGA.from_dict(evo.state)


def _params(ga_space, genome):
    """JSON parameters of a genome: the 8 values, or the full style."""
    value = ga_space.decode(genome)
    return value if isinstance(value, dict) else value.to_dict()


def _preview_pixels(image, size):
    from painter.imageio import load_image, resize_to_max

    def compute():
        data, _, _ = read_blob(get_db(), image.blob_id)
        pixels = resize_to_max(load_image(data, max_pixels=current_app.config["MAX_IMAGE_PIXELS"]),
                               size)
        pixels.setflags(write=False)
        return pixels

    return _cache().get(("pixels", image.id, size), compute)


def _prepared(image, size):
    from painter.segpaint import prepare

    return _cache().get(("segmented", image.id, size),
                        lambda: prepare(_preview_pixels(image, size), max_size=size))


def _render(evo, image, genome):
    """PNG bytes of one candidate at preview size."""
    from painter.imageio import encode_png
    from painter.painting import paint
    from painter.segpaint import SegmentationParams, paint_segmented

    space = _load_space(evo)
    if space.kind == "segmentation":
        params = SegmentationParams.from_dict(space.decode(genome))
        painting = paint_segmented(_prepared(image, evo.preview_size), params, seed=evo.seed)
    else:
        painting = paint(_preview_pixels(image, evo.preview_size), space.decode(genome),
                         seed=evo.seed)
    return encode_png(painting.canvas)


def _load_space(evo):
    from painter.evolution import ParameterSpace

    return ParameterSpace.from_dict(evo.state["space"])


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


def _publish(candidate_ids):
    """Publish one render task per candidate as a Celery group."""
    from celery import group

    celery = current_app.extensions["celery"]
    queue = current_app.config["QUEUE_NAME"]
    group(celery.signature(EVOLVE_TASK, args=[cid], queue=queue, immutable=True)
          for cid in candidate_ids).apply_async(retry=True, retry_policy=PUBLISH_RETRY)


def _publish_or_503(candidate_ids):
    try:
        _publish(candidate_ids)
    except Exception as exc:
        log.error("could not publish candidate renders: %s", exc)
        db = get_db()
        db.execute(update(EvolutionCandidate).where(EvolutionCandidate.id.in_(candidate_ids))
                   .values(status="failed", error_message="The broker is unavailable."))
        db.commit()
        raise queue_unavailable() from None


def _candidate_rows(evo_id, set_no, ga):
    rows = []
    for position, cand in enumerate(ga.candidates):
        rows.append(EvolutionCandidate(
            id=new_id(), evolution_id=evo_id, set_no=set_no, generation=ga.generation,
            position=position, engine_id=cand.id, genome=cand.genome.tolist(),
            fitness=float(cand.fitness), status="queued"))
    return rows


def _history(ga):
    return [{"generation": s.generation, "mean": s.mean, "best": s.best}
            for s in ga.fitness_history]


# ----------------------------------------------------------- resources

def _current(evo):
    return get_db().scalars(select(EvolutionCandidate)
                            .where(EvolutionCandidate.evolution_id == evo.id,
                                   EvolutionCandidate.set_no == evo.sets[-1])
                            .order_by(EvolutionCandidate.position)).all()


def _candidate_resource(evo, cand, space):
    return {"id": cand.id, "generation": cand.generation, "position": cand.position,
            "genome": cand.genome, "params": _params(space, cand.genome),
            "fitness": cand.fitness, "status": cand.status,
            "error": cand.error_message if cand.status == "failed" else None,
            "render_seconds": cand.render_seconds,
            "image_url": url_for("evolutions.get_candidate_png", evolution_id=evo.id,
                                 candidate_id=cand.id)}


def evolution_resource(evo):
    """The JSON form of a session and its current candidates."""
    from painter import evolution

    space = _load_space(evo)
    candidates = _current(evo)
    statuses = {c.status for c in candidates}
    status = ("failed" if "failed" in statuses else
              "ready" if statuses <= {"done"} else "rendering")
    # The engine's stopping rule, on the statistics stored at every step.
    converged = evolution.has_converged(evo.history)

    def link(endpoint):
        return url_for(endpoint, evolution_id=evo.id)

    return {
        "id": evo.id, "image_id": evo.image_id, "space": evo.space, "seed": evo.seed,
        "generation": evo.generation, "status": status, "converged": converged,
        "preview_size": evo.preview_size, "parameter_names": list(space.names),
        "candidates": [_candidate_resource(evo, c, space) for c in candidates],
        "ratings": evo.ratings, "fitness_history": evo.history,
        "painting_id": evo.painting_id,
        "created_at": iso(evo.created_at), "updated_at": iso(evo.updated_at),
        "links": {"self": link("evolutions.get_evolution"),
                  "image": url_for("api.images.get_image", image_id=evo.image_id),
                  "ratings": link("evolutions.post_rating"),
                  "undo": link("evolutions.post_undo"),
                  "finish": link("evolutions.post_finish"),
                  "painting": (url_for("api.paintings.get_painting",
                                       painting_id=evo.painting_id)
                               if evo.painting_id else None)},
    }


# ----------------------------------------------------------- validation
def _check_fields(body, allowed):
    for key in body:
        if key not in allowed:
            raise bad_request(f"Unknown field {key!r}; known fields: {', '.join(allowed)}.",
                               key)


def _string(body, name, *, required=True):
    if name not in body:
        if required:
            raise bad_request(f"{name!r} is required.", name)
        return None
    value = body[name]
    if not isinstance(value, str):
        raise bad_request(f"{name!r} must be a string.", name)
    return value


def _advance(evo, revision, ga, ratings, sets):
    """Write the session's new state if nobody changed it since ``revision``.

    Raises
    ------
    ApiError
        409 ``conflict`` when another rating or undo won the race.
    """
    db = get_db()
    result = db.execute(update(Evolution)
                        .where(Evolution.id == evo.id, Evolution.revision == revision)
                        .values(revision=revision + 1, generation=ga.generation,
                                state=ga.to_dict(), ratings=ratings, history=_history(ga),
                                sets=sets, updated_at=utcnow()))
    if result.rowcount != 1:
        db.rollback()
        raise conflict("conflict", "The session changed meanwhile (another rating or undo "
                                    "won); reload it and rate again.")


# ---------------------------------------------------------------- views
@bp.post("/evolutions")
def post_evolution():
    from .identity import ensure_owner

    owner_id = current_owner_id()
    body = read_json_object()
    _check_fields(body, ("image_id", "space", "seed"))
    image_id = _string(body, "image_id")
    space = _string(body, "space", required=False) or SEGMENTATION_SPACE
    if space != SEGMENTATION_SPACE:
        from painter.style import PRESETS

        if space not in PRESETS:
            raise bad_value(f"Unknown space {space[:80]!r}: use 'segmentation' or a preset "
                             f"name ({', '.join(PRESETS)}).", "space")
    seed = seed_field(body)
    if seed is None:
        seed = secrets.randbits(32)
    image = owned(Image, image_id, "image", field="image_id")
    ensure_owner(owner_id)
    ga = _new_ga(space, seed)
    db = get_db()
    now = utcnow()
    evo = Evolution(id=new_id(), owner_id=owner_id, image_id=image.id, space=space, seed=seed,
                    generation=0, revision=0,
                    preview_size=int(current_app.config["EVOLVE_PREVIEW_SIZE"]),
                    state=ga.to_dict(), ratings=[], history=_history(ga), sets=[0],
                    created_at=now, updated_at=now)
    db.add(evo)
    db.flush()
    rows = _candidate_rows(evo.id, 0, ga)
    db.add_all(rows)
    db.commit()
    _publish_or_503([r.id for r in rows])
    response = jsonify(evolution_resource(evo))
    response.status_code = 201
    response.headers["Location"] = url_for("evolutions.get_evolution", evolution_id=evo.id)
    return response


@bp.get("/evolutions/<evolution_id>")
def get_evolution(evolution_id):
    return jsonify(evolution_resource(owned(Evolution, evolution_id, "evolution")))


@bp.post("/evolutions/<evolution_id>/ratings")
def post_rating(evolution_id):
    evo = owned(Evolution, evolution_id, "evolution")
    body = read_json_object()
    _check_fields(body, ("candidate_id", "score"))
    candidate_id = _string(body, "candidate_id")
    if "score" not in body:
        raise bad_request("'score' is required.", "score")
    score = body["score"]
    if isinstance(score, bool) or not isinstance(score, (int, float)):
        raise bad_request(f"'score' must be a number in [-1, 1], not {score!r:.40}.", "score")
    if not math.isfinite(score) or not -1.0 <= score <= 1.0:
        raise bad_value(f"'score' must be a finite number in [-1, 1], got {score!r}.",
                         "score")
    revision, sets = evo.revision, list(evo.sets)
    db = get_db()
    cand = db.get(EvolutionCandidate, candidate_id) if is_id(candidate_id) else None
    if cand is None or cand.evolution_id != evo.id or cand.set_no != sets[-1]:
        raise conflict("stale_candidate",
                        f"Candidate {candidate_id[:40]!r} is not in the current generation "
                        f"{evo.generation} of this session.")
    ga = _load_ga(evo)
    ga.rate(cand.engine_id, float(score))
    rating = {"candidate_id": cand.id, "engine_id": cand.engine_id, "genome": cand.genome,
              "score": float(score), "generation": cand.generation,
              "created_at": iso(utcnow())}
    new_set = revision + 1
    _advance(evo, revision, ga, [*evo.ratings, rating], [*sets, new_set])
    rows = _candidate_rows(evo.id, new_set, ga)
    db.add_all(rows)
    db.commit()
    _publish_or_503([r.id for r in rows])
    db.refresh(evo)
    return jsonify(evolution_resource(evo))


@bp.post("/evolutions/<evolution_id>/undo")
def post_undo(evolution_id):
    evo = owned(Evolution, evolution_id, "evolution")
    body = read_json_object(allow_empty=True)
    _check_fields(body, ())
    if not evo.ratings:
        raise conflict("nothing_to_undo", "There is no rating to undo in this session.")
    revision, sets = evo.revision, list(evo.sets)
    ga = _load_ga(evo)
    ga.undo()
    _advance(evo, revision, ga, evo.ratings[:-1], sets[:-1])
    db = get_db()
    db.commit()
    db.refresh(evo)
    # The restored candidates were rendered before; a failed one is tried again.
    retry = [c.id for c in _current(evo) if c.status == "failed"]
    if retry:
        db.execute(update(EvolutionCandidate).where(EvolutionCandidate.id.in_(retry))
                   .values(status="queued", error_message=None))
        db.commit()
        _publish_or_503(retry)
    return jsonify(evolution_resource(evo))


@bp.post("/evolutions/<evolution_id>/finish")
def post_finish(evolution_id):
    from painter.style import Style

    from .paintings import service as paintings
    from .paintings.resources import accepted

    evo = owned(Evolution, evolution_id, "evolution")
    body = read_json_object(allow_empty=True)
    _check_fields(body, ("candidate_id", "max_size"))
    candidate_id = _string(body, "candidate_id", required=False)
    max_size = max_size_field(body)
    space = _load_space(evo)
    if candidate_id is not None:
        db = get_db()
        cand = db.get(EvolutionCandidate, candidate_id) if is_id(candidate_id) else None
        if cand is None or cand.evolution_id != evo.id:
            raise not_found("candidate of this evolution", "candidate_id")
        genome = cand.genome
    else:
        genome = _load_ga(evo).best().tolist()
    decoded = space.decode(genome)
    if space.kind == "segmentation":
        preset, style, segmentation = SEGMENTATION_SPACE, Style().to_dict(), decoded
    else:
        preset, style, segmentation = evo.space, decoded.to_dict(), None
    job = paintings.create_job(evo.owner_id, evo.image_id, preset=preset, style=style,
                               seed=evo.seed, max_size=max_size, ordering="random",
                               lighting=True, segmentation=segmentation)
    db = get_db()
    db.execute(update(Evolution).where(Evolution.id == evo.id)
               .values(painting_id=job.id, updated_at=utcnow()))
    db.commit()
    paintings.submit(job)
    return accepted(job)


@bp.get("/evolutions/<evolution_id>/candidates/<candidate_id>.png")
def get_candidate_png(evolution_id, candidate_id):
    evo = owned(Evolution, evolution_id, "evolution")
    db = get_db()
    cand = db.get(EvolutionCandidate, candidate_id) if is_id(candidate_id) else None
    if cand is None or cand.evolution_id != evo.id:
        raise not_found("candidate")
    if cand.status != "done" or cand.blob_id is None:
        raise conflict("not_ready", f"The candidate is {cand.status}, not done; its image "
                                     "exists once its status is 'done'.")
    data, media_type, sha = read_blob(db, cand.blob_id)
    return blob_response(data, media_type, etag=sha, cache_control=IMMUTABLE,
                         filename=f"candidate-{cand.id}.png")


# ---------------------------------------------------------------- task
def _register_task():
    from celery import shared_task

    @shared_task(name=EVOLVE_TASK, acks_late=True, reject_on_worker_lost=True,
                 ignore_result=True)
    def evolve_candidate_task(candidate_id):
        """Render one candidate (thin: :func:`render_candidate`)."""
        return render_candidate(candidate_id)

    return evolve_candidate_task


evolve_candidate_task = _register_task()
