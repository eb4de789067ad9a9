"""The Evolve view in a real browser against the real app (issue 6): start an evolution on a photo, see 9
candidates, rate one by clicking its bar, see generation 2 with 9 new candidates, undo, rate from the
keyboard, and "Use this one" paints it at full size into the result card; "Use these settings" then puts
that candidate's painter and exact parameters into the style panel. The space picker lists the painters of
the registry and their presets.

Browser, page and helpers are those of ``test_editor`` (Debian's Chromium at /usr/bin/chromium, never a
Playwright download); the app here is the same real ``create_app`` + embedded Celery worker + werkzeug
server. A screenshot of the view is kept at /tmp/evolve.png.
"""

from __future__ import annotations

import pytest
from PIL import Image
from skimage import data
from test_editor import SERVER_TIMEOUT_MS, _expect

SCREENSHOT = "/tmp/evolve.png"
PHOTO_SIZE = 160
RENDER_TIMEOUT_MS = 120_000


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    path = tmp_path_factory.mktemp("photos") / "coffee.png"
    Image.fromarray(data.coffee()).resize((PHOTO_SIZE, PHOTO_SIZE * 400 // 600)).save(path)
    return path


def _candidate_ids(page):
    return page.locator(".evolve-cell").evaluate_all("cells => cells.map((c) => c.dataset.candidateId)")


def _expect_all_done(expect, page):
    expect(page.locator(".evolve-cell[data-status=done]")).to_have_count(9, timeout=RENDER_TIMEOUT_MS)
    # A cell reads done when its image URL is set; the image itself loads a moment later (longer on a
    # loaded machine), so wait for all nine to have decoded pixels rather than read them once.
    page.wait_for_function(
        "() => [...document.querySelectorAll('.evolve-image')].filter((i) => i.complete"
        " && i.naturalWidth > 0).length === 9", timeout=SERVER_TIMEOUT_MS)


def test_evolve_rate_and_paint_the_chosen_one(page, photo):  # noqa: F811  (fixture)
    expect = _expect()
    page.goto("/")
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)

    toggle = page.locator("#evolve-toggle")
    toggle.click()
    expect(toggle).to_have_attribute("aria-pressed", "true")
    expect(page.locator("#evolve")).to_be_visible()
    expect(page.locator("#stage")).to_be_hidden()

    # Every painter of the registry is a space, and so is every preset of it.
    painters = page.request.get("/api/v1/painters").json()["painters"]
    spaces = page.locator("#evolve-space option").evaluate_all("os => os.map((o) => o.textContent)")
    assert len(spaces) == len(painters) + sum(len(p["presets"]) for p in painters)
    for painter in painters:
        assert sum(s.startswith(painter["label"]) for s in spaces) == 1 + len(painter["presets"])
    assert page.locator("#evolve-space").input_value() == "segmentation"

    page.fill("#evolve-seed", "42")
    ratings = []
    page.on("request", lambda r: ratings.append(r.post_data_json)
            if r.method == "POST" and r.url.endswith("/ratings") else None)
    with page.expect_response(lambda r: r.url.endswith("/api/v1/evolutions")
                              and r.request.method == "POST") as started:
        page.get_by_role("button", name="Start", exact=True).click()
    assert started.value.request.post_data_json["painter"] == "segmentation"
    evolution_url = f"/api/v1/evolutions/{started.value.json()['id']}"
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "0", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator(".evolve-cell")).to_have_count(9)
    _expect_all_done(expect, page)
    first = _candidate_ids(page)
    assert len(set(first)) == 9

    # A click at 90 % of the bar's width rates the candidate 0.8 (green side).
    bar = page.get_by_role("slider", name="Rate candidate 5", exact=True)
    bar.scroll_into_view_if_needed()          # the candidates are large: the grid may scroll
    box = bar.bounding_box()
    page.mouse.click(box["x"] + 0.9 * box["width"], box["y"] + box["height"] / 2)
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "1", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#evolve-generation")).to_have_text("1")
    assert ratings[0]["candidate_id"] == first[4]
    assert abs(ratings[0]["score"] - 0.8) < 0.03
    _expect_all_done(expect, page)
    second = _candidate_ids(page)
    assert len(set(second)) == 9 and not set(second) & set(first)

    # Undo brings generation 0 back; the keyboard rates too (End = +1, two steps left, Enter).
    page.get_by_role("button", name="Undo last rating").click()
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "0", timeout=SERVER_TIMEOUT_MS)
    assert _candidate_ids(page) == first
    key_bar = page.get_by_role("slider", name="Rate candidate 2", exact=True)
    key_bar.focus()
    page.keyboard.press("End")
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    expect(key_bar).to_have_attribute("aria-valuenow", "0.8")
    page.keyboard.press("Enter")
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "1", timeout=SERVER_TIMEOUT_MS)
    assert ratings[-1] == {"candidate_id": first[1], "score": 0.8}
    _expect_all_done(expect, page)
    expect(page.locator("#evolve-ratings")).to_have_text("1")
    plotted = page.locator("#evolve-plot").evaluate(
        "c => c.getContext('2d').getImageData(0, 0, c.width, c.height).data.some((v) => v > 0)")
    assert plotted
    page.screenshot(path=SCREENSHOT)

    # "Use this one" paints it at full size (the photo's own size) and shows it as the result.
    chosen_id = _candidate_ids(page)[2]
    chosen = next(c for c in page.request.get(evolution_url).json()["candidates"] if c["id"] == chosen_id)
    page.locator(".evolve-cell").nth(2).get_by_role("button", name="Use this one").click()
    job = page.locator("#job")
    expect(job).to_have_attribute("data-status", "done", timeout=RENDER_TIMEOUT_MS)
    expect(page.locator("#evolve")).to_be_hidden()
    result = page.locator("#result-image")
    expect(result).to_be_visible()
    assert result.evaluate("img => img.complete && img.naturalWidth") == PHOTO_SIZE
    expect(page.locator("#stage")).to_have_attribute("data-painting", "loaded")

    # "Use these settings": the candidate's painter and its exact parameters are in the style panel.
    page.get_by_role("button", name="Use these settings").click()
    expect(page.get_by_label("Painter", exact=True)).to_have_value(chosen["painter"])
    painter = next(p for p in painters if p["name"] == chosen["painter"])
    expect(page.locator(".param")).to_have_count(len(painter["parameters"]))
    for param in painter["parameters"]:
        shown = page.get_by_label(f"{param['label']}, exact value").input_value()
        assert float(shown) == pytest.approx(chosen["params"][param["name"]], abs=1e-6), param["name"]
