"""Warming up the engine when a server or worker process starts.

``painterly serve`` and every ``painterly worker`` process paint a small
synthetic photo with each registered painter in a background thread
(:func:`painter.painters.warmup.warm_up`): that compiles the engine's numba
kernels on a fresh install and loads them from numba's cache otherwise, so no
visitor's painting waits on compilation.  ``serve`` then paints the preset
thumbnails the studio's gallery asks for first.

The state of the warm-up (``warming``, ``ready`` or ``failed``) is kept on the
app (``app.extensions["painterly.warmup"]``); ``GET /healthz`` reports it as
``engine`` and the studio shows "Warming up the painter..." until it is
``ready``.  An app that never started a warm-up (tests, a WSGI server of
your own) reports ``ready``: its kernels load on first use as before.
"""

from __future__ import annotations

import logging
import threading
import time

__all__ = ["Warmup", "paint_thumbnails", "start_warmup", "warmup_state"]

log = logging.getLogger(__name__)

EXTENSION = "painterly.warmup"


class Warmup:
    """The warm-up of one process: a background thread and its state.

    Attributes
    ----------
    state : str
        ``"warming"`` until the thread has painted everything, then
        ``"ready"`` (or ``"failed"`` if a painting raised: the server still
        works, its first paintings are merely slow).
    done, total : int
        Paintings of the warm-up made so far and in all.
    seconds : float or None
        How long the warm-up took, once it ended.
    """

    def __init__(self, *, painters=None, after=None):
        self._painters = painters
        self._after = after
        self._lock = threading.Lock()
        self._finished = threading.Event()
        self.state = "warming"
        self.done = 0
        self.total = 0
        self.seconds = None
        self.thread = None

    def start(self):
        """Start the background thread; returns ``self``."""
        self.thread = threading.Thread(target=self._run, name="painterly-warmup", daemon=True)
        self.thread.start()
        return self

    def wait(self, timeout=None):
        """Block until the warm-up ended (or ``timeout`` seconds); returns whether it ended."""
        return self._finished.wait(timeout)

    def to_dict(self):
        """``{"state", "done", "total", "seconds"}`` as ``/healthz`` reports it."""
        with self._lock:
            return {"state": self.state, "done": self.done, "total": self.total,
                    "seconds": None if self.seconds is None else round(self.seconds, 2)}

    def _progress(self, done, total, name):
        with self._lock:
            self.done, self.total = done, total

    def _run(self):
        from painter.painters.warmup import warm_up

        t0 = time.perf_counter()
        try:
            per_painter = warm_up(painters=self._painters, progress=self._progress)
            if self._after is not None:
                self._after()
            state = "ready"
            log.info("engine warmed up in %.1f s (%s)", time.perf_counter() - t0,
                     ", ".join(f"{k} {v:.1f} s" for k, v in per_painter.items()))
        except Exception:
            state = "failed"
            log.exception("warming up the engine failed; the first paintings will be slow")
        with self._lock:
            self.state = state
            self.seconds = time.perf_counter() - t0
        self._finished.set()


def start_warmup(app=None, *, painters=None, after=None):
    """Start warming up this process in the background.

    Parameters
    ----------
    app : flask.Flask, optional
        Where to keep the state for ``/healthz``; None for a process without
        a web side of its own (a worker's pool process).
    painters : iterable of str, optional
        Which painters to warm up; all registered ones by default.
    after : callable, optional
        Called in the thread once the painters are warm (e.g. painting the
        preset thumbnails); what it raises marks the warm-up ``failed``.

    Returns
    -------
    Warmup
    """
    warmup = Warmup(painters=painters, after=after)
    if app is not None:
        app.extensions[EXTENSION] = warmup
    return warmup.start()


def warmup_state(app):
    """The warm-up of ``app`` as a dict; ``{"state": "ready"}`` when none was started."""
    warmup = app.extensions.get(EXTENSION)
    return {"state": "ready"} if warmup is None else warmup.to_dict()


def paint_thumbnails(app):
    """Paint (or find cached) every layered preset's gallery thumbnail.

    Returns
    -------
    int
        How many thumbnails are ready.
    """
    from painter.style import PRESETS

    from .presets.thumbnails import thumbnail_png

    for preset in PRESETS.values():
        with app.app_context():
            thumbnail_png(preset)
    return len(PRESETS)
