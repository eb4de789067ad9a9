"""The editor page in a real browser against the real app: upload, preset, paint, progress, result,
download; refused uploads; keyboard and screen-reader names; zoom and pan.

The app is ``server.create_app`` over a temporary instance folder (SQLite, filesystem broker) with the
embedded Celery worker of ``painterly serve``, served by werkzeug on a free 127.0.0.1 port. The browser is
Debian's Chromium at /usr/bin/chromium (``make test`` installs it when missing), driven by Playwright;
Playwright's own browser downloads are never used. Without that binary or the Python package, every test
here is skipped with a message saying why. A screenshot of the editor with a result is kept at
/tmp/editor.png for people to look at.

The fixtures (``live_server``, ``browser``, ``page``, ``astronaut_png``) are in this folder's conftest.py.
"""

from __future__ import annotations

import re

import pytest
from PIL import Image

from painter.style import PRESETS

SCREENSHOT = "/tmp/editor.png"
PAINT_TIMEOUT_MS = 180_000  # the first painting may include the engine's one-off JIT compilation
SERVER_TIMEOUT_MS = 60_000  # an answer that needs the server (upload, refusal), on a busy 2-core machine
PRESET = "van-gogh"
MAX_SIZE = 128

def _expect():
    from playwright.sync_api import expect

    return expect


def _server_error(page, name, payload, mime):
    """What the server itself answers to an upload, so the test can check the page shows exactly that."""
    response = page.request.post("/api/v1/images", multipart={
        "file": {"name": name, "mimeType": mime, "buffer": payload}})
    body = response.json()
    return response.status, body["error"]["message"]


def test_paint_astronaut_and_download_png(page, astronaut_png, tmp_path):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset")).to_have_count(len(PRESETS))

    page.set_input_files("#file-input", astronaut_png)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#photo-info")).to_contain_text("512 × 512")

    page.get_by_role("radio", name=PRESETS[PRESET].label, exact=True).check()
    expect(page.locator("#preset-description")).to_contain_text(PRESETS[PRESET].description[:30])
    page.fill("#max-size-input", str(MAX_SIZE))
    page.fill("#seed-input", "7")

    seen = []

    def keep_painting_post(response):
        if response.request.method == "POST" and response.url.endswith("/api/v1/paintings"):
            seen.append(response)

    page.on("response", keep_painting_post)
    # Every state the progress panel goes through, as drawn (not sampled by the test's own polling).
    page.evaluate("""() => {
        window.jobStates = [];
        const job = document.getElementById('job');
        const keep = () => window.jobStates.push([job.dataset.status || '',
            Number(document.getElementById('job-progress').value)]);
        new MutationObserver(keep).observe(job, {attributes: true, subtree: true, childList: true,
                                                 characterData: true});
    }""")
    page.get_by_role("button", name="Paint", exact=True).click()

    job = page.locator("#job")
    expect(job).to_be_visible()
    expect(job).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#job-percent")).to_have_text("100 %")
    assert page.locator("#job-progress").evaluate("p => p.value") == 100
    states = page.evaluate("window.jobStates")
    percents = [percent for _, percent in states]
    assert percents == sorted(percents), f"progress went backwards: {states}"
    assert {status for status, _ in states} <= {"queued", "running", "done"}, states
    assert seen and seen[0].status == 202
    sent = seen[0].request.post_data_json
    assert sent["preset"] == PRESET and sent["max_size"] == MAX_SIZE and sent["seed"] == 7
    assert "style" not in sent  # nothing was changed from the preset

    result = page.locator("#result-image")
    expect(result).to_be_visible()
    expect(page.locator("#stage")).to_have_attribute("data-painting", "loaded")
    assert result.evaluate("img => img.complete && img.naturalWidth") == MAX_SIZE
    expect(page.locator(".history-item[data-status=done]")).to_have_count(1)

    # The compare slider works from the keyboard and says what it shows.
    slider = page.get_by_role("slider", name=re.compile("Before and after"))
    slider.focus()
    page.keyboard.press("Home")
    expect(slider).to_have_attribute("aria-valuetext", "0 % photo, 100 % painting")
    page.keyboard.press("End")
    expect(slider).to_have_attribute("aria-valuetext", "100 % photo, 0 % painting")
    for _ in range(50):
        page.keyboard.press("ArrowLeft")
    expect(slider).to_have_attribute("aria-valuetext", "50 % photo, 50 % painting")

    with page.expect_download() as download_info:
        page.click("#download-png")
    download = download_info.value
    assert download.suggested_filename.endswith(".png")
    target = tmp_path / "painting.png"
    download.save_as(target)
    with Image.open(target) as png:
        assert png.format == "PNG"
        png.verify()
    with Image.open(target) as png:
        # 512 x 512 painted with max size 128: the longest side is 128, the shape is kept.
        assert png.size == (MAX_SIZE, MAX_SIZE)
        png.load()

    page.locator(".controls").evaluate("panel => { panel.scrollTop = 0; }")
    page.screenshot(path=SCREENSHOT)


