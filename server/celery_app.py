"""Celery wiring (Flask's Celery guide): the Celery app of a Flask app, and how
messages are published to it.

:func:`celery_init_app` builds the Celery app of a Flask app; its tasks run
inside the Flask application context.  The broker is the kombu filesystem
transport in the instance folder unless ``BROKER_URL`` (environment
``PAINTERLY_BROKER_URL``, e.g. ``redis://127.0.0.1:6379/0``) names another.
Results are not kept by Celery: the jobs table holds them.  The tasks live
with their features (``server.paintings.tasks``, ``server.evolutions.tasks``);
this module knows none of them.
"""

from __future__ import annotations

import os

from celery import Celery, Task
from flask import current_app

__all__ = ["celery_init_app", "celery_app", "broker_url", "is_filesystem_broker",
           "PUBLISH_RETRY"]

#: How a web server retries handing a message to the broker before the
#: request fails with 503 (``retry_policy`` of Celery's publishing calls).
PUBLISH_RETRY = {"max_retries": 2, "interval_start": 0.1, "interval_step": 0.2,
                 "interval_max": 0.5}


def celery_app(app=None):
    """The Celery app of ``app`` (default: the current Flask app)."""
    return (app or current_app).extensions["celery"]


def broker_url(app):
    return app.config.get("BROKER_URL") or "filesystem://localhost/"


def is_filesystem_broker(app):
    return broker_url(app).startswith("filesystem:")


def _filesystem_options(app):
    root = os.path.join(app.instance_path, "broker")
    queue = os.path.join(root, "queue")
    control = os.path.join(root, "control")
    for folder in (queue, control):
        os.makedirs(folder, exist_ok=True)
    return {"data_folder_in": queue, "data_folder_out": queue, "control_folder": control,
            "store_processed": False, "polling_interval": app.config["BROKER_POLLING_INTERVAL"]}


def celery_config(app):
    """The Celery settings derived from the Flask config."""
    cfg = app.config
    url = broker_url(app)
    config = {
        "broker_url": url,
        "broker_connection_retry_on_startup": True,
        "broker_connection_timeout": 5,
        "result_backend": None,
        "task_ignore_result": True,
        "task_serializer": "json",
        "accept_content": ["json"],
        "task_default_queue": cfg["QUEUE_NAME"],
        # A job's message is acknowledged only once the task returns, and put
        # back if the worker process running it dies.
        "task_acks_late": True,
        "task_reject_on_worker_lost": True,
        "task_soft_time_limit": cfg["JOB_SOFT_TIME_LIMIT"],
        "task_time_limit": cfg["JOB_TIME_LIMIT"],
        "worker_prefetch_multiplier": 1,
        "worker_hijack_root_logger": False,
        "worker_redirect_stdouts": False,
    }
    if is_filesystem_broker(app):
        # kombu's own filesystem transport can hand a consumer a half-written
        # message, which stops the worker: ours writes them atomically.
        config["broker_transport"] = "server.fsqueue:Transport"
        config["broker_transport_options"] = _filesystem_options(app)
        # Remote control needs a broadcast exchange; nothing here uses it.
        config["worker_enable_remote_control"] = False
    else:
        # An unacknowledged message comes back after this long if its whole
        # worker vanished: longer than any job may run.
        config["broker_transport_options"] = {
            "visibility_timeout": int(cfg["JOB_TIME_LIMIT"] + 4 * cfg["JOB_STALE_AFTER"] + 60)}
    config.update(cfg.get("CELERY") or {})
    return config


def celery_init_app(app):
    """Create the Celery app of ``app`` and keep it in ``app.extensions["celery"]``."""

    class FlaskTask(Task):
        def __call__(self, *args, **kwargs):
            with app.app_context():
                return self.run(*args, **kwargs)

    celery = Celery(app.name, task_cls=FlaskTask)
    celery.config_from_object(celery_config(app))
    # Unlike Flask's guide, no ``set_default()`` here: a worker looks a task
    # up in Celery's *current* app, so a process holding several apps (tests)
    # must make the worker's app current when the worker starts, and only
    # then (``server.embedded``; ``celery worker`` does it by itself).  The web
    # side never relies on a current app: it publishes through
    # ``app.extensions["celery"]``.
    app.extensions["celery"] = celery
    return celery
