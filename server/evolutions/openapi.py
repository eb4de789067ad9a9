"""OpenAPI of the evolutions feature (interactive genetic search sessions)."""

from __future__ import annotations

from ..http import ID_PATTERN
from ..painters.openapi import params_ref
from ..schema import errors as schema_errors
from ..schema import json_content, painter_schema_name, ref

__all__ = ["schemas", "paths"]

_ID = {"type": "string", "pattern": ID_PATTERN}


def schemas():
    from painter.style import PRESETS

    from ..models import CANDIDATE_STATUSES
    from ..validation import MAX_SIZE_RANGE, SEED_MAX
    from .ga import SEGMENTATION_SPACE
    from .validation import MAX_RATINGS_PER_STEP, PREVIEW_SIZES, SEARCH_OPTIONS

    id_ = _ID
    number = {"type": "number"}
    score = {"type": "number", "minimum": -1, "maximum": 1,
             "description": "-1 (red, bad) .. 0 (amber) .. +1 (green, excellent)."}
    preview_size = {"type": "integer", "minimum": PREVIEW_SIZES[0],
                    "maximum": PREVIEW_SIZES[1],
                    "description": "Longest side of the candidates' renders, px (default "
                                   "the server's EVOLVE_PREVIEW_SIZE, 256: the size the "
                                   "studio shows them at)."}
    seed = {"type": "integer", "minimum": 0, "maximum": SEED_MAX,
            "description": "Random when omitted; the same seed and ratings give the same "
                           "candidates."}
    searchable = _searchable()
    return {
        "EvolutionRequest": {
            "oneOf": [ref("EvolutionSpaceRequest"),
                      *(ref(painter_schema_name(name, "EvolutionRequest"))
                        for name in searchable)],
            "description": "A search over one painter's parameters: 'painter' with an "
                           "optional 'preset' of it, or 'space'."},
        "EvolutionSpaceRequest": {
            "type": "object", "required": ["image_id"], "additionalProperties": False,
            "properties": {
                "image_id": id_,
                "space": {"type": "string", "enum": [SEGMENTATION_SPACE, *PRESETS],
                          "default": SEGMENTATION_SPACE,
                          "description": "'segmentation': the 8 parameters of the "
                                         "segmentation-based painter; a preset name: that "
                                         "preset's style fields, seeded around it."},
                "seed": seed, "search": ref("EvolutionSearch"),
                "preview_size": preview_size}},
        **{painter_schema_name(name, "EvolutionRequest"): {
            "type": "object", "required": ["image_id", "painter"],
            "additionalProperties": False,
            "description": f"A search over the parameters of the painter {name!r}.",
            "properties": {
                "image_id": id_, "painter": {"type": "string", "enum": [name]},
                **({"preset": {"type": "string", "enum": list(spec.presets),
                               "description": "Start from this preset: the parameters not "
                                              "searched keep its values and the first "
                                              "population is seeded around it (default: "
                                              "the defaults, uniform)."}}
                   if spec.presets else {}),
                "seed": seed, "search": ref("EvolutionSearch"),
                "preview_size": preview_size}} for name, spec in searchable.items()},
        "EvolutionSearch": {
            "type": "object", "additionalProperties": False,
            "description": "An expert's search options (all optional).  The paper's "
                           "literal algorithm (seed 000 §3.2): {\"model\": \"eq15\", "
                           "\"sigma\": 0.1, \"selection\": \"fitness\"}.",
            "properties": {name: _option_schema(kind, allowed, text)
                           for name, (kind, allowed, text) in SEARCH_OPTIONS.items()}},
        "RatingRequest": {
            "oneOf": [ref("CandidateRating"), ref("SeveralRatings"), ref("LiteralRating")],
            "description": "One candidate, several candidates of the current generation "
                           "(one step: the next generation is bred once), or settings "
                           "given literally."},
        "CandidateRating": {
            "type": "object", "required": ["candidate_id", "score"],
            "additionalProperties": False,
            "properties": {"candidate_id": id_, "score": score}},
        "SeveralRatings": {
            "type": "object", "required": ["ratings"], "additionalProperties": False,
            "properties": {"ratings": {"type": "array", "minItems": 1,
                                       "maxItems": MAX_RATINGS_PER_STEP,
                                       "items": ref("CandidateRating"),
                                       "description": "Each candidate at most once."}}},
        "LiteralRating": {
            "type": "object", "required": ["params", "score"], "additionalProperties": False,
            "properties": {"params": {"type": "object",
                                      "description": "Parameters of the session's painter "
                                                     "(over its preset): an expert's "
                                                     "settings, rated like a candidate."},
                           "score": score}},
        "UndoRequest": {"type": "object", "additionalProperties": False, "properties": {}},
        "FinishRequest": {
            "type": "object", "additionalProperties": False,
            "properties": {"candidate_id": {**id_, "description": "A candidate of this "
                                            "session; default: the GA's best genome."},
                           "max_size": {"type": "integer", "minimum": MAX_SIZE_RANGE[0],
                                        "maximum": MAX_SIZE_RANGE[1]}}},
        "EvolutionCandidate": {
            "type": "object",
            "required": ["id", "generation", "position", "genome", "painter", "params",
                         "fitness", "status", "error", "render_seconds", "image_url"],
            "properties": {
                "id": id_, "generation": {"type": "integer", "minimum": 0},
                "position": {"type": "integer", "minimum": 0},
                "genome": {"type": "array", "items": {**number, "minimum": 0, "maximum": 1}},
                "painter": ref("PainterName"),
                "params": {"anyOf": [params_ref(name) for name in searchable],
                           "description": "Every parameter of the painter the genome "
                                          "stands for: with 'painter', a painting request "
                                          "that paints this candidate."},
                "fitness": number,
                "status": {"type": "string", "enum": list(CANDIDATE_STATUSES)},
                "error": {"type": ["string", "null"]},
                "render_seconds": {"type": ["number", "null"]},
                "image_url": {"type": "string"}}},
        "Evolution": {
            "type": "object",
            "required": ["id", "image_id", "space", "painter", "preset", "seed",
                         "generation", "status",
                         "converged", "preview_size", "parameter_names", "search", "candidates",
                         "ratings", "fitness_history", "painting_id", "created_at",
                         "updated_at", "links"],
            "properties": {
                "id": id_, "image_id": id_,
                "space": {"type": "string",
                          "description": "'segmentation', a layered preset's name, or "
                                         "'<painter>' / '<painter>:<preset>'."},
                "painter": ref("PainterName"),
                "preset": {"type": ["string", "null"],
                           "description": "The painter's preset the search started from."},
                "seed": {"type": "integer", "minimum": 0},
                "generation": {"type": "integer", "minimum": 0},
                "status": {"type": "string", "enum": ["rendering", "ready", "failed"]},
                "converged": {"type": "boolean"},
                "preview_size": {"type": "integer"},
                "parameter_names": {"type": "array", "items": {"type": "string"}},
                "search": {"type": "object",
                           "description": "The session's search options (model, ...)."},
                "candidates": {"type": "array",
                               "items": {"$ref": "#/components/schemas/EvolutionCandidate"}},
                "ratings": {"type": "array", "items": {
                    "type": "object",
                    "required": ["candidate_id", "genome", "score", "generation", "params",
                                 "image_url"],
                    "properties": {"candidate_id": {"type": ["string", "null"],
                                                    "description": "Null for settings "
                                                                   "rated literally."},
                                   "engine_id": {"type": ["string", "null"]},
                                   "genome": {"type": "array", "items": number},
                                   "params": {"type": "object"},
                                   "image_url": {"type": ["string", "null"]},
                                   "score": number,
                                   "generation": {"type": "integer"},
                                   "created_at": {"type": "string"}}}},
                "fitness_history": {"type": "array", "items": {
                    "type": "object", "required": ["generation", "mean", "best"],
                    "properties": {"generation": {"type": "integer"}, "mean": number,
                                   "best": number}}},
                "painting_id": {"type": ["string", "null"]},
                "created_at": {"type": "string", "format": "date-time"},
                "updated_at": {"type": "string", "format": "date-time"},
                "links": {"type": "object"}}},
    }


