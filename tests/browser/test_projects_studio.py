"""Projects in a real browser against the real app (issue 16): a photo becomes a project with its own URL;
a reload brings back the photo, the regions with their styles, the design elements, the options and the
painting; undo / redo of a parameter change (keys and buttons), saved too; the start page lists the project.

The fixtures are in this folder's conftest.py. A screenshot for people: /tmp/projects.png (the start page).
"""

from __future__ import annotations

import re
import time

import pytest
from PIL import Image
from skimage import data

SERVER_TIMEOUT_MS = 60_000
PAINT_TIMEOUT_MS = 180_000
WIDTH, HEIGHT = 131, 97            # odd, not square; shown at 1:1 in the fitted view
POLYGON = [(10, 10), (70, 10), (70, 80), (10, 80)]
PROJECT_URL = re.compile(r"/p/[0-9a-f]{32}$")
SCREENSHOT = "/tmp/projects.png"


def _expect():
    from playwright.sync_api import expect

    return expect


@pytest.fixture(scope="module")
def small_photo(tmp_path_factory):
    path = tmp_path_factory.mktemp("photos") / "harbour.png"
    Image.fromarray(data.chelsea()).resize((WIDTH, HEIGHT), Image.LANCZOS).save(path)
    return path


def _screen(page, x, y):
    """Page coordinates of image pixel (x, y) in the fitted view (geometry.fitView, margin 16)."""
    box = page.locator("#stage").bounding_box()
    scale = min(1.0, (box["width"] - 32) / WIDTH, (box["height"] - 32) / HEIGHT)
    return (box["x"] + (box["width"] - WIDTH * scale) / 2 + x * scale,
            box["y"] + (box["height"] - HEIGHT * scale) / 2 + y * scale)


def _new_project(page, photo):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible()
    expect(page.locator("#projects")).to_be_visible()
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    page.wait_for_url(PROJECT_URL, timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#project-bar")).to_be_visible()
    expect(page.locator("#project-name")).to_have_value("harbour")
    expect(page.locator("#projects")).to_be_hidden()
    _settled(page)
    return page.url.rsplit("/", 1)[1]


def _settled(page):
    """Wait until the canvas keeps its place and size (the start page's list just went away, and the
    viewer fits the photo to the new size a frame later), so clicks land on the pixels meant."""
    deadline = time.monotonic() + SERVER_TIMEOUT_MS / 1000
    last = None
    while True:
        box = page.locator("#stage").bounding_box()
        if box == last:
            return
        assert time.monotonic() < deadline, "the canvas never settled"
        last = box
        page.wait_for_timeout(250)


def _saved(page, project_id, predicate, what):
    """Poll the saved project until `predicate(document)` holds (the studio saves debounced)."""
    deadline = time.monotonic() + SERVER_TIMEOUT_MS / 1000
    while True:
        body = page.request.get(f"/api/v1/projects/{project_id}").json()
        if predicate(body["document"]):
            return body
        assert time.monotonic() < deadline, f"the project was never saved with {what}: {body['document']}"
        time.sleep(0.2)


def test_reload_restores_regions_elements_options_and_painting(page, small_photo):
    expect = _expect()
    project_id = _new_project(page, small_photo)
    page.fill("#seed-input", "7")
    page.fill("#max-size-input", "64")

    # A polygon region with a style of its own.
    page.get_by_role("button", name="Polygon", exact=True).click()
    for x, y in [*POLYGON, POLYGON[0]]:
        page.mouse.click(*_screen(page, x, y))
    stage = page.locator("#stage")
    expect(stage).to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    page.get_by_role("button", name="Select", exact=True).click()
    page.mouse.click(*_screen(page, 40, 45))
    expect(page.locator(".region-button[aria-pressed=true]")).to_contain_text("Region 1")
    page.locator(".preset[data-preset=pointillist]").click()
    expect(page.locator(".region-button[aria-pressed=true]")).to_contain_text("pointillist")

    # A design element.
    page.locator(".palette-button[data-kind=center]").click()
    page.mouse.click(*_screen(page, 100, 50))
    expect(stage).to_have_attribute("data-field-elements", "1")

    saved = _saved(page, project_id, lambda d: d.get("elements") and d.get("regions")
                   and d["regions"].get("styles") and d["options"].get("seed") == 7, "regions and elements")
    doc = saved["document"]
    assert doc["regions"]["styles"]["1"]["preset"] == "pointillist"
    assert doc["elements"][0]["kind"] == "center"
    assert doc["elements"][0]["x"] == pytest.approx(100, abs=1.5)
    assert doc["options"]["max_size"] == 64

    # Paint, and reload while it runs: the painting comes back with the project.
    with page.expect_response(lambda r: r.request.method == "POST" and r.url.endswith("/api/v1/paintings")) as info:
        page.get_by_role("button", name="Paint", exact=True).click()
    painting = info.value.json()
    sent = info.value.request.post_data_json
    assert sent["regions"]["styles"] and sent["elements"][0]["kind"] == "center"
    _saved(page, project_id, lambda d: any(p.get("id") == painting["id"] for p in d.get("paintings", [])),
           "the painting")
    page.reload()
    expect(page.locator("#project-bar")).to_have_attribute("data-restored", "true", timeout=SERVER_TIMEOUT_MS)
    expect(stage).to_have_attribute("data-photo", "loaded")
    expect(stage).to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    expect(stage).to_have_attribute("data-field-elements", "1")
    expect(page.locator("#seed-input")).to_have_value("7")
    expect(page.locator("#max-size-input")).to_have_value("64")
    expect(page.locator(".region-item").filter(has_text="Region 1")).to_contain_text("pointillist")
    expect(page.locator("#result-image")).to_be_visible(timeout=PAINT_TIMEOUT_MS)
    assert painting["id"] in (page.locator("#download-png").get_attribute("href") or "")
    # The restored project paints what it painted before the reload.
    with page.expect_response(lambda r: r.request.method == "POST" and r.url.endswith("/api/v1/paintings")) as again:
        page.get_by_role("button", name="Paint", exact=True).click()
    resent = again.value.request.post_data_json
    for key in ("painter", "preset", "seed", "max_size", "elements"):
        assert resent.get(key) == sent.get(key), key
    assert resent["regions"]["styles"] == sent["regions"]["styles"]
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)


