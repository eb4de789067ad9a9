"""OpenAPI of the salience feature: overlays, classifier models, GA paintings."""

from __future__ import annotations

from ..schema import (
    BINARY,
    ERROR_TEXT,
    ID,
    LOCATION,
    NULLABLE_TIME,
    errors,
    id_param,
    json_content,
    ok,
    painter_schema_name,
    ref,
)
from .validation import (
    CLASS_PATTERN,
    GA_LIMITS,
    MAX_CLASSES,
    MAX_EXAMPLES,
    NAME_PATTERN,
)

__all__ = ["schemas", "paths"]

TEXTS = {**ERROR_TEXT,
         409: "A model of that name exists, the model paints an active painting, or no "
              "generation is stored yet.",
         422: "A value the engine cannot accept: an unknown or untrained model name, a mask "
              "of the wrong size or with an unknown label, a class with no example, 0 "
              "generations or a population under 4.",
         429: "Too many salience models (delete one) or active paintings."}


def _int(name, description):
    lo, hi = GA_LIMITS[name]
    return {"type": "integer", "minimum": lo, "maximum": hi, "description": description}


def _search_request():
    """The salience painter's painting request (without ``painter``) plus the search's
    options."""
    from ..paintings.openapi import schemas as painting_schemas

    painting = painting_schemas()[painter_schema_name("salience", "PaintingRequest")]
    props = {k: v for k, v in painting["properties"].items() if k != "painter"}
    props.update({
        "generations": _int("generations", "Generation cap (>= 1)."),
        "population": {**_int("population", "Paintings per generation (>= 4)."),
                       "default": 50},
        "window": {**_int("window", "Generations of the convergence window."), "default": 10},
        "tolerance": {"type": "number", "minimum": 0, "maximum": 1, "default": 1e-4,
                      "description": "Converged when best and mean fitness change less "
                                     "than this over the window."}})
    return {"type": "object", "additionalProperties": False,
            "required": ["image_id", "generations"],
            "description": "A genetic search for the salience painting of an image "
                           "(seed 000 §2.2.3).", "properties": props}


