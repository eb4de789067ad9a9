"""The Celery worker that ``painterly serve`` runs inside the web process.

A threads pool (one thread per core by default) consuming the app's queue on
the broker the app is configured with: the filesystem transport in the
instance folder unless ``BROKER_URL`` says otherwise.
"""

from __future__ import annotations

import logging
import os
import threading

from .celery_app import is_filesystem_broker
from .paintings.recovery import requeue_after_restart
from .videos.recovery import republish_stranded_chunks

__all__ = ["EmbeddedWorker", "recover_jobs"]

log = logging.getLogger(__name__)


def recover_jobs(app):
    """After a restart, publish again every job still marked queued.

    With the filesystem broker the old queue files are removed first: the
    jobs table is the truth and every queued job gets exactly one fresh
    message.  Running jobs left by the restart stop beating; the watchdog
    requeues them once they are stale.

    Returns
    -------
    list of str
        Ids of the jobs published again.
    """
    celery = app.extensions["celery"]
    if is_filesystem_broker(app):
        with celery.connection_for_write() as conn:
            conn.default_channel.queue_purge(app.config["QUEUE_NAME"])
    with app.app_context():
        ids = requeue_after_restart()
        # The purge dropped the video chunks' messages too.
        chunks = republish_stranded_chunks(older_than=0)["republished"]
    if chunks:
        log.info("republished %d video chunk(s) left by the last run", len(chunks))
    if ids:
        log.info("republished %d queued job(s) left by the last run", len(ids))
    return ids


class EmbeddedWorker:
    """A Celery worker running in a thread of this process.

    Parameters
    ----------
    app : flask.Flask
    concurrency : int, optional
        Pool threads (default: the number of cores).
    loglevel : str, optional
    """

    def __init__(self, app, *, concurrency=None, loglevel="WARNING"):
        self.app = app
        self.celery = app.extensions["celery"]
        self.concurrency = concurrency or os.cpu_count() or 1
        self.loglevel = loglevel
        self.worker = None
        self._thread = None

    def start(self):
        from celery.app.trace import setup_worker_optimizations

        hostname = f"embedded@{os.uname().nodename}"
        # Tasks are looked up in the current Celery app: make it this one.
        self.celery.set_default()
        self.celery.set_current()
        setup_worker_optimizations(self.celery, hostname)
        self.worker = self.celery.WorkController(
            pool_cls="threads", concurrency=self.concurrency, loglevel=self.loglevel,
            queues=[self.app.config["QUEUE_NAME"]], without_heartbeat=True,
            without_mingle=True, without_gossip=True, hostname=hostname)
        self._thread = threading.Thread(target=self.worker.start, name="painterly-worker",
                                        daemon=True)
        self._thread.start()
        log.info("embedded worker started: threads pool, concurrency %d", self.concurrency)
        return self

    def stop(self, timeout=30.0):
        if self.worker is not None:
            self.worker.stop(in_sighandler=False)
        if self._thread is not None:
            self._thread.join(timeout)
