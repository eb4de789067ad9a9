"""The Detail / Density brush in the studio (static/js/painted.js).

The relaxation painter takes ``weights``: its Detail panel is usable, a stroke painted over the photo shows
as a tint on the overlay, undo and clear work, and Paint sends the strokes (in the photo's pixels) as
``weights``, which the server paints with. The stippling painter takes ``density``: the same panel is its
Density panel. The layered painter takes neither and the panel says so. Fixtures: this folder's conftest.py.
"""

from __future__ import annotations

from test_regions_field import (
    PHOTO,
    SERVER_TIMEOUT_MS,
    _expect,
    _open_photo,
    _paint_and_wait,
    _screen,
)


def _overlay_alpha(page, x, y):
    """The overlay's alpha at image pixel (x, y) of the fitted view."""
    px, py = _screen(page, x, y)
    return page.locator("#stage-overlay").evaluate(
        """(canvas, [px, py]) => {
            const box = canvas.getBoundingClientRect();
            const k = canvas.width / box.width;
            const data = canvas.getContext('2d').getImageData(Math.round((px - box.left) * k),
                                                              Math.round((py - box.top) * k), 1, 1).data;
            return data[3];
        }""", [px, py])


def _choose(page, name):
    painters = {p["name"]: p for p in page.request.get("/api/v1/painters").json()["painters"]}
    page.get_by_label("Painter", exact=True).select_option(label=painters[name]["label"])
    _expect()(page.locator(".param")).to_have_count(len(painters[name]["parameters"]))
    return painters[name]


def _set_param(page, name, value):
    number = page.locator(f"[data-name={name}] .param-number")
    number.evaluate("el => { const d = el.closest('details'); if (d) d.open = true; }")
    number.fill(str(value))


def _drag(page, points):
    page.mouse.move(*_screen(page, *points[0]))
    page.mouse.down()
    for point in points[1:]:
        page.mouse.move(*_screen(page, *point), steps=4)
    page.mouse.up()


def test_paint_a_detail_map_for_the_relaxation_painter(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")

    # The layered painter (the first) takes no painted map: the panel says so.
    expect(page.locator("#painted-unused")).to_contain_text("does not use a painted detail")
    assert page.locator("#painted").evaluate("el => el.inert")

    relaxation = _choose(page, "relaxation")
    expect(page.locator("#painted-unused")).to_be_hidden()
    expect(page.locator("#painted-heading")).to_have_text("Detail")
    assert not page.locator("#painted").evaluate("el => el.inert")

    page.locator("#painted-value").fill("0")
    page.locator("#painted-size").fill("40")
    page.get_by_role("button", name="Paint detail").click()
    expect(page.locator("#painted-arm")).to_have_attribute("aria-pressed", "true")
    before = _overlay_alpha(page, 120, 256)
    _drag(page, [(60, 256), (200, 256), (200, 400)])
    expect(stage).to_have_attribute("data-painted-strokes", "1")
    expect(page.locator("#painted-summary")).to_contain_text("1 stroke")
    # The tint shows the attenuated detail under the stroke, none far from it.
    assert _overlay_alpha(page, 120, 256) > before + 50
    assert _overlay_alpha(page, 450, 60) == 0

    # A second stroke, undone; then paint.
    _drag(page, [(400, 100), (450, 120)])
    expect(stage).to_have_attribute("data-painted-strokes", "2")
    page.locator("#painted-undo").click()
    expect(stage).to_have_attribute("data-painted-strokes", "1")

    _set_param(page, "iterations", 40)
    page.fill("#max-size-input", "64")
    page.fill("#seed-input", "5")
    sent, answer = _paint_and_wait(page)
    assert sent["painter"] == relaxation["name"] and "density" not in sent
    (stroke,) = sent["weights"]["strokes"]
    assert sent["weights"]["base"] == 1 and stroke["value"] == 0 and stroke["radius"] == 40
    xs = [p[0] for p in stroke["points"]]
    ys = [p[1] for p in stroke["points"]]
    assert min(xs) < 70 and max(xs) > 190 and max(ys) > 390    # in the photo's pixels
    assert all(0 <= v <= PHOTO - 1 for v in xs + ys)
    painting = page.request.get(f"/api/v1/paintings/{answer['id']}").json()
    assert painting["status"] == "done"
    assert painting["parameters"]["weights"]["strokes"][0]["radius"] == 40
    expect(page.locator("#result-image")).to_be_visible()

    # Clear empties the map; the next request carries none.
    page.locator("#painted-clear").click()
    expect(stage).to_have_attribute("data-painted-strokes", "0")
    assert _overlay_alpha(page, 120, 256) <= before


def test_the_stippling_painter_paints_a_density_map(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    _choose(page, "stippling")
    expect(page.locator("#painted-heading")).to_have_text("Density")
    page.locator("#painted-value").fill("1")
    page.locator("#painted-base").fill("0")
    page.get_by_role("button", name="Paint density").click()
    _drag(page, [(100, 100), (300, 100)])
    expect(page.locator("#stage")).to_have_attribute("data-painted-strokes", "1")
    _set_param(page, "dots", 300)
    _set_param(page, "iterations", 3)
    page.fill("#max-size-input", "64")
    sent, answer = _paint_and_wait(page)
    assert sent["density"]["base"] == 0 and sent["density"]["strokes"][0]["value"] == 1
    assert "weights" not in sent
    painting = page.request.get(f"/api/v1/paintings/{answer['id']}").json()
    assert painting["status"] == "done" and painting["parameters"]["density"]["base"] == 0
    # Back to the layered painter: unused again, and its request has no map.
    page.get_by_label("Painter", exact=True).select_option(index=0)
    expect(page.locator("#painted-unused")).to_be_visible(timeout=SERVER_TIMEOUT_MS)


def test_use_these_settings_brings_the_painted_map_back(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    _choose(page, "relaxation")
    page.get_by_role("button", name="Paint detail").click()
    _drag(page, [(100, 300), (300, 300)])
    _set_param(page, "iterations", 20)
    page.fill("#max-size-input", "48")
    sent, _ = _paint_and_wait(page)
    page.locator("#painted-clear").click()
    expect(page.locator("#stage")).to_have_attribute("data-painted-strokes", "0")
    page.locator("#result-reuse").click()
    expect(page.locator("#stage")).to_have_attribute("data-painted-strokes", "1")
    again, _ = _paint_and_wait(page)
    assert again["weights"] == sent["weights"]
