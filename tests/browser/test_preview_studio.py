"""The instant preview, the preset thumbnails of the user's photo, the blend slider and the advanced
parameters, in a real browser against the real app (fixtures in this folder's conftest.py).

The photo is grace_hopper at an odd, non-square size.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

SERVER_TIMEOUT_MS = 90_000
PAINT_TIMEOUT_MS = 180_000
GRACE = Path(__file__).resolve().parents[1] / "data" / "grace_hopper.jpg"
PHOTO_SHAPE = (151, 129)  # (H, W)


def _expect():
    from playwright.sync_api import expect

    return expect


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    path = tmp_path_factory.mktemp("photos") / "grace.png"
    height, width = PHOTO_SHAPE
    Image.open(GRACE).convert("RGB").resize((width, height), Image.LANCZOS).save(path)
    return path


def _open_photo(page, photo):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)


def _shown(page):
    stage = page.locator("#stage")
    return {"status": stage.get_attribute("data-preview"), "seq": stage.get_attribute("data-preview-seq"),
            "for": json.loads(stage.get_attribute("data-preview-for") or "null"),
            "ms": stage.get_attribute("data-preview-ms")}


def _set_stroke_size(page, value):
    page.get_by_label("Stroke size, exact value").fill(str(value))


def test_a_parameter_change_shows_a_preview_that_paint_replaces(page, photo):
    expect = _expect()
    _open_photo(page, photo)
    stage = page.locator("#stage")
    # The photo itself gets a preview of the chosen style at once.
    expect(stage).to_have_attribute("data-preview", "shown", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#preview-badge")).to_be_visible()
    expect(page.locator("#preview-badge")).to_contain_text("Preview")
    assert stage.get_attribute("data-painting") == "loaded"
    before = _shown(page)

    with page.expect_request(lambda r: r.url.endswith("/api/v1/previews")) as sent:
        _set_stroke_size(page, 40)
    body = sent.value.post_data_json
    assert body["params"] == {"stroke_size": 40} and body["image_id"] and body["session"]
    assert body["size"] <= 512
    expect(stage).to_have_attribute("data-preview-for", json.dumps({"stroke_size": 40}).replace(" ", ""),
                                    timeout=SERVER_TIMEOUT_MS)
    after = _shown(page)
    assert int(after["seq"]) > int(before["seq"]) and after["status"] == "shown"
    print(f"change -> preview shown: {after['ms']} ms")

    # Paint: the full painting replaces the preview.
    page.fill("#max-size-input", "64")
    page.get_by_role("button", name="Paint", exact=True).click()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(stage).to_have_attribute("data-preview", "full", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#preview-badge")).to_be_hidden()


# Answers to previews painted with this stroke size arrive late (after the next preview's answer).
SLOW_STROKE_SIZE = 30
DELAY_MS = 2500

DELAY_SCRIPT = """
(() => {
  const original = window.fetch.bind(window);
  window.__previewBodies = [];
  window.fetch = async (url, options = {}) => {
    const response = await original(url, options);
    if (String(url).endsWith('/api/v1/previews')) {
      const body = JSON.parse(options.body);
      window.__previewBodies.push(body);
      if (body.params && body.params.stroke_size === %d) {
        // The answer was on its way: it comes late, whether or not the page gave up on it.
        await new Promise((resolve) => setTimeout(resolve, %d));
      }
    }
    return response;
  };
})();
""" % (SLOW_STROKE_SIZE, DELAY_MS)


def test_a_stale_preview_is_never_shown_over_a_newer_one(page, photo):
    expect = _expect()
    page.add_init_script(DELAY_SCRIPT)
    _open_photo(page, photo)
    stage = page.locator("#stage")
    expect(stage).to_have_attribute("data-preview", "shown", timeout=SERVER_TIMEOUT_MS)

    _set_stroke_size(page, SLOW_STROKE_SIZE)
    page.wait_for_function("size => window.__previewBodies.some((b) => b.params?.stroke_size === size)",
                           arg=SLOW_STROKE_SIZE, timeout=SERVER_TIMEOUT_MS)
    _set_stroke_size(page, 6)
    expect(stage).to_have_attribute("data-preview-for", '{"stroke_size":6}', timeout=SERVER_TIMEOUT_MS)
    # The slow answer to the older settings comes in after that, and is not shown.
    page.wait_for_timeout(DELAY_MS + 500)
    assert _shown(page)["for"] == {"stroke_size": 6}
    assert stage.get_attribute("data-preview") == "shown"


def _image_pixels(page, selector):
    """The RGB pixels of a loaded <img> as the page decodes it."""
    data = page.locator(selector).evaluate("""img => {
      const c = document.createElement('canvas');
      c.width = img.naturalWidth; c.height = img.naturalHeight;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      return {w: c.width, h: c.height, d: Array.from(ctx.getImageData(0, 0, c.width, c.height).data)};
    }""")
    return np.array(data["d"], dtype=np.float64).reshape(data["h"], data["w"], 4)[..., :3] / 255


def test_preset_thumbnails_are_painted_from_the_uploaded_photo(page, photo):
    expect = _expect()
    page.goto("/")
    card = page.locator(".preset").first
    expect(card).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    name = card.get_attribute("data-preset")
    sample = page.request.get(f"/api/v1/presets/{name}/thumbnail.png")
    assert sample.ok
    page.set_input_files("#file-input", photo)
    gallery = page.locator("#preset-gallery")
    first = page.locator(f".preset[data-preset='{name}'] img.preset-thumb[data-source=photo]")
    expect(first).to_have_count(1, timeout=SERVER_TIMEOUT_MS)        # progressively: the first one
    expect(gallery).to_have_attribute("data-thumbnails", "photo", timeout=4 * SERVER_TIMEOUT_MS)
    expect(page.locator("img.preset-thumb[data-source=photo]")).to_have_count(page.locator(".preset").count())
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=first.element_handle())

    mine = _image_pixels(page, f".preset[data-preset='{name}'] img.preset-thumb")
    height, width = PHOTO_SHAPE
    assert mine.shape[0] == 128 and abs(mine.shape[1] - round(128 * width / height)) <= 1
    # Its tones follow the photo's, unlike the sample's (the astronaut, square).
    photo_small = np.asarray(Image.open(photo).convert("RGB").resize(mine.shape[1::-1], Image.LANCZOS),
                             np.float64) / 255
    astronaut = Image.open(__import__("io").BytesIO(sample.body())).convert("RGB")
    theirs = np.asarray(astronaut.resize(mine.shape[1::-1], Image.LANCZOS), np.float64) / 255

    def corr(a, b):
        return np.corrcoef(a.mean(axis=2).ravel(), b.mean(axis=2).ravel())[0, 1]

    assert astronaut.size[0] == astronaut.size[1]
    assert corr(mine, photo_small) > 0.5
    assert corr(mine, photo_small) > corr(theirs, photo_small) + 0.3


def _canvas_pixel(page, fx, fy):
    return page.locator("#stage").evaluate("""(c, [fx, fy]) => {
      const ctx = c.getContext('2d');
      return Array.from(ctx.getImageData(Math.round(c.width * fx), Math.round(c.height * fy), 1, 1).data);
    }""", [fx, fy])


def test_the_blend_slider_shows_the_photo_through_the_result(page, photo):
    expect = _expect()
    _open_photo(page, photo)
    page.fill("#max-size-input", "48")
    page.get_by_role("button", name="Paint", exact=True).click()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#stage")).to_have_attribute("data-preview", "full", timeout=SERVER_TIMEOUT_MS)
    page.locator("#compare-slider").evaluate(
        "r => { r.value = '0'; r.dispatchEvent(new Event('input', {bubbles: true})); }")   # painting only
    slider = page.get_by_role("slider", name="Blend with the photo")
    expect(slider).to_have_value("0")

    def sample():
        page.wait_for_timeout(100)  # one animation frame
        return np.array([_canvas_pixel(page, 0.5 + dx, 0.5 + dy) for dx in (-0.05, 0, 0.05)
                         for dy in (-0.1, 0, 0.1)], float)[:, :3]

    painting = sample()
    sent = []
    page.on("request", lambda r: sent.append(r.url))
    slider.fill("100")
    photo_only = sample()
    expect(page.locator("#blend-value")).to_have_text("100 % photo")
    assert np.abs(photo_only - painting).max() > 20
    slider.fill("50")
    half = sample()
    assert np.abs(half - (painting + photo_only) / 2).max() < 8
    assert not [url for url in sent if "/api/" in url], sent     # blended in the page, no round trip


def test_advanced_parameters_are_folded_and_notation_is_a_hint(page):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".param").first).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    params = {p["name"]: p for p in page.request.get("/api/v1/painters/layered").json()["parameters"]}
    basic = [n for n, p in params.items() if p["level"] == "basic"]
    advanced = [n for n, p in params.items() if p["level"] == "advanced"]
    assert basic and advanced
    strokes = page.locator(".param-group[data-group=strokes]")
    expect(strokes.locator("[data-name=stroke_size]")).to_be_visible()
    notation = params["stroke_size"]["notation"]
    expect(strokes.locator("[data-name=stroke_size] .notation")).to_have_text(f"({notation})")
    expect(strokes.locator("[data-name=stroke_size] .unit")).to_have_text("px")
    expect(strokes.locator("[data-name=curvature_filter]")).to_be_hidden()
    strokes.locator(".param-advanced > summary").click()
    expect(strokes.locator("[data-name=curvature_filter]")).to_be_visible()
    label = params["curvature_filter"]["label"]
    expect(strokes.locator("[data-name=curvature_filter] label")).to_have_text(label)
