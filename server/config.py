"""Default settings and the instance-folder secret key.

Every setting can be given in the instance folder's ``config.py``, in
``create_app(test_config)`` or as an environment variable prefixed
``PAINTERLY_`` (``PAINTERLY_DATABASE_URL``, ``PAINTERLY_BROKER_URL``,
``PAINTERLY_SECRET_KEY``, ``PAINTERLY_JOB_TIME_LIMIT=900``, ...; values are
parsed as JSON when they can be).
"""

from __future__ import annotations

import datetime as dt
import os
import secrets

__all__ = ["DEFAULTS", "load_secret_key"]

MiB = 1024 * 1024

DEFAULTS = {
    # Storage and broker: SQLite and the filesystem transport in the instance
    # folder when unset.
    "DATABASE_URL": None,
    "BROKER_URL": None,
    "QUEUE_NAME": "painterly",
    "BROKER_POLLING_INTERVAL": 0.1,
    # Identity.
    "SECRET_KEY": None,
    "SESSION_COOKIE_NAME": "painterly_session",
    "SESSION_COOKIE_HTTPONLY": True,
    "SESSION_COOKIE_SAMESITE": "Lax",
    "PERMANENT_SESSION_LIFETIME": dt.timedelta(days=365),
    # Request limits: the whole body, a JSON body, the pixels of an upload.
    "MAX_CONTENT_LENGTH": 32 * MiB,
    "MAX_JSON_LENGTH": 256 * 1024,
    "MAX_IMAGE_PIXELS": 25_000_000,
    # Jobs.
    "DEFAULT_MAX_SIZE": 1024,
    "JOB_SOFT_TIME_LIMIT": 600,
    "JOB_TIME_LIMIT": 660,
    "JOB_MAX_ATTEMPTS": 3,
    "JOB_STALE_AFTER": 60,
    "PROGRESS_INTERVAL": 0.1,
    "WATCHDOG_INTERVAL": 10.0,
    "LIST_LIMIT": 100,
    # Preset thumbnails: longest side of the sample photo, engine seed.
    "THUMBNAIL_SIZE": 192,
    "THUMBNAIL_SEED": 1,
    # Evolutions: longest side of the candidate previews (the studio shows them at
    # about this size), GA population size (seed 000), prepared images and search
    # states kept per process.
    "EVOLVE_PREVIEW_SIZE": 256,
    "EVOLVE_POPULATION": 1000,
    "EVOLVE_CACHE_SIZE": 8,
    "EVOLVE_GA_CACHE_SIZE": 32,
}

_SECRET_FILE = "secret_key"


def load_secret_key(instance_path):
    """Read the instance folder's secret key, creating it once if missing.

    The file is created atomically with mode 0600, so a web server and a
    worker starting together agree on one key.
    """
    path = os.path.join(instance_path, _SECRET_FILE)
    try:
        with open(path, encoding="ascii") as fh:
            key = fh.read().strip()
        if key:
            return key
    except FileNotFoundError:
        pass
    key = secrets.token_hex(32)
    tmp = f"{path}.{os.getpid()}.{secrets.token_hex(4)}"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="ascii") as fh:
        fh.write(key + "\n")
    try:
        # link() fails if another process created the key first: keep theirs.
        os.link(tmp, path)
    except FileExistsError:
        pass
    finally:
        os.unlink(tmp)
    with open(path, encoding="ascii") as fh:
        return fh.read().strip()
