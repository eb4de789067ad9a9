"""Stippling and mosaics in the studio: picked from the registry, painted with a preset and a changed
parameter, and the SVG download is their dots or tiles.

The fixtures (``live_server``, ``browser``, ``page``) are in this folder's conftest.py; the photo is small,
odd and not square.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
from PIL import Image

PAINT_TIMEOUT_MS = 180_000
SERVER_TIMEOUT_MS = 60_000


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    """astronaut at 151 x 100 pixels."""
    from painter_synth import ODD_SHAPES
    from skimage import data

    height, width = ODD_SHAPES[0]
    path = tmp_path_factory.mktemp("photos") / "astronaut.png"
    Image.fromarray(data.astronaut()).resize((width, height)).save(path)
    return path


@pytest.mark.parametrize("name, preset, parameter, element", [
    ("stippling", "deussen", "dots", "circle"),
    ("mosaic", "bold-tiles", "tile_size", "polygon"),
])
def test_pick_paint_and_download_the_vector_svg(page, photo, name, preset, parameter, element):
    from playwright.sync_api import expect

    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible()
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    spec = page.request.get(f"/api/v1/painters/{name}").json()
    page.get_by_label("Painter", exact=True).select_option(label=spec["label"])
    expect(page.locator(".param")).to_have_count(len(spec["parameters"]))
    label = next(p["label"] for p in spec["presets"] if p["name"] == preset)
    page.locator(".preset", has_text=label).first.click()
    meta = next(p for p in spec["parameters"] if p["name"] == parameter)
    value = meta["ga_max"] if meta["integer"] is False else int(meta["ga_max"])
    page.get_by_label(f"{meta['label']}, exact value").fill(str(value))
    page.keyboard.press("Tab")
    page.fill("#max-size-input", "151")
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/api/v1/paintings")) as info:
        page.get_by_role("button", name="Paint", exact=True).click()
    response = info.value
    assert response.status == 202, response.text()
    sent = response.request.post_data_json
    assert sent["painter"] == name and sent["preset"] == preset
    assert sent["params"][parameter] == pytest.approx(value)
    assert not {"ordering", "lighting", "regions", "elements"} & set(sent)
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#result-image")).to_be_visible()
    painting = page.request.get(f"/api/v1/paintings/{response.json()['id']}").json()
    href = page.locator("#download-svg").get_attribute("href")
    root = ET.fromstring(page.request.get(href).body())
    marks = root.findall(f".//{{http://www.w3.org/2000/svg}}{element}")
    assert len(marks) == painting["stroke_count"] > 10
