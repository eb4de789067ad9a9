"""The studio says "Warming up the painter…" while the server's engine warms up, and stops saying it."""

from __future__ import annotations

import threading

import pytest


@pytest.fixture(scope="module")
def warming(tmp_path_factory, app_kit):
    """A live app whose warm-up is held until the test releases it; yields (url, release)."""
    from server.warmup import start_warmup

    app = app_kit.app(tmp_path_factory.mktemp("instance"))
    release = threading.Event()
    warmup = start_warmup(app, painters=[], after=lambda: release.wait(120))
    with app_kit.serving(app) as url:
        try:
            yield url, release
        finally:
            release.set()
            warmup.wait(30)


def test_the_warming_up_hint_shows_until_the_engine_is_ready(browser, warming):
    url, release = warming
    context = browser.new_context(base_url=url, viewport={"width": 1400, "height": 900})
    errors = []
    try:
        page = context.new_page()
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto("/")
        hint = page.locator("#warmup-hint")
        hint.wait_for(state="visible", timeout=15_000)
        assert "Warming up the painter" in hint.inner_text()
        assert hint.get_attribute("role") == "status"
        release.set()
        hint.wait_for(state="hidden", timeout=15_000)
        page.reload()
        page.wait_for_selector("#app[data-ready='true']")
        page.wait_for_timeout(500)
        assert not hint.is_visible()
    finally:
        context.close()
    assert not errors, errors
