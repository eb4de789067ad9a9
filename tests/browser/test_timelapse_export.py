"""Issue 16 items 5, 8, 9 in a real browser: the upload shows its progress in percent; the painting's
time-lapse plays on the stage canvas (it changes over time, and scrubbing shows the start and the end) and
downloads as WebP and MP4; exports at 2x carry their names and twice the pixels.

Fixtures (``live_server``, ``browser``, ``page``) are in this folder's conftest.py.
"""

from __future__ import annotations

import io
import pathlib

import numpy as np
from PIL import Image

from painter.style import PRESETS

PAINT_TIMEOUT_MS = 180_000
SERVER_TIMEOUT_MS = 90_000
PRESET = "impressionist"
GRACE_HOPPER = pathlib.Path(__file__).parents[1] / "data" / "grace_hopper.jpg"


def _expect():
    from playwright.sync_api import expect

    return expect


def _big_jpeg(tmp_path):
    """grace_hopper enlarged to 2400 x 2048 (about 1 MB): an upload long enough to report progress."""
    base = Image.open(GRACE_HOPPER).convert("RGB").resize((2400, 2048), Image.BICUBIC)
    grain = np.random.default_rng(1).normal(0, 4, (2048, 2400, 3))
    pixels = np.clip(np.asarray(base, np.float32) + grain, 0, 255).astype(np.uint8)
    path = tmp_path / "grace-big.jpg"
    Image.fromarray(pixels).save(path, quality=80)
    return path


def _stage_pixels(page, url):
    import base64

    with Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))) as im:
        pixels = np.asarray(im.convert("RGB"), np.float32)
    return float(pixels.mean())


def _stage_png(page):
    return page.locator("#stage").evaluate("c => c.toDataURL('image/png')")


def test_upload_progress_time_lapse_and_named_exports(page, tmp_path):
    expect = _expect()
    page.goto("/")
    page.evaluate("""() => {
        window.noticeTexts = [];
        const text = document.getElementById('notice-text');
        new MutationObserver(() => window.noticeTexts.push(text.textContent))
            .observe(text, {childList: true, characterData: true, subtree: true});
    }""")
    page.set_input_files("#file-input", _big_jpeg(tmp_path))
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#photo-info")).to_contain_text("2400 × 2048")
    texts = page.evaluate("window.noticeTexts")
    percents = [t for t in texts if " %" in t and "Upload" in t]
    assert percents, texts
    assert any("100 %" in t for t in percents), percents

    page.get_by_role("radio", name=PRESETS[PRESET].label, exact=True).check()
    page.fill("#max-size-input", "97")
    page.fill("#seed-input", "7")
    page.get_by_role("button", name="Paint", exact=True).click()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#stage")).to_have_attribute("data-painting", "loaded")
    stem = f"painterly-{PRESET}-7"
    expect(page.locator("#download-png")).to_have_attribute("download", f"{stem}.png")

    # The 1x PNG link and the server agree on the name.
    with page.expect_download() as info:
        page.click("#download-png")
    assert info.value.suggested_filename == f"{stem}.png"
    painted = Image.open(info.value.path())
    width, height = painted.size
    assert max(width, height) == 97 and width != height

    # A 2x JPEG export: re-rendered on the server (202 while it builds), saved under its name.
    page.select_option("#export-format", "jpeg")
    page.select_option("#export-scale", "2")
    expect(page.locator("#export-status")).to_contain_text(f"{2 * width} × {2 * height} px")
    with page.expect_download(timeout=SERVER_TIMEOUT_MS) as info:
        page.click("#export-download")
    assert info.value.suggested_filename == f"{stem}-2x.jpg"
    with Image.open(info.value.path()) as big:
        assert big.format == "JPEG" and big.size == (2 * width, 2 * height)

    # The time-lapse plays on the stage: the canvas changes while it plays.
    finished = _stage_png(page)
    page.click("#timelapse-open")
    expect(page.locator("#timelapse-player")).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#timelapse-status")).to_contain_text("Frame")
    page.select_option("#timelapse-speed", "0.5")
    seen = set()
    for _ in range(12):
        seen.add(_stage_png(page))
        page.wait_for_timeout(150)
    assert len(seen) >= 3, "the stage did not change while the time-lapse played"
    page.click("#timelapse-play")                   # pause
    expect(page.locator("#timelapse-play")).to_have_attribute("aria-pressed", "false")
    scrub = page.locator("#timelapse-scrub")
    last = int(scrub.get_attribute("max"))
    assert last >= 2
    scrub.fill("0")
    expect(page.locator("#timelapse-status")).to_contain_text(f"Frame 1 of {last + 1}")
    page.wait_for_timeout(300)
    start = _stage_png(page)
    scrub.fill(str(last))
    expect(page.locator("#timelapse-status")).to_contain_text(f"Frame {last + 1} of {last + 1}")
    page.wait_for_timeout(300)
    end = _stage_png(page)
    assert start != end and start != finished

    # Its downloads carry their names.
    with page.expect_download() as info:
        page.click("#timelapse-webp")
    assert info.value.suggested_filename == f"{stem}-timelapse.webp"
    with Image.open(info.value.path()) as anim:
        assert anim.n_frames == last + 1 and anim.size == (width, height)
    with page.expect_download(timeout=SERVER_TIMEOUT_MS) as info:
        page.click("#timelapse-mp4")
    assert info.value.suggested_filename == f"{stem}-timelapse.mp4"
    assert pathlib.Path(info.value.path()).read_bytes()[4:8] == b"ftyp"

    # Back to the painting.
    page.click("#timelapse-close")
    expect(page.locator("#timelapse-player")).to_be_hidden()
    expect(page.locator("#timelapse-open")).to_be_visible()
    page.wait_for_timeout(300)
    # The stage shows the painting again, not the first frame (the card's height, and so the stage's
    # size, changed meanwhile: compare brightness, not bytes).
    now = _stage_pixels(page, _stage_png(page))
    assert abs(now - _stage_pixels(page, finished)) < abs(now - _stage_pixels(page, start))