def schemas():
    number = {"type": "number"}
    colour = {"type": "array", "items": number, "minItems": 3, "maxItems": 3,
              "description": "Display colour, RGB in [0, 1]."}
    cls = {"type": "object", "required": ["name", "label", "color"],
           "properties": {"name": {"type": "string"},
                          "label": {"type": "integer", "minimum": 2,
                                    "description": "The class's value in a training mask."},
                          "color": colour}}
    model = {"type": "object",
             "required": ["id", "name", "builtin", "classes", "examples", "created_at", "url"],
             "properties": {
                 "id": {"type": ["string", "null"], "description": "Null for a built-in."},
                 "name": {"type": "string"}, "builtin": {"type": "boolean"},
                 "classes": {"type": "array", "items": ref("SalienceClass")},
                 "examples": {"type": "array", "items": {
                     "type": "object", "required": ["image_id", "counts"],
                     "properties": {"image_id": ID,
                                    "counts": {"type": "object",
                                               "additionalProperties": {"type": "integer"},
                                               "description": "Labelled pixels per mask "
                                                              "value (at most 512 px)."}}}},
                 "created_at": NULLABLE_TIME, "url": {"type": ["string", "null"]}}}
    generation = {"type": "object", "required": ["generation", "best", "mean", "worst"],
                  "properties": {"generation": {"type": "integer", "minimum": 0},
                                 "best": number, "mean": number, "worst": number}}
    salience = {
        "type": ["object", "null"], "required": ["model", "model_id", "generations"],
        "description": "Null for a painting without salience settings (an older one).",
        "properties": {
            "model": {"type": "string"}, "model_id": {"type": ["string", "null"]},
            "generations": {"type": ["integer", "null"],
                            "description": "The generation cap; null for one pass."},
            "population": {"type": ["integer", "null"]}, "window": {"type": ["integer", "null"]},
            "tolerance": {"type": ["number", "null"]},
            "generation": {"type": ["integer", "null"],
                           "description": "The last stored generation (0 = the first "
                                          "population), null before it."},
            "stopped": {"type": ["string", "null"],
                        "description": "converged or generations, once the search ended."},
            "best_fitness": {"type": ["number", "null"]},
            "fitness_history": {"type": "array", "items": ref("SalienceGeneration"),
                                "description": "Best, mean and worst fitness (eq. 14) per "
                                               "generation so far."},
            "best_url": {"type": "string",
                         "description": "The best painting so far (PNG)."},
            "updated_at": NULLABLE_TIME}}
    return {
        "SalienceClass": cls,
        "SalienceOverlayClass": {"allOf": [ref("SalienceClass"), {
            "type": "object", "required": ["probability_url"],
            "properties": {"probability_url": {
                "type": "string", "description": "PNG of the class's probability (alpha)."}}}]},
        "SalienceModel": model,
        "SalienceModelList": {"type": "object", "required": ["models"],
                              "properties": {"models": {"type": "array",
                                                        "items": ref("SalienceModel")}}},
        "SalienceModelRequest": {
            "type": "object", "additionalProperties": False,
            "required": ["name", "classes", "examples"],
            "properties": {
                "name": {"type": "string", "pattern": NAME_PATTERN,
                         "description": "Unique among your models (409 otherwise)."},
                "classes": {"type": "array", "minItems": 1, "maxItems": MAX_CLASSES,
                            "uniqueItems": True,
                            "items": {"type": "string", "pattern": CLASS_PATTERN},
                            "description": "Names of the salient classes: class k is mask "
                                           "value 2 + k."},
                "examples": {"type": "array", "minItems": 1, "maxItems": MAX_EXAMPLES,
                             "items": {"type": "object", "additionalProperties": False,
                                       "required": ["image_id", "mask"],
                                       "properties": {
                                           "image_id": {"type": "string"},
                                           "mask": {"type": "string",
                                                    "description": "Base64 PNG (a data: URL "
                                                    "is fine) of the image's size: 0 "
                                                    "unlabelled, 1 not salient, 2 + k class "
                                                    "k; grey or palette values, or the red "
                                                    "channel of an RGB(A) PNG (transparent "
                                                    "= unlabelled)."}}}}}},
        "SalienceOverlay": {
            "type": "object",
            "required": ["image_id", "model", "model_id", "classes", "width", "height",
                         "map_url", "classes_url", "seconds"],
            "properties": {"image_id": ID, "model": {"type": "string"},
                           "model_id": {"type": ["string", "null"]},
                           "classes": {"type": "array",
                                       "items": ref("SalienceOverlayClass")},
                           "width": {"type": "integer"}, "height": {"type": "integer"},
                           "map_url": {"type": "string"}, "classes_url": {"type": "string"},
                           "seconds": {"type": ["number", "null"],
                                       "description": "Time to measure it; null when it "
                                                      "was stored before."}}},
        "SalienceGeneration": generation,
        "SalienceSettings": salience,
        "SalienceSearch": {"allOf": [ref("Painting"), {
            "type": "object", "required": ["salience"],
            "properties": {"salience": ref("SalienceSettings")}}]},
        "SalienceSearchRequest": _search_request(),
    }