@pytest.mark.parametrize(("name", "payload", "mime"), [
    ("page.jpg", b"<!doctype html><html><body><p>not a photo</p></body></html>\n", "image/jpeg"),
    ("cut.png", None, "image/png"),
], ids=["html-named-jpg", "truncated-png"])
def test_refused_upload_shows_the_servers_message(page, console, astronaut_png, tmp_path, name, payload, mime):
    expect = _expect()
    console.allow_refused("/api/v1/images")
    if payload is None:
        payload = astronaut_png.read_bytes()[:4000]  # a PNG cut off in the middle of its pixels
    path = tmp_path / name
    path.write_bytes(payload)

    page.goto("/")
    expect(page.locator(".preset")).to_have_count(len(PRESETS))
    status, message = _server_error(page, name, payload, mime)
    assert status in (415, 422)

    page.set_input_files("#file-input", path)
    notice = page.locator("#notice")
    expect(notice).to_have_attribute("data-kind", "error", timeout=SERVER_TIMEOUT_MS)
    expect(notice).to_have_attribute("aria-live", "assertive")
    expect(notice).to_be_visible()
    expect(page.locator("#notice-text")).to_contain_text(name)
    expect(page.locator("#notice-text")).to_contain_text(message)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "none")
    expect(page.get_by_role("button", name="Paint", exact=True)).to_be_disabled()

    page.get_by_role("button", name="Dismiss message").click()
    expect(notice).not_to_have_attribute("data-kind", "error")


def test_every_control_has_a_name_and_keyboard_reaches_them(page):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".param")).to_have_count(len(PRESETS["impressionist"].style.to_dict()))

    unnamed = page.evaluate("""() => {
        const named = (el) => (el.labels && el.labels.length && el.labels[0].textContent.trim())
            || el.getAttribute('aria-label')
            || (el.getAttribute('aria-labelledby') || '').split(/\\s+/).filter(Boolean)
                .map((id) => document.getElementById(id)?.textContent.trim()).join('')
            || (el.tagName === 'BUTTON' && el.textContent.trim())
            || (el.tagName === 'A' && el.textContent.trim());
        return [...document.querySelectorAll('input, select, button, a[href], canvas, textarea')]
            .filter((el) => !named(el)).map((el) => el.outerHTML.slice(0, 120));
    }""")
    assert unnamed == []

    # From the top of the page, Tab reaches the file chooser, a preset and the options in that order.
    reached = []
    for _ in range(12):
        page.keyboard.press("Tab")
        reached.append(page.evaluate("document.activeElement.id || document.activeElement.name || ''"))
    assert [r for r in reached if r in ("file-input", "preset", "seed-input")] == [
        "file-input", "preset", "seed-input"]

    # Moving a parameter slider from the keyboard changes the value sent and marks it as changed.
    stroke = page.get_by_role("slider", name="Stroke size", exact=True)
    stroke.focus()
    page.keyboard.press("ArrowRight")
    expect(page.locator("[data-name=stroke_size]")).to_have_class(re.compile("is-changed"))
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")
    page.get_by_role("button", name="Reset Stroke size to the preset's value").click()
    expect(page.locator("#params-summary")).not_to_contain_text("differs")


def _pixel_under_pointer(page):
    text = page.locator("#stage-hint").inner_text()
    match = re.fullmatch(r"x (\d+), y (\d+)", text)
    assert match, f"no pixel position shown, got {text!r}"
    return int(match[1]), int(match[2])


def test_zoom_keeps_the_pixel_under_the_pointer_and_drag_pans(page, astronaut_png):
    expect = _expect()
    page.goto("/")
    page.set_input_files("#file-input", astronaut_png)
    stage = page.locator("#stage")
    expect(stage).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    box = stage.bounding_box()
    x, y = box["x"] + box["width"] / 2 + 40, box["y"] + box["height"] / 2 - 30

    page.mouse.move(x, y)
    before = _pixel_under_pointer(page)
    zoom_before = page.locator("#zoom-level").inner_text()
    page.mouse.wheel(0, -400)
    expect(page.locator("#zoom-level")).not_to_have_text(zoom_before)
    page.mouse.move(x + 1, y)
    page.mouse.move(x, y)
    after = _pixel_under_pointer(page)
    assert abs(after[0] - before[0]) <= 1 and abs(after[1] - before[1]) <= 1

    # Dragging moves the image with the pointer: the same pixel stays under it.
    page.mouse.down()
    page.mouse.move(x + 100, y, steps=5)
    page.mouse.up()
    page.mouse.move(x + 101, y)
    page.mouse.move(x + 100, y)
    dragged = _pixel_under_pointer(page)
    assert abs(dragged[0] - after[0]) <= 1 and abs(dragged[1] - after[1]) <= 1

    # The keyboard does the same: + zooms, 0 fits again.
    stage.focus()
    page.keyboard.press("0")
    expect(page.locator("#zoom-level")).to_have_text(zoom_before)
    page.keyboard.press("+")
    expect(page.locator("#zoom-level")).not_to_have_text(zoom_before)
    page.get_by_role("button", name="Fit the picture to the view").click()
    expect(page.locator("#zoom-level")).to_have_text(zoom_before)


def test_a_style_the_server_refuses_points_at_its_parameter(page, console, astronaut_png):
    expect = _expect()
    console.allow_refused("/api/v1/paintings")
    page.goto("/")
    page.set_input_files("#file-input", astronaut_png)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)

    # Each value is in its own range, but together they break min_length <= max_length.
    page.get_by_label("Maximum length, exact value").fill("2")
    page.keyboard.press("Tab")
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")
    page.get_by_role("button", name="Paint", exact=True).click()

    expect(page.locator("#notice")).to_have_attribute("data-kind", "error", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#notice-text")).to_contain_text("could not be started")
    expect(page.locator("#notice-text")).to_contain_text("min_length")
    expect(page.locator("[data-name=min_length] .param-message")).to_contain_text("max_length")
    expect(page.get_by_role("slider", name="Minimum length", exact=True)).to_be_focused()
    expect(page.locator("#job")).to_be_hidden()
    expect(page.get_by_role("button", name="Paint", exact=True)).to_be_enabled()
