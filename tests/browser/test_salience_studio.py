"""The Salience panel in a real browser against the real app (issue 11): the salience map and the
feature classes as overlays on the canvas, a brush marking "not salient" and "edge" examples that trains a
named model (which then appears in the model select and is what the next painting names), and a tiny
genetic search of the salience painter whose fitness curves are plotted while it runs and whose painting
lands in the result card.

Browser, page and helpers are those of ``test_editor`` (Debian's Chromium at /usr/bin/chromium). A
screenshot is kept at /tmp/salience.png.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image
from test_editor import SERVER_TIMEOUT_MS, _expect

SCREENSHOT = "/tmp/salience.png"
SEARCH_TIMEOUT_MS = 180_000


@pytest.fixture(scope="module")
def squares(tmp_path_factory):
    """Two flat squares on a flat ground, 120 x 96 px."""
    img = np.full((96, 120, 3), 40, np.uint8)
    img[20:70, 20:60] = (220, 200, 60)
    img[40:85, 70:110] = (60, 120, 230)
    path = tmp_path_factory.mktemp("photos") / "squares.png"
    Image.fromarray(img).save(path)
    return path


def _image_to_screen(page, x, y):
    """Page coordinates of photo pixel (x, y) at the viewer's current view."""
    box = page.locator("#stage").bounding_box()
    view = page.evaluate("""() => {
        const c = document.getElementById('stage');
        return {w: c.clientWidth, h: c.clientHeight};
    }""")
    # The photo (120 x 96) is fitted (never enlarged, 16 px margins) and centred in the stage.
    scale = min(1, (view["w"] - 32) / 120, (view["h"] - 32) / 96)
    ox = (view["w"] - 120 * scale) / 2
    oy = (view["h"] - 96 * scale) / 2
    return box["x"] + ox + x * scale, box["y"] + oy + y * scale


def _drag(page, points):
    page.mouse.move(*_image_to_screen(page, *points[0]))
    page.mouse.down()
    for p in points[1:]:
        page.mouse.move(*_image_to_screen(page, *p), steps=6)
    page.mouse.up()


def _overlay_has_colour(page):
    return page.evaluate("""() => {
        const c = document.getElementById('stage-overlay');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n += 1;
        return n;
    }""")