def _option_schema(kind, allowed, text):
    if kind == "choice":
        return {"type": "string", "enum": list(allowed), "description": text}
    return {"type": "integer" if kind == "integer" else "number", "minimum": allowed[0],
            "maximum": allowed[1], "description": text}


def _searchable():
    """The painters whose parameters a session can search, by name."""
    from painter.errors import StyleError
    from painter.painters.registry import available_painters

    from .ga import space_for

    out = {}
    for name, spec in available_painters().items():
        try:
            space_for(name)
        except StyleError:
            continue
        out[name] = spec
    return out


def paths():
    texts = {
        400: "Malformed request: unknown field, wrong type or invalid JSON, 'space' with "
             "'painter', 'preset' without it (names the field).",
        401: "The bearer token is malformed or unknown.",
        404: "No such evolution, image or candidate for this owner.",
        409: "stale_candidate (not in the current generation), conflict (a racing rating "
             "or undo won), nothing_to_undo, or not_ready (preview not rendered yet).",
        413: "The request body is too large.",
        415: "The request body is not JSON.",
        422: "A bad value: score outside [-1, 1] or NaN, unknown space, painter or preset, "
             "seed, max_size, preview_size or a search option out of range, bad literal "
             "params.",
        503: "The database or the broker is unavailable.",
    }

    def errors(*codes):
        return schema_errors(*codes, texts=texts)

    evo_id = {"name": "evolution_id", "in": "path", "required": True,
              "schema": _ID,
              "description": "Id of the evolution."}
    cand_id = {"name": "candidate_id", "in": "path", "required": True,
               "schema": _ID,
               "description": "Id of a candidate of the evolution."}
    location = {"Location": {"description": "URL of the created resource.",
                             "schema": {"type": "string"}}}
    body_errors = (400, 404, 409, 413, 415, 422)
    return {
        "/api/v1/evolutions": {"post": {
            "operationId": "createEvolution", "tags": ["evolutions"],
            "summary": "Start an interactive genetic search on an image; the first 9 "
                       "candidates render in the background (poll the evolution).",
            "requestBody": {"required": True, "content": json_content(ref("EvolutionRequest"))},
            "responses": {"201": {"description": "The new evolution.",
                                  "content": json_content(ref("Evolution")), "headers": location},
                          **errors(400, 404, 413, 415, 422)}}},
        "/api/v1/evolutions/{evolution_id}": {
            "get": {"operationId": "getEvolution", "tags": ["evolutions"],
                    "parameters": [evo_id],
                    "responses": {"200": {"description": "The evolution.",
                                          "content": json_content(ref("Evolution"))},
                                  **errors(404)}},
            "delete": {"operationId": "deleteEvolution", "tags": ["evolutions"],
                       "parameters": [evo_id],
                       "summary": "Delete the session and its previews (the painting it "
                                  "finished into stays).",
                       "responses": {"204": {"description": "Deleted."}, **errors(404)}}},
        "/api/v1/evolutions/{evolution_id}/ratings": {"post": {
            "operationId": "rateCandidate", "tags": ["evolutions"], "parameters": [evo_id],
            "summary": "Rate one current candidate, several, or literal settings; answers "
                       "the next generation.",
            "requestBody": {"required": True, "content": json_content(ref("RatingRequest"))},
            "responses": {"200": {"description": "The evolution at its next generation.",
                                  "content": json_content(ref("Evolution"))},
                          **errors(*body_errors)}}},
        "/api/v1/evolutions/{evolution_id}/undo": {"post": {
            "operationId": "undoRating", "tags": ["evolutions"], "parameters": [evo_id],
            "summary": "Revert the last rating (the previous generation is shown again).",
            "requestBody": {"required": False, "content": json_content(ref("UndoRequest"))},
            "responses": {"200": {"description": "The evolution at its previous generation.",
                                  "content": json_content(ref("Evolution"))},
                          **errors(400, 404, 409, 413, 415)}}},
        "/api/v1/evolutions/{evolution_id}/finish": {"post": {
            "operationId": "finishEvolution", "tags": ["evolutions"], "parameters": [evo_id],
            "summary": "Paint a candidate (or the best genome) at full size as a painting job; "
                       "once: a repeated finish answers the same painting, and a finished "
                       "evolution takes no more ratings or undo (409 finished).",
            "requestBody": {"required": False, "content": json_content(ref("FinishRequest"))},
            "responses": {"202": {"description": "The queued painting.",
                                  "content": json_content(ref("Painting")), "headers": location},
                          **errors(400, 404, 413, 415, 422)}}},
        "/api/v1/evolutions/{evolution_id}/candidates/{candidate_id}.png": {"get": {
            "operationId": "getCandidatePng", "tags": ["evolutions"],
            "parameters": [evo_id, cand_id],
            "responses": {"200": {"description": "The candidate's preview as PNG.",
                                  "content": {"image/png": {"schema": {
                                      "type": "string", "format": "binary"}}}},
                          "304": {"description": "Not modified (ETag matched)."},
                          **errors(404, 409)}}},
    }
