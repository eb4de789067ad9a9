"""The evolutions API: start a session, poll it, rate, undo, finish into a
painting, and download a candidate's preview."""

from __future__ import annotations

import secrets

from flask import Blueprint, current_app, jsonify, url_for

from ..db import get_db, is_id, read_blob
from ..http import IMMUTABLE, blob_response, conflict, not_found, owned
from ..identity import current_owner_id
from ..models import Evolution, EvolutionCandidate, Image
from ..paintings.resources import accepted
from ..storage import delete_evolution
from ..validation import read_json_object
from . import service
from .resources import evolution_resource
from .validation import (
    finish_request,
    preview_size,
    rating_request,
    search_options,
    start_request,
    undo_request,
)

__all__ = ["bp"]

bp = Blueprint("evolutions", __name__)


def _candidate(evo, candidate_id, kind, field=None):
    cand = get_db().get(EvolutionCandidate, candidate_id) if is_id(candidate_id) else None
    if cand is None or cand.evolution_id != evo.id:
        raise not_found(kind, field)
    return cand


@bp.post("/evolutions")
def post_evolution():
    owner_id = current_owner_id()
    body = read_json_object()
    image_id, painter, preset, seed = start_request(body)
    options = search_options(body)
    size = preview_size(body, current_app.config["EVOLVE_PREVIEW_SIZE"])
    if seed is None:
        seed = secrets.randbits(32)
    image = owned(Image, image_id, "image", field="image_id")
    evo = service.start(owner_id, image, painter, preset, seed, options, size)
    response = jsonify(evolution_resource(evo))
    response.status_code = 201
    response.headers["Location"] = url_for("api.evolutions.get_evolution",
                                           evolution_id=evo.id)
    return response


@bp.get("/evolutions/<evolution_id>")
def get_evolution(evolution_id):
    return jsonify(evolution_resource(owned(Evolution, evolution_id, "evolution")))


@bp.delete("/evolutions/<evolution_id>")
def delete_evolution_view(evolution_id):
    """Delete the session and its candidates' previews (not the painting it finished into)."""
    delete_evolution(get_db(), owned(Evolution, evolution_id, "evolution"))
    return "", 204


@bp.post("/evolutions/<evolution_id>/ratings")
def post_rating(evolution_id):
    evo = owned(Evolution, evolution_id, "evolution")
    service.rate(evo, rating_request(read_json_object()))
    return jsonify(evolution_resource(evo))


@bp.post("/evolutions/<evolution_id>/undo")
def post_undo(evolution_id):
    evo = owned(Evolution, evolution_id, "evolution")
    undo_request(read_json_object(allow_empty=True))
    service.undo(evo)
    return jsonify(evolution_resource(evo))


@bp.post("/evolutions/<evolution_id>/finish")
def post_finish(evolution_id):
    evo = owned(Evolution, evolution_id, "evolution")
    candidate_id, max_size = finish_request(read_json_object(allow_empty=True))
    genome = None
    if candidate_id is not None:
        genome = _candidate(evo, candidate_id, "candidate of this evolution",
                            "candidate_id").genome
    return accepted(service.finish(evo, genome, max_size))


@bp.get("/evolutions/<evolution_id>/candidates/<candidate_id>.png")
def get_candidate_png(evolution_id, candidate_id):
    evo = owned(Evolution, evolution_id, "evolution")
    cand = _candidate(evo, candidate_id, "candidate")
    if cand.status != "done" or cand.blob_id is None:
        raise conflict("not_ready", f"The candidate is {cand.status}, not done; its image "
                                    "exists once its status is 'done'.")
    data, media_type, sha = read_blob(get_db(), cand.blob_id)
    return blob_response(data, media_type, etag=sha, cache_control=IMMUTABLE,
                         filename=f"candidate-{cand.id}.png")