def test_overlay_brush_training_and_search(page, squares):
    expect = _expect()
    page.goto("/")
    page.set_input_files("#file-input", squares)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    page.get_by_label("Painter", exact=True).select_option("salience")
    expect(page.locator("#salience-search-box")).to_be_visible()

    # Overlays: the salience map, then the classes with their legend.
    assert _overlay_has_colour(page) == 0
    page.select_option("#salience-overlay", "map")
    expect(page.locator("#salience")).to_have_attribute("data-overlay", "map", timeout=SERVER_TIMEOUT_MS)
    page.wait_for_function("() => document.getElementById('salience-legend').textContent.includes('salient')")
    page.wait_for_timeout(200)
    assert _overlay_has_colour(page) > 0
    page.select_option("#salience-overlay", "classes")
    expect(page.locator("#salience")).to_have_attribute("data-overlay", "classes",
                                                        timeout=SERVER_TIMEOUT_MS)
    expect(page.locator(".salience-class[data-name=edge]")).to_have_count(1)
    page.select_option("#salience-overlay", "off")

    # The brush: "not salient" over the flat ground and the square's inside, "edge" along its outline.
    page.fill("#salience-classes", "edge")
    page.select_option("#salience-brush", "1")
    page.fill("#salience-brush-size", "6")
    page.click("#salience-brush-toggle")
    expect(page.locator("#salience-brush-toggle")).to_have_attribute("aria-pressed", "true")
    _drag(page, [(5, 5), (110, 8), (112, 90)])
    _drag(page, [(30, 35), (50, 55)])
    page.select_option("#salience-brush", "2")
    page.fill("#salience-brush-size", "3")
    _drag(page, [(20, 20), (60, 20), (60, 70), (20, 70), (20, 21)])
    marked = json.loads(page.locator("#salience").get_attribute("data-marked"))
    assert marked.get("1", 0) > 100 and marked.get("2", 0) > 50, marked
    assert _overlay_has_colour(page) > 0          # the marks show over the photo
    page.click("#salience-brush-toggle")
    page.fill("#salience-name", "brushed")
    with page.expect_response(lambda r: r.url.endswith("/api/v1/salience/models")
                              and r.request.method == "POST") as trained:
        page.click("#salience-train")
    assert trained.value.status == 201, trained.value.text()
    body = trained.value.request.post_data_json
    assert body["classes"] == ["edge"] and body["examples"][0]["mask"].startswith("data:image/png")
    counts = trained.value.json()["examples"][0]["counts"]
    assert int(counts["1"]) > 0 and int(counts["2"]) > 0
    expect(page.locator("#salience-model")).to_have_value("brushed", timeout=SERVER_TIMEOUT_MS)
    assert "brushed" in page.locator("#salience-model option").all_inner_texts()

    # A tiny search with the trained model: its curves grow per generation, the painting lands.
    page.fill("#max-size-input", "64")
    page.fill("#salience-generations", "2")
    page.fill("#salience-population", "4")
    with page.expect_response(lambda r: r.url.endswith("/api/v1/salience/paintings")
                              and r.request.method == "POST") as started:
        page.click("#salience-search")
    assert started.value.status == 202, started.value.text()
    request = started.value.request.post_data_json
    assert request["salience_model"] == "brushed"
    assert (request["generations"], request["population"]) == (2, 4)
    assert "painter" not in request
    expect(page.locator("#salience")).to_have_attribute("data-search-status", "done",
                                                        timeout=SEARCH_TIMEOUT_MS)
    expect(page.locator("#salience")).to_have_attribute("data-generations", "3")
    expect(page.locator("#salience-status")).to_contain_text("Generation 2 of 2")
    plotted = page.evaluate("""() => {
        const c = document.getElementById('salience-plot');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let green = 0, blue = 0;
        for (let i = 0; i < d.length; i += 4) {
            if (d[i + 1] > 120 && d[i] < 60 && d[i + 2] < 120) green += 1;
            if (d[i + 2] > 200 && d[i] < 100) blue += 1;
        }
        return {green, blue};
    }""")
    assert plotted["green"] > 20 and plotted["blue"] > 0      # best over mean, both drawn
    expect(page.locator("#result-body")).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#salience-best")).to_be_visible()
    page.screenshot(path=SCREENSHOT, full_page=True)

    # The trained model can be deleted; the built-in one cannot.
    page.click("#salience-delete")
    expect(page.locator("#salience-model")).to_have_value("default", timeout=SERVER_TIMEOUT_MS)
    assert page.locator("#salience-model option").all_inner_texts() == ["default (built in)"]
    expect(page.locator("#salience-delete")).to_be_disabled()


def test_probability_overlay_of_a_class(page, squares):
    expect = _expect()
    page.goto("/")
    page.set_input_files("#file-input", squares)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    options = page.locator("#salience-overlay option")
    expect(options.filter(has_text="Probability: edge")).to_have_count(1, timeout=SERVER_TIMEOUT_MS)
    assert options.all_inner_texts()[:3] == ["Off", "Salience", "Classes"]
    with page.expect_response(lambda r: "/salience/probability/edge.png" in r.url) as got:
        page.select_option("#salience-overlay", "probability:edge")
    assert got.value.status == 200
    expect(page.locator("#salience")).to_have_attribute("data-overlay", "probability:edge",
                                                        timeout=SERVER_TIMEOUT_MS)
    page.wait_for_function(
        "() => document.getElementById('salience-legend').textContent.includes('probability')")
    page.wait_for_timeout(200)
    assert _overlay_has_colour(page) > 0
    page.select_option("#salience-overlay", "off")
    page.wait_for_timeout(200)
    assert _overlay_has_colour(page) == 0