def paths():
    image_id = id_param("image_id", "Id of the uploaded image.")
    model_id = id_param("model_id", "Id of the salience model.")
    painting_id = id_param("painting_id", "Id of the painting job.")
    model_q = {"name": "model", "in": "query", "required": False,
               "schema": {"type": "string", "minLength": 1, "default": "default"},
               "description": "A built-in model or the name or id of one of yours."}
    png = {"200": {"description": "RGBA PNG at most SALIENCE_MAX_SIZE px.",
                   "content": {"image/png": {"schema": BINARY}}},
           "304": {"description": "Not modified (ETag matched)."}}
    return {
        "/api/v1/images/{image_id}/salience": {"get": {
            "operationId": "getSalience", "tags": ["salience"],
            "summary": "Measure the image's salience map and feature classes under a model "
                       "(once; kept), with the URLs of their overlays.",
            "parameters": [image_id, model_q],
            "responses": {**ok("The overlays.", ref("SalienceOverlay")),
                          **errors(400, 404, 422, texts=TEXTS)}}},
        "/api/v1/images/{image_id}/salience/map.png": {"get": {
            "operationId": "getSalienceMap", "tags": ["salience"],
            "summary": "The salience map as an overlay: alpha is the salience.",
            "parameters": [image_id, model_q],
            "responses": {**png, **errors(400, 404, 422, texts=TEXTS)}}},
        "/api/v1/images/{image_id}/salience/classes.png": {"get": {
            "operationId": "getSalienceClasses", "tags": ["salience"],
            "summary": "The class per pixel in the classes' colours (transparent: not "
                       "salient).",
            "parameters": [image_id, model_q],
            "responses": {**png, **errors(400, 404, 422, texts=TEXTS)}}},
        "/api/v1/images/{image_id}/salience/probability/{class_name}.png": {"get": {
            "operationId": "getSalienceProbability", "tags": ["salience"],
            "summary": "One class's probability as an overlay: the class's colour, alpha "
                       "its probability (255 = 1).",
            "parameters": [image_id, {"name": "class_name", "in": "path", "required": True,
                                      "schema": {"type": "string", "minLength": 1},
                                      "description": "A class of the model (see the "
                                                     "overlay's classes)."}, model_q],
            "responses": {**png, **errors(400, 404, 422, texts=TEXTS)}}},
        "/api/v1/salience/models": {
            "get": {"operationId": "listSalienceModels", "tags": ["salience"],
                    "summary": "The built-in models and yours.",
                    "responses": {**ok("The models.", ref("SalienceModelList")),
                                  **errors(texts=TEXTS)}},
            "post": {"operationId": "createSalienceModel", "tags": ["salience"],
                     "summary": "Train a named model from label masks painted on your images.",
                     "requestBody": {"required": True,
                                     "content": json_content(ref("SalienceModelRequest"))},
                     "responses": {**ok("The trained model.", ref("SalienceModel"), 201,
                                        LOCATION),
                                   **errors(400, 404, 409, 413, 415, 422, 429, texts=TEXTS)}}},
        "/api/v1/salience/models/{model_id}": {
            "get": {"operationId": "getSalienceModel", "tags": ["salience"],
                    "parameters": [model_id],
                    "responses": {**ok("The model.", ref("SalienceModel")),
                                  **errors(404, texts=TEXTS)}},
            "delete": {"operationId": "deleteSalienceModel", "tags": ["salience"],
                       "parameters": [model_id],
                       "responses": {"204": {"description": "Deleted."},
                                     **errors(404, 409, texts=TEXTS)}}},
        "/api/v1/salience/paintings": {"post": {
            "operationId": "createSaliencePainting", "tags": ["salience"],
            "summary": "Start a genetic search for the salience painting of an image; poll "
                       "it for per-generation fitness, view best.png while it runs, cancel "
                       "with DELETE /api/v1/paintings/{id}.",
            "requestBody": {"required": True,
                            "content": json_content(ref("SalienceSearchRequest"))},
            "responses": {**ok("The queued search.", ref("SalienceSearch"), 202, LOCATION),
                          **errors(400, 404, 413, 415, 422, 429, texts=TEXTS)}}},
        "/api/v1/salience/paintings/{painting_id}": {"get": {
            "operationId": "getSaliencePainting", "tags": ["salience"],
            "parameters": [painting_id],
            "responses": {**ok("The painting with its search's progress.",
                               ref("SalienceSearch")),
                          **errors(404, texts=TEXTS)}}},
        "/api/v1/salience/paintings/{painting_id}/best.png": {"get": {
            "operationId": "getSalienceBest", "tags": ["salience"],
            "summary": "The best painting so far (the latest stored generation's).",
            "parameters": [painting_id],
            "responses": {"200": {"description": "PNG.",
                                  "content": {"image/png": {"schema": BINARY}}},
                          **errors(404, 409, texts=TEXTS)}}},
    }
