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

__all__ = ["DEFAULTS", "PAGE_CSP", "DOWNLOAD_CSP", "load_secret_key"]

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
    # Origins besides the request's own Host whose pages may send cookie-authenticated
    # POST/PUT/PATCH/DELETE (server.csrf), e.g. ["https://paint.example.org"].
    "TRUSTED_ORIGINS": [],
    # Request limits: the whole body, a JSON body, the pixels of an upload.
    "MAX_CONTENT_LENGTH": 32 * MiB,
    "MAX_JSON_LENGTH": 256 * 1024,
    # A project's saved document (server.projects), without its photo and labels.
    "MAX_PROJECT_LENGTH": 2 * MiB,
    # Parts of a multipart body (an upload is one, 'file'): Flask's setting.
    "MAX_FORM_PARTS": 16,
    "MAX_IMAGE_PIXELS": 25_000_000,
    # Frames of an uploaded TIFF/GIF/WebP/APNG (only the first is painted),
    # counted with this cap: a file of more is refused after reading cap + 1.
    "MAX_IMAGE_FRAMES": 100,
    # Work on request threads (server.limits): concurrent decodes per process and
    # how long a request waits for one (then 503), drawn shapes per request.
    "DECODE_CONCURRENCY": 2,
    # Segmentations and field previews of larger images are deferred to a worker
    # (202 + GET /api/v1/work/{id}); smaller ones are answered in the request.
    "SYNC_MAX_PIXELS": 1_000_000,
    # A segmentation's overlay PNG (drawn scaled over the photo) is made at most
    # this many pixels on its longest side.
    "OVERLAY_MAX_SIZE": 2048,
    "DECODE_WAIT": 3.0,
    "MAX_SHAPES": 1000,
    "MAX_SHAPE_POINTS": 100_000,
    "MAX_SHAPE_AREA": 8,
    # Jobs.
    "DEFAULT_MAX_SIZE": 1024,
    # Most strokes a painting may have: a layered painting's bound is checked before
    # it starts (422 too_many_strokes), any other painter's when painted.
    "MAX_STROKES": 4_000_000,
    # A painting of more strokes has its SVG / stroke JSON built by a worker (the
    # download answers 202 until then); results larger than BLOB_INLINE_MAX are
    # files in BLOB_DIR (default <instance>/blobs; shared storage when scaled out).
    "EXPORT_INLINE_STROKES": 100_000,
    "EXPORT_RETRY_AFTER": 2,
    # Strokes an export writes per piece (its memory beyond the stroke set).
    "EXPORT_CHUNK": 20_000,
    "BLOB_INLINE_MAX": 16 * MiB,
    "BLOB_DIR": None,
    "JOB_SOFT_TIME_LIMIT": 600,
    "JOB_TIME_LIMIT": 660,
    "JOB_MAX_ATTEMPTS": 3,
    "JOB_STALE_AFTER": 60,
    # A job or candidate render queued longer than this is published again by the
    # watchdog (the broker may have lost its message: a Redis restarted empty).
    "JOB_REPUBLISH_AFTER": 300,
    "PROGRESS_INTERVAL": 0.1,
    "WATCHDOG_INTERVAL": 10.0,
    "LIST_LIMIT": 100,
    # Per-owner quotas (server.quotas): 429 with Retry-After beyond them.
    "MAX_ACTIVE_JOBS": 8,
    "MAX_ACTIVE_RENDERS": 90,
    "MAX_STORAGE_BYTES": 512 * MiB,
    "QUOTA_RETRY_AFTER": 30,
    "STORAGE_RETRY_AFTER": 3600,
    # Retention (server.storage, `painterly gc`): owners without an API token
    # inactive this long are deleted with all they made.
    "ANONYMOUS_RETENTION_DAYS": 30,
    # Warm-up at start (server.warmup): the painters whose kernels `painterly
    # serve` and every `painterly worker` process compile or load in the
    # background (None: every registered painter; [] none).
    "WARMUP_PAINTERS": None,
    # Uploads: longest side of the JPEG thumbnail made once when an upload is
    # checked (server.images).
    "IMAGE_THUMBNAIL_SIZE": 512,
    # Exports (server.paintings.renders): the largest re-rendered print export
    # (2x / 4x) in pixels, and the time-lapse's frames (at most, and their
    # longest side) and frame rate.
    "EXPORT_MAX_PIXELS": 25_000_000,
    "TIMELAPSE_MAX_FRAMES": 96,
    "TIMELAPSE_MAX_SIZE": 720,
    "TIMELAPSE_FPS": 12,
    # Preset thumbnails: longest side of the sample photo, engine seed.
    "THUMBNAIL_SIZE": 192,
    "THUMBNAIL_SEED": 1,
    # Studio previews (server.previews): longest side of a preview (default and
    # most), of a per-photo preset thumbnail, the seed of a preview without one,
    # and the admission of preview work on request threads (server.previews.gate).
    "PREVIEW_SIZE": 320,
    "PREVIEW_MAX_SIZE": 512,
    "PREVIEW_THUMBNAIL_SIZE": 128,
    "PREVIEW_SEED": 1,
    "PREVIEW_CONCURRENCY": 2,
    "PREVIEW_PER_OWNER": 3,
    "PREVIEW_WAIT": 3.0,
    "PREVIEW_TIME_LIMIT": 8.0,
    # Evolutions: longest side of the candidate previews (the studio shows them at
    # about this size), GA population size (seed 000), prepared images and search
    # states kept per process.
    "EVOLVE_PREVIEW_SIZE": 256,
    "EVOLVE_POPULATION": 1000,
    "EVOLVE_CACHE_SIZE": 8,
    "EVOLVE_GA_CACHE_SIZE": 32,
    # Videos (server.videos): upload limits, checked before decoding and while
    # decoding; the working size of paintings and of frame previews.
    "VIDEO_MAX_FRAMES": 300,
    "VIDEO_MAX_SECONDS": 60.0,
    "VIDEO_MAX_PIXELS": 1920 * 1080,
    "VIDEO_MAX_PIXELS_PER_SECOND": 1920 * 1080 * 30.0,
    "VIDEO_DEFAULT_MAX_SIZE": 640,
    "VIDEO_PREVIEW_MAX_SIZE": 384,
    # A clip longer than this is painted in chunks of about this many frames,
    # one task each (so a pool of workers shares it), overlapping by
    # VIDEO_CHUNK_OVERLAP frames that are cross-faded; scene cuts split it too.
    "VIDEO_CHUNK_FRAMES": 96,
    "VIDEO_CHUNK_OVERLAP": 6,
    # Salience (server.salience): longest side the overlays and the training are
    # computed at; models per owner; analyses kept per process; whether a GA
    # generation's evaluations are published as a Celery group (else the job's own
    # worker evaluates them all); seconds between the driver's looks at them.
    "SALIENCE_MAX_SIZE": 512,
    "SALIENCE_MAX_MODELS": 20,
    "SALIENCE_CACHE_SIZE": 4,
    "SALIENCE_PUBLISH": True,
    "SALIENCE_POLL": 0.05,
}

#: The Content-Security-Policy of every answer but downloads: the studio's own
#: scripts, workers and images (plus the data:/blob: URLs it draws), its own
#: style sheets and the style attributes its modules set (static/js/dom.js),
#: never framed, forms posted only to itself.
PAGE_CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
            "img-src 'self' data: blob:; worker-src 'self' blob:; connect-src 'self'; "
            "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'")
#: ... and of downloads (an SVG opened on its own runs nothing, loads nothing).
DOWNLOAD_CSP = "default-src 'none'; style-src 'unsafe-inline'; sandbox; frame-ancestors 'none'"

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
