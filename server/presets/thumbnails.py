"""Preset thumbnails: a bundled sample photo painted by the engine, cached.

The sample is scikit-image's astronaut (shipped inside the scikit-image
package), shrunk to ``THUMBNAIL_SIZE`` pixels.  A thumbnail is painted on its
first request and kept as a blob whose ``cache_key`` names the preset, a hash
of its style and the settings, so a changed preset gets a new thumbnail and
every web server shares the cache through the database.
"""

from __future__ import annotations

import hashlib
import json
import threading

from flask import current_app
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from ..db import get_db, read_blob, store_blob
from ..models import Blob

__all__ = ["thumbnail_png", "cache_key"]

# One lock per process: two requests for the same thumbnail paint it once.
_LOCK = threading.Lock()


def cache_key(preset):
    """The blob cache key of ``preset``'s thumbnail."""
    cfg = current_app.config
    spec = json.dumps({"style": preset.style.to_dict(), "size": cfg["THUMBNAIL_SIZE"],
                       "seed": cfg["THUMBNAIL_SEED"], "sample": "astronaut"}, sort_keys=True)
    digest = hashlib.sha256(spec.encode("utf-8")).hexdigest()[:24]
    return f"thumbnail:{preset.name}:{digest}"


def _sample(size):
    from skimage import data

    from painter.imageio import resize_to_max, to_float

    return resize_to_max(to_float(data.astronaut()), size)


def _render(preset):
    from painter.painters.layered import paint

    cfg = current_app.config
    painting = paint(_sample(cfg["THUMBNAIL_SIZE"]), preset.style, seed=cfg["THUMBNAIL_SEED"])
    return painting.to_png()


def _cached(db, key):
    blob_id = db.scalar(select(Blob.id).where(Blob.cache_key == key))
    if blob_id is None:
        return None
    return read_blob(db, blob_id)


def thumbnail_png(preset):
    """Return ``(png_bytes, sha256)`` of the preset's thumbnail, painting it if needed."""
    db = get_db()
    key = cache_key(preset)
    hit = _cached(db, key)
    if hit is None:
        with _LOCK:
            hit = _cached(db, key)
            if hit is None:
                png = _render(preset)
                blob = store_blob(db, png, kind="thumbnail", media_type="image/png",
                                  cache_key=key)
                try:
                    db.commit()
                    hit = (png, "image/png", blob.sha256)
                except IntegrityError:
                    # Another server process stored it first.
                    db.rollback()
                    hit = _cached(db, key)
    data, _, sha = hit
    return data, sha
