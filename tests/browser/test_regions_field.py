"""The Regions and Field panels in a real browser against the real app.

* A polygon region drawn by clicking its corners on the canvas gets its own style (a pointillist preset with
  the saturation turned down) while the rest of the photo keeps another; the painting request carries
  "regions" and the painted polygon is measurably less saturated than the same area of a single-style
  painting with the same seed, while the outside stays comparable.
* A center element placed by clicking and then dragged: the field preview follows (its image changes) and
  the painting request carries the moved element's coordinates.

The fixtures are in this folder's conftest.py. Screenshots for people to look at: /tmp/regions.png (a selected region) and
/tmp/field.png (a placed element with the field preview).
"""

from __future__ import annotations

import hashlib
import re
import time

import numpy as np
import pytest
from PIL import Image
from skimage import color

SCREENSHOT = "/tmp/regions.png"
FIELD_SCREENSHOT = "/tmp/field.png"
PAINT_TIMEOUT_MS = 180_000
SERVER_TIMEOUT_MS = 60_000
MAX_SIZE = 128
SEED = 11
PHOTO = 512  # the astronaut is 512 x 512
INSIDE_PRESET = "kagaya-pointillism"
OUTSIDE_PRESET = "impressionist"
SATURATION_SHIFT = -0.9
# The polygon covers the orange suit at the bottom left: the most saturated part of the photo.
POLYGON = [(40, 270), (300, 270), (300, 490), (40, 490)]
DATA_URL = re.compile("^data:image/png;base64,")

def _expect():
    from playwright.sync_api import expect

    return expect


def _open_photo(page, astronaut_png):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible()
    page.set_input_files("#file-input", astronaut_png)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#regions-segment")).to_be_enabled()


def _screen(page, x, y, size=(PHOTO, PHOTO)):
    """Page coordinates of image pixel (x, y) in the fitted view (geometry.fitView, margin 16) of a photo
    `size` = (width, height) pixels."""
    width, height = size
    box = page.locator("#stage").bounding_box()
    scale = min(1.0, (box["width"] - 32) / width, (box["height"] - 32) / height)
    offset_x = (box["width"] - width * scale) / 2
    offset_y = (box["height"] - height * scale) / 2
    return box["x"] + offset_x + x * scale, box["y"] + offset_y + y * scale


def _pixel_shown(page, x, y):
    """Move the pointer over image pixel (x, y) and read the pixel the page says is under it."""
    page.mouse.move(*_screen(page, x, y))
    text = page.locator("#stage-hint").inner_text()
    return tuple(int(v) for v in text.replace("x", "").replace("y", "").split(","))


def _paint_and_wait(page):
    expect = _expect()
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/api/v1/paintings")) as info:
        page.get_by_role("button", name="Paint", exact=True).click()
    response = info.value
    assert response.status == 202, response.text()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    return response.request.post_data_json, response.json()


def _painting_pixels(page, url):
    response = page.request.get(url)
    assert response.status == 200
    from io import BytesIO

    with Image.open(BytesIO(response.body())) as png:
        return np.asarray(png.convert("RGB"), dtype=np.float32) / 255.0


def _single_style_painting(page, image_id):
    """The same photo, seed and size painted in the outside preset only, through the API."""
    response = page.request.post("/api/v1/paintings", data={
        "image_id": image_id, "preset": OUTSIDE_PRESET, "seed": SEED, "max_size": MAX_SIZE})
    assert response.status == 202, response.text()
    painting = response.json()
    deadline = time.monotonic() + PAINT_TIMEOUT_MS / 1000
    while painting["status"] not in ("done", "failed", "cancelled"):
        assert time.monotonic() < deadline, "the single-style painting did not finish"
        time.sleep(0.3)
        painting = page.request.get(f"/api/v1/paintings/{painting['id']}").json()
    assert painting["status"] == "done", painting
    return _painting_pixels(page, painting["links"]["png"])


def _polygon_masks(size):
    """Inside and outside masks of POLYGON at painting size, each shrunk by a margin off the boundary."""
    scale = size / PHOTO
    x0, y0 = POLYGON[0]
    x1, y1 = POLYGON[2]
    rows, cols = np.mgrid[0:size, 0:size]
    margin = 4
    inside = ((cols >= x0 * scale + margin) & (cols <= x1 * scale - margin)
              & (rows >= y0 * scale + margin) & (rows <= y1 * scale - margin))
    grown = ((cols >= x0 * scale - margin) & (cols <= x1 * scale + margin)
             & (rows >= y0 * scale - margin) & (rows <= y1 * scale + margin))
    return inside, ~grown


