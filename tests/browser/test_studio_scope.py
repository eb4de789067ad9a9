"""Clear scope, the field designer's undo and hints, and the phone layout, in a real browser (issue 16).

* Enter in a number box commits the value and starts no painting; Ctrl+Enter does.
* The Style card's scope switch says what the controls edit: the whole picture, or the selected region
  (selected on the photo or in the list); switching back shows the whole picture's values; Escape outside
  the text fields deselects.
* A polygon drawn over an automatic segmentation becomes a region cut out of the segments, which stay;
  "Undo shape" brings the segmentation back as it was.
* The field designer's Undo and Clear all; the photo's own degenerate points are not marked unless asked;
  the hint that the photo's field overrides the elements, and its one-click switch.
* At 390 x 844: Paint is on screen without scrolling (and stays there), the painting stays in view, and
  no element scrolls inside the page (the evolve grid included).
"""

from __future__ import annotations

import time

import pytest

SERVER_TIMEOUT_MS = 60_000
PAINT_TIMEOUT_MS = 180_000
PHOTO = 512  # the astronaut is 512 x 512


def _expect():
    from playwright.sync_api import expect

    return expect


def _open_photo(page, astronaut_png):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible()
    page.set_input_files("#file-input", astronaut_png)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#paint-button")).to_be_enabled()


def _screen(page, x, y):
    """Page coordinates of image pixel (x, y) of the 512 x 512 photo in the fitted view."""
    box = page.locator("#stage").bounding_box()
    scale = min(1.0, (box["width"] - 32) / PHOTO, (box["height"] - 32) / PHOTO)
    return (box["x"] + (box["width"] - PHOTO * scale) / 2 + x * scale,
            box["y"] + (box["height"] - PHOTO * scale) / 2 + y * scale)


def _painting_posts(page):
    posts = []
    page.on("request", lambda r: posts.append(r.url) if r.method == "POST"
            and r.url.endswith("/api/v1/paintings") else None)
    return posts


def _segment(page, granularity="0.1"):
    expect = _expect()
    page.select_option("#regions-method", "slic")
    page.locator("#regions-granularity").fill(granularity)
    page.locator("#regions-segment").click()
    stage = page.locator("#stage")
    expect(stage).to_have_attribute("data-segmentation", timeout=SERVER_TIMEOUT_MS)
    return int(stage.get_attribute("data-regions")), stage.get_attribute("data-segmentation")


