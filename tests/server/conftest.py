"""Fixtures of the web studio tests.

``app`` is one app per test module and backend over a temporary instance
folder, with a REAL Celery worker (``celery.contrib.testing.worker.
start_worker``, threads pool) consuming its broker; tests on it are kept apart
by owners (every ``client`` is a new cookie jar, hence a new owner).
``make_app`` builds apps of one test's own (own instance folder, database
schema and queue), for tests that need other settings, no worker or a
restart.  The ``backend`` is ``embedded`` (SQLite + filesystem transport) by
default; parametrise it indirectly with ``redis``, ``postgres`` or
``scaleout`` (PostgreSQL + Redis); a missing service skips with the reason.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from painter_synth import SHAPES, shape_id
from PIL import Image
from serverkit import Backend, base_config, png_bytes, worker_for


@pytest.fixture(scope="module")
def clean_env():
    """No PAINTERLY_* variable of the calling shell leaks into the tests."""
    with pytest.MonkeyPatch.context() as mp:
        for key in list(os.environ):
            if key.startswith("PAINTERLY_"):
                mp.delenv(key)
        yield


@pytest.fixture(scope="module")
def backend(request):
    backend = Backend(getattr(request, "param", "embedded"))
    yield backend
    backend.close()


def _create(config, instance_path):
    from server import create_app

    return create_app(config, instance_path=instance_path)


@pytest.fixture(scope="module")
def app(backend, tmp_path_factory, clean_env):
    from server.db import database

    app = _create(base_config(**backend.config()), tmp_path_factory.mktemp("instance"))
    yield app
    database(app).dispose()


@pytest.fixture(scope="module")
def worker(app):
    with worker_for(app) as w:
        yield w


@pytest.fixture
def client(app, worker):
    """A test client (its own cookie jar: a new owner) with a live worker."""
    return app.test_client()


@pytest.fixture
def make_app(backend, tmp_path, clean_env):
    """Factory of apps of this test: all share one instance folder, database and queue."""
    from server.db import database

    apps = []
    isolation = {}

    def factory(**overrides):
        if not apps:
            isolation.update(backend.config())
        app = _create(base_config(**{**isolation, **overrides}), tmp_path / "instance")
        apps.append(app)
        return app

    yield factory
    for app in apps:
        database(app).dispose()


@pytest.fixture
def bare_app(make_app):
    """An app of this test with no worker: its jobs stay queued."""
    return make_app()


@pytest.fixture
def bare_client(bare_app):
    return bare_app.test_client()


@pytest.fixture(scope="session")
def astronaut_png():
    from skimage import data

    image = Image.fromarray(data.astronaut()).resize((96, 96), Image.LANCZOS)
    return png_bytes(np.asarray(image))


@pytest.fixture(scope="session", params=SHAPES, ids=shape_id)
def astronaut_png_any(request):
    """``(png, (H, W))``: the astronaut as a PNG on each test canvas (square, then odd)."""
    from skimage import data

    height, width = request.param
    image = Image.fromarray(data.astronaut()).resize((width, height), Image.LANCZOS)
    return png_bytes(np.asarray(image)), (height, width)


@pytest.fixture(scope="session")
def photo_png_at():
    """Factory ``photo_png_at((H, W), name="chelsea")``: a skimage photo as a PNG of that size."""
    from skimage import data

    def make(shape, name="chelsea"):
        height, width = shape
        image = Image.fromarray(getattr(data, name)())
        if image.size != (width, height):
            image = image.resize((width, height), Image.LANCZOS)
        return png_bytes(np.asarray(image))

    return make
