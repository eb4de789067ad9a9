"""The JSON form of a session and its current candidates."""

from __future__ import annotations

from flask import url_for

from ..http import iso
from .ga import decoded_params, load_space, parse_space, search_of, space_painter
from .service import current_candidates

__all__ = ["evolution_resource", "candidate_resource", "rating_resource"]


def candidate_resource(evo, cand, space):
    """The JSON form of a candidate: ``painter`` and ``params`` are what a painting of
    it takes (``POST /api/v1/paintings``, and what finishing on it paints)."""
    return {"id": cand.id, "generation": cand.generation, "position": cand.position,
            "genome": cand.genome, "painter": space_painter(space),
            "params": decoded_params(space, cand.genome),
            "fitness": cand.fitness, "status": cand.status,
            "error": cand.error_message if cand.status == "failed" else None,
            "render_seconds": cand.render_seconds,
            "image_url": url_for("api.evolutions.get_candidate_png", evolution_id=evo.id,
                                 candidate_id=cand.id)}


def rating_resource(evo, rating, space):
    """A stored rating with the ``params`` it rated and, for a candidate, its preview's
    ``image_url`` (settings rated literally have none)."""
    cid = rating.get("candidate_id")
    return {**rating, "params": rating.get("params") or decoded_params(space, rating["genome"]),
            "image_url": (url_for("api.evolutions.get_candidate_png", evolution_id=evo.id,
                                  candidate_id=cid) if cid else None)}


def evolution_resource(evo):
    """The JSON form of a session and its current candidates."""
    from painter.search import operators

    space = load_space(evo)
    candidates = current_candidates(evo)
    statuses = {c.status for c in candidates}
    status = ("failed" if "failed" in statuses else
              "ready" if statuses <= {"done"} else "rendering")
    # The engine's stopping rule, on the statistics stored at every step.
    converged = operators.has_converged(evo.history)

    def link(endpoint):
        return url_for(f"api.evolutions.{endpoint}", evolution_id=evo.id)

    return {
        "id": evo.id, "image_id": evo.image_id, "space": evo.space,
        "painter": space_painter(space), "preset": parse_space(evo.space)[1], "seed": evo.seed,
        "generation": evo.generation, "status": status, "converged": converged,
        "preview_size": evo.preview_size, "parameter_names": list(space.names),
        "search": search_of(evo),
        "candidates": [candidate_resource(evo, c, space) for c in candidates],
        "ratings": [rating_resource(evo, r, space) for r in evo.ratings],
        "fitness_history": evo.history,
        "painting_id": evo.painting_id,
        "created_at": iso(evo.created_at), "updated_at": iso(evo.updated_at),
        "links": {"self": link("get_evolution"),
                  "image": url_for("api.images.get_image", image_id=evo.image_id),
                  "ratings": link("post_rating"),
                  "undo": link("post_undo"),
                  "finish": link("post_finish"),
                  "painting": (url_for("api.paintings.get_painting",
                                       painting_id=evo.painting_id)
                               if evo.painting_id else None)},
    }
