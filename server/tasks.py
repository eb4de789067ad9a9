"""Celery wiring (Flask's Celery guide) and the thin painting task.

:func:`celery_init_app` builds the Celery app of a Flask app; its tasks run
inside the Flask application context.  The broker is the kombu filesystem
transport in the instance folder unless ``BROKER_URL`` (environment
``PAINTERLY_BROKER_URL``, e.g. ``redis://127.0.0.1:6379/0``) names another.
Results are not kept by Celery: the jobs table holds them.
"""

from __future__ import annotations

import os

from celery import Celery, Task, shared_task

from . import jobs

__all__ = ["celery_init_app", "broker_url", "is_filesystem_broker", "paint_task"]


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

    celery_app = Celery(app.name, task_cls=FlaskTask)
    celery_app.config_from_object(celery_config(app))
    # Unlike Flask's guide, no ``set_default()`` here: a worker looks a task
    # up in Celery's *current* app, so a process holding several apps (tests)
    # must make the worker's app current when the worker starts, and only
    # then (``server.embedded``; ``celery worker`` does it by itself).  The web
    # side never relies on a current app: it publishes through
    # ``app.extensions["celery"]``.
    app.extensions["celery"] = celery_app
    return celery_app


@shared_task(bind=True, name=jobs.PAINT_TASK, acks_late=True, reject_on_worker_lost=True,
             ignore_result=True, max_retries=None)
def paint_task(self, job_id):
    """Paint one job (thin: the work is :func:`server.jobs.run_job`)."""
    from flask import current_app

    outcome = jobs.run_job(job_id, hostname=self.request.hostname)
    if outcome == jobs.Outcome.BUSY:
        # Delivered again while the row says running: a redelivery after the
        # worker died (or a duplicate).  Look again once a live attempt would
        # have beaten; the attempt counter caps how often a job is redone.
        retries = self.request.retries or 0
        if retries < current_app.config["JOB_MAX_ATTEMPTS"]:
            raise self.retry(countdown=current_app.config["JOB_STALE_AFTER"] + 1)
    return outcome
