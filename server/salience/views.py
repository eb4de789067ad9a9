"""Salience over HTTP: overlays of an image (``GET /api/v1/images/{id}/salience``
and its PNGs: map, classes and each class's probability), the owner's classifier models (``/api/v1/salience/models``) and
salience paintings with the genetic search (``/api/v1/salience/paintings``)."""

from __future__ import annotations

import secrets

from flask import Blueprint, jsonify, request, url_for
from sqlalchemy import select

from ..db import get_db
from ..http import ApiError, blob_response, conflict, owned
from ..identity import current_owner_id
from ..models import ACTIVE_STATUSES, Image, Job, SalienceJob, SalienceModelRow
from ..paintings import service as paintings
from ..paintings.resources import painting_resource
from ..paintings.validation import check_fit, painting_parameters
from ..validation import read_json_object
from . import service
from .validation import ga_request, model_field, model_request

__all__ = ["bp"]

bp = Blueprint("salience", __name__)


def _model_arg():
    value = request.args.get("model", "default")
    return model_field(value, "model")


# ------------------------------------------------------------------ overlays
@bp.get("/images/<image_id>/salience")
def get_salience(image_id):
    image = owned(Image, image_id, "image")
    return jsonify(service.overlay(current_owner_id(), image, _model_arg()))


def _overlay(image_id, kind, class_name=None):
    image = owned(Image, image_id, "image")
    data, sha = service.overlay_png(current_owner_id(), image, _model_arg(), kind,
                                    class_name)
    return blob_response(data, "image/png", etag=sha, cache_control="private, max-age=300")


@bp.get("/images/<image_id>/salience/map.png")
def get_map_png(image_id):
    return _overlay(image_id, "map")


@bp.get("/images/<image_id>/salience/classes.png")
def get_classes_png(image_id):
    return _overlay(image_id, "classes")


@bp.get("/images/<image_id>/salience/probability/<class_name>.png")
def get_probability_png(image_id, class_name):
    return _overlay(image_id, "probability", class_name)


# ------------------------------------------------------------------ models
@bp.get("/salience/models")
def list_models():
    owner_id = current_owner_id()
    return jsonify({"models": [*service.builtin_resources(),
                               *(service.model_resource(r)
                                 for r in service.list_models(owner_id))]})


@bp.post("/salience/models")
def post_model():
    owner_id = current_owner_id()
    row = service.create_model(owner_id, model_request(read_json_object()))
    response = jsonify(service.model_resource(row))
    response.status_code = 201
    response.headers["Location"] = url_for("api.salience.get_model", model_id=row.id)
    return response


@bp.get("/salience/models/<model_id>")
def get_model(model_id):
    return jsonify(service.model_resource(owned(SalienceModelRow, model_id, "salience model")))


@bp.delete("/salience/models/<model_id>")
def delete_model(model_id):
    row = owned(SalienceModelRow, model_id, "salience model")
    db = get_db()
    busy = db.scalar(select(Job.id).join(SalienceJob, SalienceJob.job_id == Job.id)
                     .where(SalienceJob.model_id == row.id, Job.status.in_(ACTIVE_STATUSES)))
    if busy is not None:
        raise conflict("in_use", f"The model {row.name!r} paints a queued or running "
                                 "painting; cancel it or wait for it to finish.")
    db.delete(row)
    db.commit()
    return "", 204


# ------------------------------------------------------------------ paintings
def _resource(job):
    row = get_db().get(SalienceJob, job.id)
    out = painting_resource(job)
    out["salience"] = None if row is None else service.salience_resource(job, row)
    return out


def _salience_job(painting_id):
    job = owned(Job, painting_id, "painting")
    if job.painter != service.PAINTER or get_db().get(SalienceJob, job.id) is None:
        raise ApiError(404, "not_found", "No such salience painting for this owner.")
    return job


@bp.post("/salience/paintings")
def post_painting():
    owner_id = current_owner_id()
    body, ga = ga_request(read_json_object())
    params = painting_parameters(body)
    image = owned(Image, params["image_id"], "image", field="image_id")
    check_fit(params, image)
    model_id, model_name = service.resolve_model(owner_id, ga["salience_model"])
    seed = params["seed"] if params["seed"] is not None else secrets.randbits(32)
    job = paintings.create_job(owner_id, image.id, painter=service.PAINTER,
                               params=params["params"], preset=params["preset"], seed=seed,
                               max_size=params["max_size"], ordering=params["ordering"],
                               lighting=params["lighting"])
    service.attach(job, model_id, model_name, ga)
    paintings.submit(job)
    response = jsonify(_resource(job))
    response.status_code = 202
    response.headers["Location"] = url_for("api.salience.get_painting", painting_id=job.id)
    return response


@bp.get("/salience/paintings/<painting_id>")
def get_painting(painting_id):
    return jsonify(_resource(_salience_job(painting_id)))


@bp.get("/salience/paintings/<painting_id>/best.png")
def get_best_png(painting_id):
    job = _salience_job(painting_id)
    data = service.best_png(job)
    if data is None:
        raise ApiError(409, "not_ready", "No generation of this search is stored yet; the "
                                         "best painting exists once the first one is.")
    return blob_response(data, "image/png", cache_control="no-store")
