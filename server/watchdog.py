"""The watchdog: a thread that runs :func:`server.paintings.recovery.check_jobs` (stale
and stranded jobs), :func:`server.evolutions.recovery.republish_stranded_renders` and
:func:`server.videos.recovery.republish_stranded_chunks` (video chunks) periodically.

``painterly serve`` runs one beside its embedded worker and ``painterly
worker`` one in each worker's main process; their checks are conditional
updates, so any number can run at once.
"""

from __future__ import annotations

import logging
import threading

from .evolutions.recovery import republish_stranded_renders
from .paintings.recovery import check_jobs
from .videos.recovery import republish_stranded_chunks
from .work.service import republish_stranded_work

__all__ = ["Watchdog"]

log = logging.getLogger(__name__)


class Watchdog:
    """Run the job checks of ``app`` every ``interval`` seconds in a daemon thread.

    Parameters
    ----------
    app : flask.Flask
    interval : float, optional
        Seconds between checks (default: the app's ``WATCHDOG_INTERVAL``).
    """

    def __init__(self, app, *, interval=None):
        self.app = app
        self.interval = float(interval if interval is not None
                              else app.config["WATCHDOG_INTERVAL"])
        self._stop = threading.Event()
        self._thread = None

    def check_once(self, *, now=None):
        """One pass; returns what :func:`check_jobs` returned, with ``"renders"``: the
        candidate renders published again (errors are logged, None returned)."""
        try:
            with self.app.app_context():
                report = check_jobs(now=now)
                report["renders"] = republish_stranded_renders(now=now)
                report["video_chunks"] = republish_stranded_chunks(now=now)
                report["work"] = republish_stranded_work(now=now)
                return report
        except Exception:
            log.exception("watchdog check failed")
            return None

    def _run(self):
        while not self._stop.wait(self.interval):
            self.check_once()

    def start(self):
        self._thread = threading.Thread(target=self._run, name="painterly-watchdog",
                                        daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout=5.0):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
