"""The Evolve grid of issue 15 in a real browser: larger candidates that zoom on hover, keyboard rating
(1-9 pick, arrows score, Enter rates), the optional multi-rating mode, the strip of rated candidates, a
session that survives a reload, the model picker, and "Use these settings" reproducing the evolved
painting byte for byte.

Fixtures and helpers are those of ``test_editor`` / ``test_evolve`` (Debian's Chromium at /usr/bin/chromium).
"""

from __future__ import annotations

import hashlib
import re

from test_editor import SERVER_TIMEOUT_MS, _expect
from test_evolve import RENDER_TIMEOUT_MS, _candidate_ids, _expect_all_done, photo  # noqa: F401


def _start(page, expect, photo, *, model=None):  # noqa: F811
    page.goto("/")
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    page.locator("#evolve-toggle").click()
    page.fill("#evolve-seed", "7")
    if model:
        page.select_option("#evolve-model", model)
    with page.expect_response(lambda r: r.url.endswith("/api/v1/evolutions")
                              and r.request.method == "POST") as started:
        page.get_by_role("button", name="Start", exact=True).click()
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "0", timeout=SERVER_TIMEOUT_MS)
    _expect_all_done(expect, page)
    return started.value


def test_keyboard_multi_rating_history_zoom_and_reload(page, photo):  # noqa: F811
    expect = _expect()
    started = _start(page, expect, photo)
    assert "search" not in started.request.post_data_json          # the default model: gp
    assert started.json()["search"]["model"] == "gp"
    # Multi-rating is off by default: a rating moves on at once (below), "Next generation" is hidden.
    expect(page.get_by_label("Rate several before going on")).not_to_be_checked()
    expect(page.get_by_role("button", name="Next generation")).to_be_hidden()

    # Larger candidates: each frame at least 200 px wide at this viewport (1440 x 900).
    widths = page.locator(".evolve-frame").evaluate_all("fs => fs.map((f) => f.getBoundingClientRect().width)")
    assert min(widths) >= 200, widths

    # Hover zooms into the candidate about the pointer.
    frame = page.locator(".evolve-frame").first
    frame.scroll_into_view_if_needed()
    box = frame.bounding_box()
    page.mouse.move(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"])
    page.mouse.move(box["x"] + 0.25 * box["width"], box["y"] + 0.75 * box["height"], steps=3)
    expect(frame).to_have_class("evolve-frame is-zoomed")
    origin = page.locator(".evolve-image").first.evaluate("i => i.style.transformOrigin")
    assert origin.startswith("25")
    page.mouse.move(0, 0)
    expect(frame).not_to_have_class("evolve-frame is-zoomed")

    # Keyboard: "3" picks the third candidate, arrows set the score, Enter rates it.
    posted = []
    page.on("request", lambda r: posted.append(r.post_data_json)
            if r.method == "POST" and r.url.endswith("/ratings") else None)
    first = _candidate_ids(page)
    page.locator("body").click(position={"x": 5, "y": 5})
    page.keyboard.press("3")
    bar = page.get_by_role("slider", name="Rate candidate 3", exact=True)
    expect(bar).to_be_focused()
    expect(page.locator(".evolve-cell").nth(2)).to_have_class("evolve-cell is-picked")
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    expect(bar).to_have_attribute("aria-valuenow", "0.3")
    page.keyboard.press("Enter")
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "1", timeout=SERVER_TIMEOUT_MS)
    assert posted[-1] == {"candidate_id": first[2], "score": 0.3}
    expect(page.locator("#evolve-history li")).to_have_count(1)
    _expect_all_done(expect, page)

    # Multi-rating mode: marks stay local until "Next generation" sends them as one step.
    page.get_by_label("Rate several before going on").check()
    next_button = page.get_by_role("button", name="Next generation")
    expect(next_button).to_be_visible()
    expect(next_button).to_be_disabled()
    second = _candidate_ids(page)
    for index, fraction in ((0, 0.95), (5, 0.05)):
        slider = page.get_by_role("slider", name=f"Rate candidate {index + 1}", exact=True)
        slider.scroll_into_view_if_needed()
        b = slider.bounding_box()
        slider.click(position={"x": fraction * b["width"], "y": b["height"] / 2})
    expect(page.locator(".evolve-cell.is-rated")).to_have_count(2)
    assert page.locator("#evolve").get_attribute("data-generation") == "1"
    expect(next_button).to_have_text("Next generation (2 rated)")
    next_button.click()
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "2", timeout=SERVER_TIMEOUT_MS)
    sent = posted[-1]["ratings"]
    assert [r["candidate_id"] for r in sent] == [second[0], second[5]]
    assert sent[0]["score"] > 0.8 and sent[1]["score"] < -0.8
    expect(page.locator("#evolve-history li")).to_have_count(3)
    expect(page.locator("#evolve-ratings")).to_have_text("3")
    _expect_all_done(expect, page)
    third = _candidate_ids(page)

    # A reload resumes the session: same generation, same candidates, the photo back on the stage.
    page.reload()
    expect(page.locator("#evolve")).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#evolve")).to_have_attribute("data-generation", "2", timeout=SERVER_TIMEOUT_MS)
    _expect_all_done(expect, page)
    assert _candidate_ids(page) == third
    expect(page.locator("#evolve-history li")).to_have_count(3)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded")


def test_eq15_model_and_use_these_settings_reproduce_the_candidate(page, photo):  # noqa: F811
    expect = _expect()
    started = _start(page, expect, photo, model="eq15")
    assert started.request.post_data_json["search"] == {"model": "eq15"}
    assert started.json()["search"]["model"] == "eq15"

    page.locator(".evolve-cell").nth(4).get_by_role("button", name="Use this one").click()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=RENDER_TIMEOUT_MS)
    # The job reads done a moment before the result image is set.
    expect(page.locator("#result-image")).to_have_attribute("src", re.compile(r"\S"),
                                                           timeout=SERVER_TIMEOUT_MS)
    evolved = page.locator("#result-image").get_attribute("src")
    evolved_png = page.request.get(evolved).body()

    # "Use these settings" then "Paint": the same painter, parameters and seed, so the same bytes.
    page.get_by_role("button", name="Use these settings").click()
    expect(page.get_by_label("Painter", exact=True)).to_have_value("segmentation")
    with page.expect_response(lambda r: r.url.endswith("/api/v1/paintings")
                              and r.request.method == "POST") as painted:
        page.get_by_role("button", name="Paint", exact=True).click()
    assert painted.value.request.post_data_json["painter"] == "segmentation"
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=RENDER_TIMEOUT_MS)
    expect(page.locator("#result-image")).not_to_have_attribute("src", evolved, timeout=SERVER_TIMEOUT_MS)
    again = page.request.get(page.locator("#result-image").get_attribute("src")).body()
    assert hashlib.sha256(again).hexdigest() == hashlib.sha256(evolved_png).hexdigest()