def _saturation(pixels, mask):
    return float(color.rgb2hsv(pixels)[..., 1][mask].mean())


def test_polygon_region_gets_its_own_style(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    shown = _pixel_shown(page, *POLYGON[0])
    assert abs(shown[0] - POLYGON[0][0]) <= 1 and abs(shown[1] - POLYGON[0][1]) <= 1, shown

    # Draw the polygon by clicking its corners and the first one again to close it.
    page.get_by_role("button", name="Polygon", exact=True).click()
    for x, y in [*POLYGON, POLYGON[0]]:
        page.mouse.click(*_screen(page, x, y))
    stage = page.locator("#stage")
    expect(stage).to_have_attribute("data-regions", "2", timeout=SERVER_TIMEOUT_MS)
    items = page.locator(".region-item")
    expect(items).to_have_count(2)

    # Select the polygon by clicking inside it, give it the pointillist preset and less saturation.
    page.get_by_role("button", name="Select", exact=True).click()
    page.mouse.click(*_screen(page, 170, 380))
    selected = page.locator(".region-button[aria-pressed=true]")
    expect(selected).to_have_count(1)
    expect(selected).to_contain_text("Region 1")
    page.locator(f".preset[data-preset={INSIDE_PRESET}]").click()
    colour = page.locator(".param-group[data-group=colour] > summary")
    colour.click()
    page.locator(".param-group[data-group=colour] .param-advanced > summary").click()
    page.get_by_label("Saturation shift, exact value").fill(str(SATURATION_SHIFT))
    page.keyboard.press("Tab")
    expect(selected).to_contain_text(f"{INSIDE_PRESET} + 1 edit")
    expect(page.locator("#params-summary")).to_contain_text("Region 1:")

    # The rest of the photo (the background region) gets the other preset.
    page.mouse.click(*_screen(page, 420, 60))
    expect(page.locator(".region-button[aria-pressed=true]")).to_contain_text("background")
    page.locator(f".preset[data-preset={OUTSIDE_PRESET}]").click()
    expect(page.locator(".region-button[aria-pressed=true]")).to_contain_text(OUTSIDE_PRESET)
    # Back in the polygon, the controls show its own style again.
    page.mouse.click(*_screen(page, 170, 380))
    expect(page.locator(f".preset[data-preset={INSIDE_PRESET}] input")).to_be_checked()
    expect(page.get_by_label("Saturation shift, exact value")).to_have_value(str(SATURATION_SHIFT))
    page.screenshot(path=SCREENSHOT)

    page.fill("#max-size-input", str(MAX_SIZE))
    page.fill("#seed-input", str(SEED))
    sent, created = _paint_and_wait(page)
    regions = sent["regions"]
    assert set(regions) == {"segmentation_id", "styles"}
    styles = regions["styles"]
    assert len(styles) == 2, styles
    inside_entry = next(s for s in styles.values() if s["preset"] == INSIDE_PRESET)
    outside_entry = next(s for s in styles.values() if s["preset"] == OUTSIDE_PRESET)
    assert inside_entry["style"] == {"shift_saturation": SATURATION_SHIFT}
    assert "style" not in outside_entry

    expect(page.locator("#result-image")).to_be_visible()
    painting = page.request.get(f"/api/v1/paintings/{created['id']}").json()
    regional = _painting_pixels(page, painting["links"]["png"])
    single = _single_style_painting(page, sent["image_id"])
    assert regional.shape == single.shape == (MAX_SIZE, MAX_SIZE, 3)
    inside, outside = _polygon_masks(MAX_SIZE)
    regional_in, single_in = _saturation(regional, inside), _saturation(single, inside)
    regional_out, single_out = _saturation(regional, outside), _saturation(single, outside)
    # Inside: desaturated by the region's style; outside: the same preset in both, so comparable.
    assert regional_in < 0.5 * single_in, (regional_in, single_in)
    assert abs(regional_out - single_out) < 0.3 * single_out, (regional_out, single_out)


def _preview_digest(page):
    src = page.locator("#field-preview-image").get_attribute("src") or ""
    return hashlib.sha256(src.encode()).hexdigest() if src else ""


def _element_position(page):
    """The selected element's position as the inspector shows it."""
    return (float(page.locator("#element-x").input_value()), float(page.locator("#element-y").input_value()))


def test_center_element_is_placed_dragged_and_painted(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    preview = page.locator("#field-preview-image")

    palette = page.locator(".palette-button[data-kind=center]")
    expect(palette).to_have_attribute("aria-label", "Center: Lines circle around the point. Place on the photo")
    palette.click()
    expect(palette).to_have_attribute("aria-pressed", "true")
    page.mouse.click(*_screen(page, 256, 300))
    expect(page.locator("#stage")).to_have_attribute("data-field-elements", "1")
    expect(palette).to_have_attribute("aria-pressed", "false")
    expect(page.locator(".element-button")).to_have_text(re.compile(r"^Center at \d+, \d+$"))
    assert _element_position(page) == pytest.approx((256, 300), abs=1.5)
    expect(preview).to_have_attribute("src", DATA_URL, timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#field-preview-info")).to_contain_text("degenerate", timeout=SERVER_TIMEOUT_MS)
    first = _preview_digest(page)
    assert first

    # Drag it by its centre to a new place: the preview follows. (A notice closing by itself mid-drag would
    # move the canvas under the pointer: let the upload's notice go first.)
    expect(page.locator("#notice")).not_to_have_attribute("data-kind", re.compile("."),
                                                          timeout=SERVER_TIMEOUT_MS)
    page.mouse.move(*_screen(page, 256, 300))
    page.mouse.down()
    page.mouse.move(*_screen(page, 180, 200), steps=8)
    page.mouse.up()
    expect(page.locator(".element-button")).not_to_have_text(re.compile(r"^Center at 25\d, 30\d$"))
    assert _element_position(page) == pytest.approx((180, 200), abs=1.5)
    expect(preview).to_have_attribute("src", DATA_URL, timeout=SERVER_TIMEOUT_MS)
    deadline = time.monotonic() + SERVER_TIMEOUT_MS / 1000
    while _preview_digest(page) == first:
        assert time.monotonic() < deadline, "the field preview did not change after the drag"
        time.sleep(0.1)

    page.locator("#field-card").scroll_into_view_if_needed()
    page.screenshot(path=FIELD_SCREENSHOT)

    # Only the element orients the strokes: the zero field over the whole photo (region 0 without regions).
    moved = _preview_digest(page)
    page.get_by_label("Zero field in the whole photo").check()
    deadline = time.monotonic() + SERVER_TIMEOUT_MS / 1000
    while _preview_digest(page) == moved:
        assert time.monotonic() < deadline, "the field preview did not follow the zero-field toggle"
        time.sleep(0.1)

    page.fill("#max-size-input", str(MAX_SIZE))
    page.fill("#seed-input", str(SEED))
    sent, _ = _paint_and_wait(page)
    (element,) = sent["elements"]
    assert element["kind"] == "center"
    assert (element["x"], element["y"]) == pytest.approx(_element_position(page), abs=0.01)
    assert (element["x"], element["y"]) == pytest.approx((180, 200), abs=1.5)
    assert element["radius"] > 0 and "regions" not in sent
    assert sent["zero_field_regions"] == [0]
    expect(page.locator("#result-image")).to_be_visible()

    # Delete from the keyboard removes the selected element.
    page.locator("#stage").focus()
    page.keyboard.press("Delete")
    expect(page.locator("#stage")).to_have_attribute("data-field-elements", "0")


def test_auto_segment_merge_map_and_a_refused_region_style(page, console, astronaut_png):
    expect = _expect()
    console.allow_refused("/style-map")  # the map of the refused region style
    console.allow_refused("/api/v1/paintings")
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")

    page.get_by_label("Method").select_option("slic")
    granularity = page.get_by_role("slider", name="Granularity")
    granularity.focus()
    for _ in range(4):
        page.keyboard.press("ArrowLeft")
    expect(granularity).to_have_attribute("aria-valuetext", "0.30")
    page.get_by_role("button", name="Segment", exact=True).click()
    expect(stage).to_have_attribute("data-regions", re.compile(r"^\d+$"), timeout=SERVER_TIMEOUT_MS)
    count = int(stage.get_attribute("data-regions"))
    assert count >= 3
    buttons = page.locator(".region-button")
    expect(buttons).to_have_count(count)

    # Two regions chosen in the list (the second with Shift) merge into one.
    buttons.nth(0).click()
    buttons.nth(1).click(modifiers=["Shift"])
    expect(page.locator(".region-button[aria-pressed=true]")).to_have_count(2)
    page.get_by_role("button", name="Merge selected").click()
    expect(stage).to_have_attribute("data-regions", str(count - 1), timeout=SERVER_TIMEOUT_MS)
    expect(page.locator(".region-button[aria-pressed=true]")).to_have_count(1)

    # From the keyboard: choose the second region and give it a preset.
    buttons.nth(1).focus()
    page.keyboard.press("Enter")
    expect(buttons.nth(1)).to_have_attribute("aria-pressed", "true")
    page.locator(".preset[data-preset=expressionist]").click()  # min_length 10
    expect(buttons.nth(1)).to_contain_text("expressionist")

    # The propagated map of a parameter shows over the photo.
    page.get_by_label("Parameter shown on the map").select_option("max_length")
    page.get_by_label("Show propagated map of").check()
    expect(stage).to_have_attribute("data-style-map", "max_length", timeout=SERVER_TIMEOUT_MS)
    expect(page.locator("#regions-map-legend")).to_contain_text("Maximum length")

    # A region value the server refuses (each in range, but min_length > max_length together): the map
    # says so first, then the painting request.
    page.get_by_label("Maximum length, exact value").fill("2")
    page.keyboard.press("Tab")
    expect(buttons.nth(1)).to_contain_text("+ 1 edit")
    notice = page.locator("#notice")
    expect(page.locator("#notice-text")).to_contain_text("The map of max_length could not be shown",
                                                         timeout=SERVER_TIMEOUT_MS)
    expect(notice).to_have_attribute("data-kind", "error")

    buttons.nth(0).click()  # the refusal selects the region it is about again
    page.fill("#max-size-input", str(MAX_SIZE))
    page.get_by_role("button", name="Paint", exact=True).click()
    expect(page.locator("#notice-text")).to_contain_text("could not be started", timeout=SERVER_TIMEOUT_MS)
    expect(notice).to_have_attribute("data-kind", "error")
    expect(page.locator("#notice-text")).to_contain_text("length")
    expect(buttons.nth(1)).to_have_attribute("aria-pressed", "true")
    expect(page.locator("[data-name=min_length] .param-message")).to_contain_text("length")
    refusal = page.locator("#notice-text").inner_text()

    # The map of the same refused style fails again after the painting's refusal: the map says so by
    # itself, and the painting's refusal (which names the parameter) stays in the notice.
    with page.expect_response(lambda r: r.url.endswith("/style-map")) as answer:
        page.get_by_label("Parameter shown on the map").select_option("min_length")
    assert answer.value.status == 422, answer.value.text()
    legend = page.locator("#regions-map-legend")
    expect(legend).to_contain_text("The map of min_length could not be shown")
    expect(legend).to_have_class(re.compile(r"\bis-error\b"))
    expect(page.locator("#notice-text")).to_have_text(refusal)
    expect(notice).to_have_attribute("data-kind", "error")


def _drag(page, points, size=(PHOTO, PHOTO)):
    page.mouse.move(*_screen(page, *points[0], size))
    page.mouse.down()
    for point in points[1:]:
        page.mouse.move(*_screen(page, *point, size), steps=3)
    page.mouse.up()


def _areas_after(page, action):
    """Run `action` and return {region name: area} of the segmentation the server answers with."""
    with page.expect_response(lambda r: "/segmentations" in r.url
                              and r.request.method in ("POST", "PUT")) as info:
        action()
    response = info.value
    assert response.status in (200, 201), response.text()
    return {r["name"]: r["area"] for r in response.json()["regions"]}


def test_lasso_brush_eraser_undo_and_keyboard_polygon(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")
    circle = [(150 + 50 * np.cos(t), 150 + 50 * np.sin(t)) for t in np.linspace(0, 2 * np.pi, 24)]

    page.get_by_role("button", name="Lasso", exact=True).click()
    lasso = _areas_after(page, lambda: _drag(page, circle))
    assert set(lasso) == {"background", "Region 1"}
    assert abs(lasso["Region 1"] - np.pi * 50 ** 2) < 0.1 * np.pi * 50 ** 2
    expect(stage).to_have_attribute("data-regions", "2")

    # The brush paints onto the selected region; the eraser gives pixels back to the background.
    page.get_by_role("button", name="Select", exact=True).click()
    page.mouse.click(*_screen(page, 150, 150))
    expect(page.locator(".region-button[aria-pressed=true]")).to_contain_text("Region 1")
    page.get_by_role("button", name="Brush", exact=True).click()
    brushed = _areas_after(page, lambda: _drag(page, [(300, 300), (350, 300), (400, 300)]))
    assert set(brushed) == {"background", "Region 1"}
    assert brushed["Region 1"] > lasso["Region 1"] + 1000
    page.get_by_role("button", name="Eraser", exact=True).click()
    erased = _areas_after(page, lambda: _drag(page, [(100, 150), (150, 150), (200, 150)]))
    assert erased["Region 1"] < brushed["Region 1"] - 1000

    undone = _areas_after(page, lambda: page.get_by_role("button", name="Undo shape").click())
    assert undone == brushed

    # A polygon from clicks, closed with Enter; Escape drops a polygon being drawn.
    page.get_by_role("button", name="Polygon", exact=True).click()
    for point in [(350, 60), (470, 60), (470, 200)]:
        page.mouse.click(*_screen(page, *point))
    closed = _areas_after(page, lambda: page.keyboard.press("Enter"))
    assert set(closed) == {"background", "Region 1", "Region 2"}
    expect(stage).to_have_attribute("data-regions", "3")
    for point in [(20, 20), (60, 20)]:
        page.mouse.click(*_screen(page, *point))
    page.keyboard.press("Escape")
    page.get_by_role("button", name="Select", exact=True).click()
    expect(page.locator(".region-item")).to_have_count(3)


def test_style_cleared_map_parameter_backspace_and_remove_all(page, astronaut_png):
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")
    show_map = page.get_by_label("Show propagated map of")

    page.get_by_label("Method").select_option("slic")
    page.get_by_role("button", name="Segment", exact=True).click()
    expect(stage).to_have_attribute("data-regions", re.compile(r"^\d+$"), timeout=SERVER_TIMEOUT_MS)
    first = page.locator(".region-button").first
    name = first.locator(".region-name").inner_text()
    expect(show_map).to_be_disabled()

    # A style given and taken back with the region's ×; focus stays on the region.
    first.click()
    page.locator(".preset[data-preset=expressionist]").click()
    expect(first).to_contain_text("expressionist")
    expect(show_map).to_be_enabled()
    page.get_by_role("button", name=f"Remove the style of {name}").click()
    expect(first).to_contain_text("style from its neighbours")
    expect(page.get_by_role("button", name=f"Remove the style of {name}")).to_have_count(0)
    expect(page.locator(".region-button").first).to_be_focused()
    expect(show_map).to_be_disabled()

    # The map follows the parameter chosen; hiding the region colours leaves it alone.
    page.locator(".region-button").first.click()
    page.locator(".preset[data-preset=expressionist]").click()
    expect(page.locator(".region-button").first).to_contain_text("expressionist")
    show_map.check()
    shown = page.get_by_label("Parameter shown on the map").input_value()
    expect(stage).to_have_attribute("data-style-map", shown, timeout=SERVER_TIMEOUT_MS)
    page.get_by_label("Parameter shown on the map").select_option("max_length")
    expect(stage).to_have_attribute("data-style-map", "max_length", timeout=SERVER_TIMEOUT_MS)
    page.get_by_label("Show regions").uncheck()
    expect(page.locator("#regions-map-legend")).to_contain_text("Maximum length")

    # Remove regions: back to one style for the whole photo.
    page.get_by_role("button", name="Remove regions").click()
    expect(stage).not_to_have_attribute("data-regions", re.compile(".*"))
    expect(page.locator(".region-item")).to_have_count(0)
    expect(page.locator("#regions-summary")).to_contain_text("No regions")
    expect(show_map).to_be_disabled()
    expect(show_map).not_to_be_checked()
    expect(page.locator("#regions-map-legend")).to_have_text("")

    # Backspace takes the last corner of a polygon back before Enter closes it: a triangle is left.
    page.get_by_role("button", name="Polygon", exact=True).click()
    for point in [(100, 100), (300, 100), (300, 300), (100, 300)]:
        page.mouse.click(*_screen(page, *point))
    page.keyboard.press("Backspace")
    areas = _areas_after(page, lambda: page.keyboard.press("Enter"))
    assert set(areas) == {"background", "Region 1"}
    assert abs(areas["Region 1"] - 200 * 200 / 2) < 0.1 * 200 * 200 / 2, areas


def _circle(cx, cy, r):
    return [(cx + r * np.cos(t), cy + r * np.sin(t)) for t in np.linspace(0, 2 * np.pi, 24)]


@pytest.fixture(scope="module")
def coffee_png(tmp_path_factory):
    """A second photo, small, odd and not square (151 x 100)."""
    from painter_synth import ODD_SHAPES
    from skimage import data

    height, width = ODD_SHAPES[0]
    path = tmp_path_factory.mktemp("photos") / "coffee.png"
    Image.fromarray(data.coffee()).resize((width, height)).save(path)
    return path


class _Held:
    """Segmentation requests (POST or PUT) held back while `on`, to answer them late with `release`."""

    def __init__(self, page):
        self.on = False
        self.routes = []
        page.route("**/segmentations**", self._handle)

    def _handle(self, route):
        if self.on and route.request.method in ("POST", "PUT"):
            self.routes.append(route)
        else:
            route.continue_()

    def release(self, page):
        """Let the one held request through and wait for its answer to reach the page."""
        (route,) = self.routes
        self.routes.clear()
        self.on = False
        with page.expect_response(lambda r: r.request.url == route.request.url
                                  and r.request.method == route.request.method) as info:
            route.continue_()
        assert info.value.status in (200, 201), info.value.text()


@pytest.mark.parametrize("reset", ["new-photo", "remove-regions"])
def test_a_late_region_answer_does_not_land_after_a_reset(page, astronaut_png, coffee_png, reset):
    """A region answer that arrives after the panel was reset (a new photo, or Remove regions) is dropped:
    no old regions are drawn, and the next shape starts a new segmentation (a POST, answered 201) instead
    of being sent to the old one and refused."""
    expect = _expect()
    _open_photo(page, astronaut_png)
    stage = page.locator("#stage")
    held = _Held(page)
    page.get_by_role("button", name="Lasso", exact=True).click()
    size = (PHOTO, PHOTO)

    new_id = None

    def sent_late(draw):
        held.on = True
        with page.expect_request(lambda r: "/segmentations" in r.url and r.method in ("POST", "PUT")):
            draw()

    if reset == "new-photo":
        sent_late(lambda: _drag(page, _circle(150, 150, 50)))
        with page.expect_response(lambda r: r.url.endswith("/api/v1/images")
                                  and r.request.method == "POST") as upload:
            page.set_input_files("#file-input", coffee_png)
        new_id = upload.value.json()["id"]
        size = Image.open(coffee_png).size
        expect(page.locator("#photo-info")).to_contain_text(f"{size[0]} × {size[1]}", timeout=SERVER_TIMEOUT_MS)
        expect(stage).to_have_attribute("data-photo", "loaded")
    else:
        first = _areas_after(page, lambda: _drag(page, _circle(150, 150, 50)))
        assert set(first) == {"background", "Region 1"}
        expect(stage).to_have_attribute("data-regions", "2")
        sent_late(lambda: _drag(page, _circle(350, 350, 50)))
        page.get_by_role("button", name="Remove regions").click()
    expect(page.locator(".region-item")).to_have_count(0)
    assert held.routes, "the shape drawn before the reset was not sent"
    held.release(page)

    # The late answer changed nothing once the panel has handled it (it is busy until then): no regions,
    # and the next shape is a new segmentation of this photo.
    expect(page.locator("#regions")).not_to_have_class(re.compile(r"\bis-busy\b"), timeout=SERVER_TIMEOUT_MS)
    expect(page.locator(".region-item")).to_have_count(0)
    expect(stage).not_to_have_attribute("data-regions", re.compile(".*"))
    with page.expect_response(lambda r: "/segmentations" in r.url
                              and r.request.method in ("POST", "PUT")) as info:
        _drag(page, _circle(size[0] // 2, size[1] // 2, min(size) // 4), size)
    response = info.value
    assert (response.request.method, response.status) == ("POST", 201), response.text()
    if new_id:
        assert f"/images/{new_id}/segmentations" in response.url
    names = {r["name"] for r in response.json()["regions"]}
    assert len(names) == 2 and "background" in names
    expect(stage).to_have_attribute("data-segmentation", response.json()["id"], timeout=SERVER_TIMEOUT_MS)
    expect(page.locator(".region-item")).to_have_count(2)
    expect(page.locator("#notice")).not_to_have_attribute("data-kind", "error")