def test_enter_in_a_number_box_does_not_paint(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    posts = _painting_posts(page)
    page.locator("#max-size-input").fill("96")
    page.locator("#max-size-input").press("Enter")
    page.locator("#seed-input").fill("5")
    page.locator("#seed-input").press("Enter")
    number = page.locator(".param-number").first
    number.fill(str(float(number.input_value() or 0) + 1))
    number.press("Enter")
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")  # Enter committed it
    page.locator("#lighting-input").press("Enter")
    time.sleep(1.5)
    assert posts == [], posts
    expect(page.locator("#job")).to_be_hidden()
    # The explicit shortcut paints, from anywhere.
    page.locator("#seed-input").focus()
    with page.expect_request(lambda r: r.method == "POST" and r.url.endswith("/api/v1/paintings")):
        page.keyboard.press("Control+Enter")
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    assert len(posts) == 1


def test_the_scope_switch_shows_and_changes_what_is_edited(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    scope = page.locator("#style-scope")
    expect(scope).to_have_attribute("data-scope", "whole")
    expect(page.locator("#scope-whole")).to_have_attribute("aria-pressed", "true")
    expect(page.locator("#scope-region")).to_be_hidden()
    _segment(page)

    first = page.locator(".region-button").first
    name = first.locator(".region-name").inner_text()
    first.click()
    expect(scope).to_have_attribute("data-scope", "region")
    expect(page.locator("#scope-region")).to_have_text(name)
    expect(page.locator("#scope-region")).to_have_attribute("aria-pressed", "true")
    expect(page.locator("#scope-note")).to_contain_text(f"change {name} only")
    page.locator(".preset[data-preset=van-gogh]").click()
    expect(page.locator(".region-button[aria-pressed=true] .region-meta")).to_have_text("van-gogh")

    # Back to the whole picture: its own preset again, and the region keeps its style.
    page.locator("#scope-whole").click()
    expect(scope).to_have_attribute("data-scope", "whole")
    expect(page.locator(".region-button[aria-pressed=true]")).to_have_count(0)
    expect(page.locator(".preset[data-preset=impressionist] input")).to_be_checked()
    expect(page.locator("#scope-region")).to_have_text(name)          # one click takes it back
    page.locator("#scope-region").click()
    expect(scope).to_have_attribute("data-scope", "region")
    expect(page.locator(".preset[data-preset=van-gogh] input")).to_be_checked()

    # Escape deselects wherever the focus is (here a button of the side panel) ...
    page.locator("#history-refresh").focus()
    page.keyboard.press("Escape")
    expect(scope).to_have_attribute("data-scope", "whole")
    # ... but not while typing in a text field.
    page.locator("#scope-region").click()
    page.locator("#seed-input").focus()
    page.keyboard.press("Escape")
    expect(scope).to_have_attribute("data-scope", "region")


def test_drawing_over_a_segmentation_edits_it_and_undo_restores_it(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    count, auto_id = _segment(page)
    names = page.locator(".region-name").all_inner_texts()
    assert count >= 3 and len(names) == count

    page.get_by_role("button", name="Polygon", exact=True).click()
    square = [(200, 200), (290, 200), (290, 290), (200, 290)]
    for x, y in [*square, square[0]]:
        page.mouse.click(*_screen(page, x, y))
    stage = page.locator("#stage")
    expect(stage).not_to_have_attribute("data-segmentation", auto_id, timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#regions-summary")).to_contain_text("drawn over the automatic segmentation")
    after = page.locator(".region-name").all_inner_texts()
    new = [n for n in after if n not in names]
    assert len(new) == 1 and new[0].startswith("Region "), after
    # The segments stay (a segment the square covers whole may go).
    assert len(set(names) & set(after)) >= count - 1, (names, after)
    page.get_by_role("button", name="Select", exact=True).click()
    page.mouse.click(*_screen(page, 245, 245))
    expect(page.locator(".region-button[aria-pressed=true] .region-name")).to_have_text(new[0])

    page.locator("#regions-undo").click()
    expect(stage).to_have_attribute("data-segmentation", auto_id, timeout=SERVER_TIMEOUT_MS)
    expect(stage).to_have_attribute("data-regions", str(count))
    expect(page.locator(".region-name")).to_have_text(names)
    expect(page.locator("#regions-undo")).to_be_disabled()


def test_field_designer_undo_clear_singularities_and_the_photo_field_switch(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")
    for kind in ("Center", "Wedge"):
        page.locator(f".palette-button[data-kind={kind.lower()}]").focus()
        page.keyboard.press("Enter")
    expect(stage).to_have_attribute("data-field-elements", "2")
    info = page.locator("#field-preview-info")
    expect(info).to_contain_text("The design makes", timeout=SERVER_TIMEOUT_MS)
    expect(info).to_contain_text("not marked")                 # the photo's own points: off by default
    expect(page.locator("#field-photo-singular")).not_to_be_checked()
    marked = int(stage.get_attribute("data-field-singular"))
    assert 1 <= marked < 40, marked

    # The photo's field holds the strokes: the hint says so, and one click switches it off.
    hint = page.locator("#field-override")
    expect(hint).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#field-override-text")).to_contain_text("barely change")
    page.locator("#field-override-switch").click()
    expect(page.locator("#field-zero-list input").first).to_be_checked()
    expect(page.locator("#field-override-text")).to_contain_text("Only the elements", timeout=SERVER_TIMEOUT_MS)

    page.locator("#field-clear").click()
    expect(stage).to_have_attribute("data-field-elements", "0")
    page.locator("#field-undo").click()
    expect(stage).to_have_attribute("data-field-elements", "2")
    page.locator("#field-undo").click()                        # the switch
    expect(page.locator("#field-zero-list input").first).not_to_be_checked()
    page.locator("#field-undo").click()                        # the wedge
    expect(stage).to_have_attribute("data-field-elements", "1")
    page.locator("#field-undo").click()                        # the center
    expect(stage).to_have_attribute("data-field-elements", "0")
    expect(page.locator("#field-undo")).to_be_disabled()


def _nested_scrollers(page):
    """Elements other than the page itself that scroll their own content."""
    return page.evaluate("""() => [...document.querySelectorAll('body *')].filter((node) => {
        const style = getComputedStyle(node);
        const scrolls = /(auto|scroll)/.test(style.overflowY + style.overflowX);
        return scrolls && node.offsetParent !== null
          && (node.scrollHeight > node.clientHeight + 1 || node.scrollWidth > node.clientWidth + 1);
      }).map((node) => node.id || node.className || node.tagName)""")


def _on_screen(page, selector):
    box = page.locator(selector).bounding_box()
    return box is not None and box["y"] >= 0 and box["y"] + box["height"] <= 844 and box["x"] >= 0 \
        and box["x"] + box["width"] <= 390


@pytest.fixture()
def phone(new_page):
    return new_page(viewport={"width": 390, "height": 844}, device_scale_factor=2, is_mobile=True,
                    has_touch=True)


def test_phone_paint_bar_result_and_no_nested_scrolling(phone, astronaut_png):
    expect = _expect()
    page = phone
    _open_photo(page, astronaut_png)
    assert page.evaluate("window.scrollY") == 0
    assert _on_screen(page, "#paint-button")
    assert _nested_scrollers(page) == []
    # Deep in the controls, Paint and the canvas are still on screen.
    page.locator("#params-reset").scroll_into_view_if_needed()
    assert page.evaluate("window.scrollY") > 300
    assert _on_screen(page, "#paint-button") and _on_screen(page, "#stage")
    page.locator("#max-size-input").fill("96")
    page.locator("#paint-button").tap()
    expect(page.locator("#job")).to_be_visible()
    assert _on_screen(page, "#job-progress")
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    expect(page.locator("#compare")).to_be_visible()
    assert _on_screen(page, "#stage") and _on_screen(page, "#compare")
    assert _nested_scrollers(page) == []
    page.screenshot(path="/tmp/phone.png")
    # The evolve view scrolls with the page, not inside it.
    page.locator("#evolve-toggle").tap()
    expect(page.locator("#evolve")).to_be_visible()
    page.locator("#evolve-start").tap()
    expect(page.locator(".evolve-cell")).to_have_count(9, timeout=SERVER_TIMEOUT_MS)
    assert _nested_scrollers(page) == []
    assert page.evaluate("document.documentElement.scrollWidth") <= 390
