"""The streamline painter in the studio: the field designer steers it.

Its registry options are ``field`` and ``lighting``: the Field panel is usable and the Regions panel says
it is not used. The photo has been segmented (with the layered painter); the streamline painter takes no
regions, so the field designer treats the whole photo as region 0: an element placed and the zero field
toggled go into the painting request as ``elements`` and ``zero_field_regions: [0]`` without ``regions``,
and the server paints them. The fixtures are in this folder's conftest.py.
"""

from __future__ import annotations

import re

from test_regions_field import SERVER_TIMEOUT_MS, _expect, _open_photo, _paint_and_wait, _screen


def test_the_field_designer_steers_the_streamlines(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")
    page.get_by_role("button", name="Segment", exact=True).click()
    expect(stage).to_have_attribute("data-regions", re.compile(r"^\d+$"), timeout=SERVER_TIMEOUT_MS)

    painters = {p["name"]: p for p in page.request.get("/api/v1/painters").json()["painters"]}
    streamlines = painters["streamlines"]
    page.get_by_label("Painter", exact=True).select_option(label=streamlines["label"])
    expect(page.locator(".param")).to_have_count(len(streamlines["parameters"]))
    expect(page.locator("#regions-unused")).to_contain_text(f"{streamlines['label']} does not use")
    expect(page.locator("#field-unused")).to_be_hidden()
    assert not page.locator("#field").evaluate("el => el.inert")

    page.locator(".palette-button[data-kind=center]").click()
    page.mouse.click(*_screen(page, 200, 240))
    expect(stage).to_have_attribute("data-field-elements", "1")
    # Without regions of its own the zero field is the whole photo's.
    page.get_by_label("Zero field in the whole photo").check()

    page.fill("#max-size-input", "96")
    page.fill("#seed-input", "3")
    sent, answer = _paint_and_wait(page)
    assert sent["painter"] == "streamlines"
    (element,) = sent["elements"]
    assert element["kind"] == "center" and sent["zero_field_regions"] == [0]
    assert "regions" not in sent and "ordering" not in sent
    painting = page.request.get(f"/api/v1/paintings/{answer['id']}").json()
    assert painting["status"] == "done" and painting["parameters"]["zero_field_regions"] == [0]
    assert painting["parameters"]["elements"][0]["kind"] == "center"
    expect(page.locator("#result-image")).to_be_visible()
