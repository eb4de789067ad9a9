"""The HTTP API v1: one blueprint at ``/api/v1`` holding every feature's.

Each feature (``server.<feature>.views``) is a blueprint of its own, nested
here, so its endpoints are named ``api.<feature>.<view>``.  Here too: JSON
answers are not stored by caches unless a view says otherwise, and the
OpenAPI document (:mod:`server.openapi`) is served.
"""

from __future__ import annotations

from flask import Blueprint, jsonify

from .evolutions import views as evolutions
from .field import views as field
from .images import views as images
from .painters import views as painters
from .paintings import views as paintings
from .presets import views as presets
from .previews import views as previews
from .projects import views as projects
from .regions import views as regions
from .salience import views as salience
from .tokens import views as tokens
from .videos import views as videos
from .work import views as work

__all__ = ["bp"]

bp = Blueprint("api", __name__, url_prefix="/api/v1")
for _feature in (tokens, images, presets, painters, paintings, previews, regions, field,
                 evolutions, videos, salience, work, projects):
    bp.register_blueprint(_feature.bp)


@bp.after_request
def _no_store(response):
    if response.mimetype == "application/json" and "Cache-Control" not in response.headers:
        response.headers["Cache-Control"] = "no-store"
    return response


@bp.get("/openapi.json")
def get_openapi():
    from .openapi import openapi_document

    response = jsonify(openapi_document())
    response.headers["Cache-Control"] = "public, max-age=300"
    return response
