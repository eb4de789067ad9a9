"""The video page in a real browser against the real app (issue 14): upload a clip, scrub to a frame, add
keyframes on the timeline, preview one painted frame, paint the clip and play the result. A screenshot is
kept at /tmp/wtvideo_video_page.png.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from test_editor import _expect

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from video_synth import pan_frames, write_mp4  # noqa: E402

SCREENSHOT = "/tmp/wtvideo_video_page.png"
PAINT_TIMEOUT_MS = 180_000


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    return write_mp4(tmp_path_factory.mktemp("clips") / "pan.mp4", pan_frames((60, 80), 6))


def test_video_page_keyframes_preview_paint_and_play(page, clip):
    expect = _expect()
    page.goto("/video")
    expect(page.locator("#key-preset option")).not_to_have_count(0)
    page.set_input_files("#video-file", str(clip))
    expect(page.locator("#video-info")).to_contain_text("80 × 60, 6 frames")
    expect(page.locator("#frame-view")).to_be_visible()
    # scrub to frame 3 and key a style there, and another at frame 0
    page.locator("#scrubber").fill("3")
    expect(page.locator("#frame-number")).to_have_text("3 / 5")
    page.select_option("#key-preset", "pointillist")
    page.click("#key-add")
    page.locator("#scrubber").fill("0")
    page.select_option("#key-preset", "impressionist")
    page.click("#key-add")
    expect(page.locator("#timeline-keys button")).to_have_count(2)
    expect(page.locator("#key-list li")).to_have_count(2)
    expect(page.locator("#key-list li").first).to_contain_text("Frame 0")
    # a painted preview of frame 3 (a PNG from the server, drawn in place of the frame)
    page.locator("#timeline-keys button").nth(1).click()
    expect(page.locator("#frame-number")).to_have_text("3 / 5")
    page.click("#key-preview")
    expect(page.locator("#frame-caption")).to_contain_text("Frame 3 painted")
    assert page.locator("#frame-view").evaluate("i => i.complete && i.naturalWidth") == 80
    # paint the clip; the result plays in a <video> from the WebM (VP8), which Chromium decodes
    page.click("#video-paint")
    expect(page.locator("#player")).to_be_visible(timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#video-links a")).to_have_count(3)
    expect(page.locator("#video-links a").nth(1)).to_have_text("Download WebM")
    expect(page.locator("#player-video")).to_be_visible()
    expect(page.locator("#player-frames")).to_be_hidden()
    # the browser really decoded it: the video knows its size and can play
    page.wait_for_function("() => { const v = document.getElementById('player-video');"
                           " return v.readyState >= 2 && v.videoWidth === 80; }",
                           timeout=PAINT_TIMEOUT_MS)
    page.screenshot(path=SCREENSHOT, full_page=True)
