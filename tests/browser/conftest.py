"""Fixtures of the browser tests: the real app, Debian's Chromium, a page.

``live_server`` is the real Painterly app (``server.create_app`` over a
temporary instance folder: SQLite and the filesystem broker) with the embedded
Celery worker of ``painterly serve``, served by werkzeug on a free 127.0.0.1
port, one per test module.  The browser is Debian's Chromium at
/usr/bin/chromium (``make test`` installs it when missing), driven by
Playwright; Playwright's own browser downloads are never used.  Without that
binary or the Python package every browser test is skipped with the reason.
"""

from __future__ import annotations

import contextlib
import os
import re
import threading

import pytest
from PIL import Image
from skimage import data

WARM_PRESET = "van-gogh"

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--no-first-run",
]


def _missing_browser():
    """Why the browser tests cannot run here, or None when they can."""
    if not os.access(CHROMIUM, os.X_OK):
        return (f"browser tests need Debian's Chromium at {CHROMIUM} "
                "(`make browser` or `apt-get install chromium` installs it)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "browser tests need the Python package 'playwright' (pip install -e '.[test]')"
    return None


def browser_app(instance):
    """A Painterly app for a browser test, in the instance folder ``instance``; a developer's
    ``PAINTERLY_*`` settings (database, broker) do not reach it."""
    from server import create_app

    with pytest.MonkeyPatch.context() as env:
        for key in [k for k in os.environ if k.startswith("PAINTERLY_")]:
            env.delenv(key)
        return create_app(test_config={"TESTING": True, "SECRET_KEY": "browser-test",
                                       "THUMBNAIL_SIZE": 64}, instance_path=instance)


@contextlib.contextmanager
def serving(app):
    """Serve ``app`` on a free 127.0.0.1 port in a thread; yields the base URL (no trailing
    slash). On exit the server stops and the app's database is disposed of."""
    from werkzeug.serving import make_server

    from server.db import database

    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    thread = threading.Thread(target=httpd.serve_forever, name="painterly-test-http", daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_port}"
    finally:
        httpd.shutdown()
        thread.join(10)
        database(app).dispose()


@pytest.fixture(scope="module")
def app_kit():
    """:func:`browser_app` and :func:`serving`, for a test module that serves an app of its own."""
    import types

    return types.SimpleNamespace(app=browser_app, serving=serving)


@pytest.fixture(scope="module")
def live_server(tmp_path_factory):
    """The real Painterly app on a free 127.0.0.1 port, with the embedded Celery worker.

    Yields the base URL (no trailing slash). The instance folder (SQLite database, filesystem broker,
    secret key) is a fresh temporary folder.
    """
    from server.embedded import EmbeddedWorker

    app = browser_app(tmp_path_factory.mktemp("instance"))
    # Paint one preset thumbnail first: the engine's JIT compilation (seconds on a fresh checkout) then
    # happens here, not while the page waits on an upload behind the gallery's thumbnail requests.
    warm = app.test_client().get(f"/api/v1/presets/{WARM_PRESET}/thumbnail.png")
    assert warm.status_code == 200, warm.get_data(as_text=True)[:500]
    worker = EmbeddedWorker(app, concurrency=2).start()
    with serving(app) as url:
        try:
            yield url
        finally:
            worker.stop(timeout=10)


@pytest.fixture(scope="module")
def browser():
    """Debian's Chromium, headless; skips the test with the reason when it cannot run."""
    reason = _missing_browser()
    if reason:
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


class ConsoleErrors:
    """The errors a page logs to the browser console.

    A request the server refuses logs "Failed to load resource: ... status of 4xx" for its URL. A test that
    makes the server refuse something on purpose says so with ``allow_refused(path)``; every other console
    error fails the test.
    """

    #: Refusals the studio expects and handles itself: a preview or a photo's preset thumbnail the server
    #: refuses (settings it cannot paint, busy, too slow) is a note on the canvas, not an error.
    HANDLED = (re.compile(r"/api/v1/previews$"), re.compile(r"/api/v1/images/[0-9a-f]+/thumbnails/.+\.png$"))

    def __init__(self):
        self.seen = []  # (text, url)
        self._refused = []

    def record(self, message):
        if message.type == "error":
            self.seen.append((message.text, message.location.get("url", "")))

    def allow_refused(self, path):
        """A request to a URL whose path ends in `path` is refused on purpose."""
        self._refused.append(path)

    def unexpected(self):
        def expected(text, url):
            path_of = url.split("?")[0]
            return (text.startswith("Failed to load resource")
                    and (any(path_of.endswith(path) for path in self._refused)
                         or any(pattern.search(path_of) for pattern in self.HANDLED)))

        return [f"{text} ({url})" for text, url in self.seen if not expected(text, url)]


@pytest.fixture()
def console():
    """The page's console errors; see ConsoleErrors."""
    return ConsoleErrors()


@pytest.fixture()
def new_page(browser, live_server, console):
    """A factory of pages, each in a fresh browser context (a fresh anonymous session) on the live
    server: ``new_page(**context_options)`` (Playwright's ``new_context`` options, e.g. a phone's
    viewport; a 1440 x 900 desktop by default).

    Uncaught JavaScript errors and console errors fail the test (see ConsoleErrors for refusals a test
    causes on purpose).
    """
    contexts, errors = [], []

    def make(**options):
        options = {"viewport": {"width": 1440, "height": 900}, "accept_downloads": True, **options}
        context = browser.new_context(base_url=live_server, **options)
        contexts.append(context)
        context.set_default_timeout(30_000)
        page = context.new_page()
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.on("console", console.record)
        return page

    try:
        yield make
    finally:
        for context in contexts:
            context.close()
    assert not errors, f"JavaScript errors on the page: {errors}"
    assert not console.unexpected(), f"Errors in the browser console: {console.unexpected()}"


@pytest.fixture()
def page(new_page):
    """A desktop page (:func:`new_page`'s default)."""
    return new_page()


@pytest.fixture(scope="module")
def astronaut_png(tmp_path_factory):
    path = tmp_path_factory.mktemp("photos") / "astronaut.png"
    Image.fromarray(data.astronaut()).save(path)
    return path