def test_undo_redo_a_parameter_change(page, small_photo):
    expect = _expect()
    project_id = _new_project(page, small_photo)
    opacity = page.get_by_label("Opacity, exact value")
    start = opacity.input_value()
    undo, redo = page.locator("#undo-button"), page.locator("#redo-button")
    expect(undo).to_be_disabled()
    opacity.fill("0.35")
    page.keyboard.press("Tab")
    expect(undo).to_be_enabled()
    _saved(page, project_id, lambda d: d["params"].get("opacity") == 0.35, "opacity 0.35")

    page.locator("#stage").focus()              # Ctrl+Z in a text box is the box's own undo
    page.keyboard.press("Control+z")
    expect(opacity).to_have_value(start)
    expect(redo).to_be_enabled()
    _saved(page, project_id, lambda d: "opacity" not in d["params"], "the opacity undone")
    page.keyboard.press("Control+Shift+z")
    expect(opacity).to_have_value("0.35")
    undo.click()
    expect(opacity).to_have_value(start)
    redo.click()
    expect(opacity).to_have_value("0.35")
    expect(redo).to_be_disabled()
    _saved(page, project_id, lambda d: d["params"].get("opacity") == 0.35, "the opacity redone")


def test_start_page_lists_the_project(page, small_photo):
    expect = _expect()
    project_id = _new_project(page, small_photo)
    page.fill("#project-name", "Cat by the sea")
    page.keyboard.press("Enter")
    _saved(page, project_id, lambda d: d.get("name") == "Cat by the sea", "the new name")
    page.locator("#projects-link").click()
    page.wait_for_url(re.compile(r"/$"))
    item = page.locator(f".project-item[data-project='{project_id}']")
    expect(item).to_contain_text("Cat by the sea")
    expect(item.locator("img.project-thumb")).to_have_attribute("src", re.compile(r"/api/v1/"))
    expect(page.locator("#projects-empty")).to_be_hidden()
    page.screenshot(path=SCREENSHOT)
    item.locator("a").click()
    page.wait_for_url(re.compile(f"/p/{project_id}$"))
    expect(page.locator("#project-name")).to_have_value("Cat by the sea")
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)


def test_undo_redo_element_and_region_edits(page, small_photo):
    expect = _expect()
    project_id = _new_project(page, small_photo)
    stage = page.locator("#stage")
    page.locator(".palette-button[data-kind=saddle]").press("Enter")     # placed in the middle
    expect(stage).to_have_attribute("data-field-elements", "1")
    # Edits less than CHECK_AFTER_INPUT_MS (250 ms) apart are one undo step; a person is slower than that.
    _saved(page, project_id, lambda d: d.get("elements"), "the element")
    page.get_by_role("button", name="Polygon", exact=True).click()
    for x, y in [*POLYGON, POLYGON[0]]:
        page.mouse.click(*_screen(page, x, y))
    expect(stage).to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    page.get_by_role("button", name="Select", exact=True).click()
    _saved(page, project_id, lambda d: d.get("regions") and d.get("elements"), "the region and the element")

    undo, redo = page.locator("#undo-button"), page.locator("#redo-button")
    undo.click()                                           # the polygon goes
    expect(stage).not_to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    expect(stage).to_have_attribute("data-field-elements", "1")
    undo.click()                                           # then the element
    expect(stage).to_have_attribute("data-field-elements", "0")
    _saved(page, project_id, lambda d: not d.get("regions") and not d.get("elements"), "both undone")
    redo.click()
    expect(stage).to_have_attribute("data-field-elements", "1")
    redo.click()                                           # the polygon is drawn again
    expect(stage).to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    saved = _saved(page, project_id, lambda d: d.get("regions") and d.get("elements"), "both redone")
    assert saved["document"]["elements"][0]["kind"] == "saddle"
    assert len(saved["document"]["regions"]["shapes"]) == 1
