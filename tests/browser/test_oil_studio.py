"""The oil painter (issue 12) in the studio, in a real browser against the real app: the registry puts it
in the painter picker with its own controls and presets, and it paints a changed k; the PNG and SVG
download.

The fixtures (``live_server``, ``browser``, ``page``) are in this folder's conftest.py; the photo is small,
odd and not square.
"""

from __future__ import annotations

import pytest
from PIL import Image

PAINT_TIMEOUT_MS = 180_000
SERVER_TIMEOUT_MS = 60_000
MAX_SIZE = 96


def _expect():
    from playwright.sync_api import expect

    return expect


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    """chelsea at 151 x 100 pixels."""
    from painter_synth import ODD_SHAPES
    from skimage import data

    height, width = ODD_SHAPES[0]
    path = tmp_path_factory.mktemp("photos") / "chelsea.png"
    Image.fromarray(data.chelsea()).resize((width, height)).save(path)
    return path


def test_the_oil_painter_is_picked_changed_and_painted(page, photo, tmp_path):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible()
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    oil = page.request.get("/api/v1/painters/oil").json()

    picker = page.get_by_label("Painter", exact=True)
    picker.select_option(label=oil["label"])
    expect(page.locator(".param")).to_have_count(len(oil["parameters"]))
    shown = page.locator(".param").evaluate_all("rows => rows.map((r) => r.dataset.name)")
    assert sorted(shown) == sorted(p["name"] for p in oil["parameters"])
    expect(page.locator("#painter-description")).to_contain_text(oil["description"][:40])
    expect(page.locator(".preset")).to_have_count(len(oil["presets"]))
    # It takes no stroke order and no lighting: both are disabled, and regions and field say so.
    expect(page.locator("#ordering-select")).to_be_disabled()
    expect(page.locator("#lighting-input")).to_be_disabled()
    expect(page.locator("#regions-unused")).to_contain_text(f"{oil['label']} does not use")

    # The abstract preset, with k changed by hand.
    abstract = next(p for p in oil["presets"] if p["name"] == "oil-abstract")
    page.get_by_role("radio", name=abstract["label"], exact=True).check()
    k = next(p for p in oil["parameters"] if p["name"] == "k")
    page.get_by_label(f"{k['label']}, exact value").fill("15")
    page.keyboard.press("Tab")
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")
    page.fill("#max-size-input", str(MAX_SIZE))
    page.fill("#seed-input", "3")
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/api/v1/paintings")) as info:
        page.get_by_role("button", name="Paint", exact=True).click()
    response = info.value
    assert response.status == 202, response.text()
    sent = response.request.post_data_json
    assert sent["painter"] == "oil" and sent["preset"] == "oil-abstract"
    assert sent["params"] == {"k": 15}
    assert not {"ordering", "lighting", "style", "regions", "elements"} & set(sent)
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    painting = page.request.get(f"/api/v1/paintings/{response.json()['id']}").json()
    assert painting["parameters"]["painter"] == "oil"
    assert painting["parameters"]["params"]["k"] == 15 and painting["stroke_count"] > 0
    expect(page.locator("#result-image")).to_be_visible()

    for button, suffix in (("#download-png", ".png"), ("#download-svg", ".svg")):
        with page.expect_download() as download_info:
            page.click(button)
        download = download_info.value
        assert download.suggested_filename.endswith(suffix)
        target = tmp_path / f"painting{suffix}"
        download.save_as(target)
        if suffix == ".png":
            with Image.open(target) as png:
                assert png.size == (MAX_SIZE, round(MAX_SIZE * 100 / 151))
        else:
            text = target.read_text()
            assert text.startswith("<?xml") and "<path" in text and "<image" not in text
