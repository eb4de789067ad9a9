"""Painterly's web studio: a Flask app, Celery jobs, a database and an HTTP API.

``create_app()`` builds the app (Flask's factory pattern); ``painterly serve``
runs it with an embedded Celery worker, ``painterly worker`` runs real Celery
workers for scaling out (see :mod:`server.cli`).

Layout
------
Shared layers, then one package per feature of the API, each as ``views``
(the blueprint, nested under ``/api/v1`` by ``server.api``), ``service``
(the web side's work), ``tasks`` and the worker body where it has jobs, and
``openapi`` (its part of the document).  Workers import the engine and
storage, never views; no module imports another's private names; the engine
(``painter``) never imports the server.

``server.config``       default settings, the instance secret key
``server.models``       database tables
``server.db``           the database resource, ids, blobs, the schema upgrade at startup
``server.identity``     session owners and API tokens
``server.csrf``         unsafe cookie requests only from the studio's own origin
``server.errors``       the JSON error format and its handlers
``server.http``         what every view shares: ownership, errors, timestamps, files
``server.validation``   request checks every feature shares
``server.limits``       bounded work on request threads: decode slots, drawn shapes
``server.quotas``       per-owner limits on active jobs, renders and storage (429)
``server.storage``      an owner's storage, deleting resources with their blobs, gc
``server.schema``       OpenAPI building blocks
``server.openapi``      the OpenAPI 3.1 document, assembled from the features'
``server.api``          the ``/api/v1`` blueprint holding the features'
``server.celery_app``   the Celery app of a Flask app; publishing
``server.tokens``       ``POST /api/v1/tokens``
``server.images``       uploads and their pixels
``server.presets``      presets and their thumbnails
``server.painters``     the painter registry: every painter, its parameters and schemas
``server.paintings``    painting jobs: views, service, worker, recovery, results, task
``server.regions``      segmentations, region styles, style-map previews
``server.field``        design elements and the field preview
``server.evolutions``   interactive genetic search sessions
``server.pages``        the editor page
``server.health``       ``GET /healthz``
``server.watchdog``     the thread that runs the job checks
``server.embedded``     the in-process Celery worker of ``painterly serve``
``server.wsgi``         the waitress server of ``painterly serve``, its own errors in JSON
``server.cli``          ``painterly serve`` and ``painterly worker``
``server.commands``     the ``painterly`` console script
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["create_app", "celery_init_app", "REPO_ROOT"]

#: The repository (or source tree) root holding ``templates/`` and ``static/``.
REPO_ROOT = Path(__file__).resolve().parent.parent


def create_app(test_config=None, *, instance_path=None):
    """Build the Flask app.

    Configuration is read in this order, later sources winning: the
    defaults (:data:`server.config.DEFAULTS`), the instance folder's
    ``config.py``, ``test_config``, then ``PAINTERLY_*`` environment
    variables.

    Parameters
    ----------
    test_config : mapping, optional
        Settings for tests (``DATABASE_URL``, ``BROKER_URL``, limits, ...).
    instance_path : str or os.PathLike, optional
        The instance folder (database, broker queue, secret key); Flask's
        default when omitted.

    Returns
    -------
    flask.Flask
        With ``app.extensions["celery"]`` set.
    """
    # Flask is imported here, not at the top: the package is also the home of
    # the ``painterly`` script, whose engine commands never start a web app.
    from flask import Flask

    from . import api, config, csrf, db, errors, health, pages
    from .celery_app import celery_init_app as _celery_init_app

    # The worker tasks of every feature, so that a worker of this app knows them.
    from .evolutions import cache as evolve_cache
    from .evolutions import tasks as _evolve_tasks  # noqa: F401
    from .paintings import tasks as _paint_tasks  # noqa: F401
    from .salience import tasks as _salience_tasks  # noqa: F401
    from .videos import tasks as _video_tasks  # noqa: F401
    from .work import tasks as _work_tasks  # noqa: F401

    app = Flask(__name__, instance_path=os.fspath(instance_path) if instance_path else None,
                instance_relative_config=True,
                template_folder=str(REPO_ROOT / "templates"),
                static_folder=str(REPO_ROOT / "static"), static_url_path="/static")
    app.config.from_mapping(config.DEFAULTS)
    app.config.from_pyfile("config.py", silent=True)
    if test_config is not None:
        app.config.from_mapping(test_config)
    app.config.from_prefixed_env("PAINTERLY")
    os.makedirs(app.instance_path, exist_ok=True)
    if not app.config.get("SECRET_KEY"):
        app.config["SECRET_KEY"] = config.load_secret_key(app.instance_path)
    app.json.sort_keys = False
    # "//x" is a 404 like any unknown path, not a 308 HTML redirect to "/x"
    # (before any route is added: a rule takes the setting when it is bound).
    app.url_map.merge_slashes = False
    for rule in app.url_map.iter_rules():          # the static route, added by Flask
        rule.merge_slashes = False

    errors.init_app(app)
    csrf.init_app(app)
    db.init_app(app)
    _celery_init_app(app)
    app.register_blueprint(pages.bp)
    app.register_blueprint(api.bp)
    app.register_blueprint(health.bp)
    evolve_cache.init_app(app)

    @app.after_request
    def _security_headers(response):
        response.headers.setdefault("X-Content-Type-Options", "nosniff")
        response.headers.setdefault("Referrer-Policy", "same-origin")
        response.headers.setdefault("Content-Security-Policy", config.PAGE_CSP)
        response.headers.setdefault("X-Frame-Options", "DENY")
        return response

    return app


def celery_init_app(app):
    """Create (again) the Celery app of ``app``; see :mod:`server.celery_app`."""
    from .celery_app import celery_init_app as _celery_init_app

    return _celery_init_app(app)
