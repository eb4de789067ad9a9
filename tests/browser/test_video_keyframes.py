"""Keyframes with regions and design elements on the video page (issue 14), in a real browser against
the real app: two keyframes with different presets, a polygon region with its own style and a design
element at the first, a preview and a painting whose requests carry the keyframes JSON the engine reads
(region maps as inline label lists at the size the server paints at, element positions scaled to it),
and the painted result playing. A screenshot is kept at /tmp/wtvidui_video_keyframes.png.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from test_editor import _expect

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from video_synth import pan_frames, write_mp4  # noqa: E402

SCREENSHOT = "/tmp/wtvidui_video_keyframes.png"
PAINT_TIMEOUT_MS = 180_000
W, H = 80, 60
POLYGON = [(10, 10), (50, 10), (50, 40), (10, 40)]  # source-frame pixels


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    return write_mp4(tmp_path_factory.mktemp("clips") / "pan.mp4", pan_frames((H, W), 6))


def _at(page, x, y):
    """Page coordinates of source-frame pixel (x, y) on the drawing canvas."""
    box = page.locator("#frame-overlay").bounding_box()
    return box["x"] + (x + 0.5) * box["width"] / W, box["y"] + (y + 0.5) * box["height"] / H


def _sent(requests, suffix):
    matches = [r for r in requests if r.method == "POST" and r.url.split("?")[0].endswith(suffix)]
    assert matches, f"no POST to {suffix}"
    return matches[-1].post_data_json


def _check_keyframes(doc, shape):
    """The keyframes JSON the page built, at a working size of `shape` (H, W)."""
    assert doc["format"] == "painterly.keyframes" and doc["version"] == 1
    styles = {(s["frame"], s["region"]): s["preset"] for s in doc["styles"]}
    assert styles == {(0, 0): "impressionist", (0, 1): "expressionist", (5, 0): "pointillist"}
    labels = np.asarray(doc["regions"]["0"])
    assert labels.shape == shape and set(doc["regions"]) == {"0"}
    sy, sx = shape[0] / H, shape[1] / W
    # inside the polygon region 1, well outside it the background
    assert labels[round(25 * sy), round(30 * sx)] == 1
    assert labels[round(50 * sy), round(70 * sx)] == 0
    covered = (labels == 1).mean()
    assert 0.2 < covered < 0.33  # 40 x 30 of 80 x 60 = 0.25
    (element,) = doc["elements"]
    assert element["frame"] == 0 and element["kind"] == "center" and element["rotation"] == 30
    assert abs(element["x"] - 60 * sx) <= 1.5 and abs(element["y"] - 30 * sy) <= 1.5
    assert abs(element["radius"] - 20 * sx) < 1e-6


def test_keyframes_with_a_region_and_an_element(page, clip):
    expect = _expect()
    requests = []
    page.on("request", requests.append)
    page.goto("/video")
    expect(page.locator("#key-preset option")).not_to_have_count(0)
    page.set_input_files("#video-file", str(clip))
    expect(page.locator("#video-info")).to_contain_text(f"{W} × {H}, 6 frames")
    expect(page.locator("#frame-view")).to_be_visible()
    page.wait_for_function("() => document.getElementById('frame-view').naturalWidth > 0")

    # frame 0: the whole frame impressionist, a polygon region expressionist, a centre element
    page.select_option("#key-preset", "impressionist")
    page.click("#key-add")
    page.click("#region-tools [data-tool='polygon']")
    for x, y in POLYGON + POLYGON[:1]:
        page.mouse.click(*_at(page, x, y))
    expect(page.locator("#region-list li")).to_have_count(1)
    page.locator("#region-list select").select_option("expressionist")
    page.select_option("#element-kind", "center")
    page.fill("#element-angle", "30")
    page.fill("#element-radius", "20")
    page.click("#element-place")
    expect(page.locator("#element-place")).to_have_attribute("aria-pressed", "true")
    page.mouse.click(*_at(page, 60, 30))
    expect(page.locator("#element-list li")).to_have_count(1)
    expect(page.locator("#element-list li")).to_contain_text("Center")
    page.click("#element-place")

    # frame 5: pointillist, nothing else
    page.locator("#scrubber").fill("5")
    expect(page.locator("#frame-number")).to_have_text("5 / 5")
    expect(page.locator("#region-list li")).to_have_count(0)
    # a brush stroke makes a region here (a keyframe on its own); removing it leaves none
    page.click("#region-tools [data-tool='brush']")
    page.mouse.move(*_at(page, 20, 50))
    page.mouse.down()
    page.mouse.move(*_at(page, 40, 50), steps=5)
    page.mouse.up()
    expect(page.locator("#region-list li")).to_have_count(1)
    expect(page.locator("#key-list li")).to_have_count(2)
    page.locator("#region-list button.icon-button").click()
    expect(page.locator("#region-list li")).to_have_count(0)
    page.click("#region-tools [data-tool='select']")
    page.select_option("#key-preset", "pointillist")
    page.click("#key-add")
    expect(page.locator("#key-list li")).to_have_count(2)
    expect(page.locator("#key-list li").nth(1)).to_have_text("Frame 5: Pointillist×")
    expect(page.locator("#timeline-keys button")).to_have_count(2)
    expect(page.locator("#key-list li").first).to_contain_text("1 region · 1 element")

    # a keyframe can be deleted (and set again)
    page.locator("#key-list li").nth(1).locator("button.icon-button").click()
    expect(page.locator("#key-list li")).to_have_count(1)
    page.click("#key-add")
    expect(page.locator("#key-list li")).to_have_count(2)

    # preview frame 0 (the clip is smaller than the preview size: labels at 60 x 80)
    page.locator("#timeline-keys button").first.click()
    expect(page.locator("#frame-number")).to_have_text("0 / 5")
    expect(page.locator("#region-list li")).to_have_count(1)
    page.click("#key-preview")
    expect(page.locator("#frame-caption")).to_contain_text("Frame 0 painted")
    assert page.locator("#frame-view").evaluate("i => i.complete && i.naturalWidth") == W
    preview = _sent(requests, "/preview")
    assert preview["frame"] == 0
    _check_keyframes(preview["keyframes"], (H, W))

    # paint at half size: the region map is 30 x 40 and the element is scaled
    page.fill("#video-size", "40")
    page.click("#video-paint")
    expect(page.locator("#player")).to_be_visible(timeout=PAINT_TIMEOUT_MS)
    painting = _sent(requests, "/video-paintings")
    assert painting["max_size"] == 40 and painting["preset"] == "impressionist"
    _check_keyframes(painting["keyframes"], (H // 2, W // 2))
    expect(page.locator("#video-links a")).to_have_count(3)      # MP4, WebM, PNG zip
    if page.locator("#player-frames").is_visible():
        page.wait_for_function("() => document.getElementById('player-image').naturalWidth === 40")
        first = page.locator("#player-image").get_attribute("src")
        page.wait_for_function(
            "(src) => document.getElementById('player-image').getAttribute('src') !== src", arg=first)
    else:
        expect(page.locator("#player-video")).to_be_visible()
        page.wait_for_function("() => document.getElementById('player-video').readyState >= 2")
    page.screenshot(path=SCREENSHOT, full_page=True)
