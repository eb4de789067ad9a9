"""The per-process caches: what every candidate of an image shares (the decoded
preview-size photo and, for the segmentation space, its
:func:`painter.painters.segmentation.painter.prepare` result;
``app.extensions["painterly.evolve_cache"]``), and the search state of recently
rated sessions (``app.extensions["painterly.evolve_ga_cache"]``)."""

from __future__ import annotations

import collections
import threading

from flask import current_app

__all__ = ["PreviewCache", "init_app", "preview_cache", "preview_pixels", "ga_cache"]

_KEY = "painterly.evolve_cache"
_GA_KEY = "painterly.evolve_ga_cache"


def init_app(app):
    """Give ``app`` its caches: ``EVOLVE_CACHE_SIZE`` entries of per-image work, and
    ``EVOLVE_GA_CACHE_SIZE`` sessions' search states (so a rating need not replay)."""
    app.extensions[_KEY] = PreviewCache(app.config["EVOLVE_CACHE_SIZE"])
    app.extensions[_GA_KEY] = PreviewCache(app.config.get("EVOLVE_GA_CACHE_SIZE", 32))


def preview_cache(app=None):
    """The per-image cache of ``app`` (default: the current app)."""
    return (app or current_app).extensions[_KEY]


def preview_pixels(image, size):
    """The photo of ``image`` (an ``images`` row) reduced to ``size`` px, read-only,
    decoded once per process and size (evolution candidates and studio previews
    share it)."""
    from ..images.service import image_pixels

    def compute():
        pixels = image_pixels(image, max_size=size)
        pixels.setflags(write=False)
        return pixels

    return preview_cache().get(("pixels", image.id, size), compute)


def ga_cache(app=None):
    """The cache of search states of ``app``, keyed ``("ga", evolution id, revision)``."""
    return (app or current_app).extensions[_GA_KEY]


class PreviewCache:
    """A thread-safe LRU of values computed once per key (one computation at a time per key).

    Parameters
    ----------
    capacity : int
        Entries kept; the least recently used is dropped beyond it.
    """

    def __init__(self, capacity):
        self.capacity = max(1, int(capacity))
        self._items = collections.OrderedDict()
        self._lock = threading.Lock()
        self._key_locks = {}
        self.hits = 0
        self.misses = 0

    def get(self, key, compute):
        """The value of ``key``, calling ``compute()`` if it is not cached."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                self.hits += 1
                return self._items[key]
            key_lock = self._key_locks.setdefault(key, threading.Lock())
        with key_lock:
            with self._lock:
                if key in self._items:
                    self._items.move_to_end(key)
                    self.hits += 1
                    return self._items[key]
            value = compute()
            with self._lock:
                self.misses += 1
                self._items[key] = value
                self._items.move_to_end(key)
                while len(self._items) > self.capacity:
                    self._items.popitem(last=False)
                self._key_locks.pop(key, None)
            return value
