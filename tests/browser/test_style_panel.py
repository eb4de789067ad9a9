"""The style panel in a real browser against the real app: its controls are built from the painters'
parameter descriptions (a choice is a select, a log-scale size a logarithmic slider).

The fixtures (``live_server``, ``browser``, ``page``) are in this folder's conftest.py; the photo is small,
odd and not square.
"""

from __future__ import annotations

import math
import re

import pytest
from PIL import Image

PAINT_TIMEOUT_MS = 180_000
SERVER_TIMEOUT_MS = 60_000
MAX_SIZE = 64


def _expect():
    from playwright.sync_api import expect

    return expect


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    """coffee at 151 x 100 pixels."""
    from painter_synth import ODD_SHAPES
    from skimage import data

    height, width = ODD_SHAPES[0]
    path = tmp_path_factory.mktemp("photos") / "coffee.png"
    Image.fromarray(data.coffee()).resize((width, height)).save(path)
    return path


def _layered_parameters(page):
    """The layered painter's parameter descriptions, as the server gives them."""
    return {p["name"]: p for p in page.request.get("/api/v1/presets").json()["parameters"]}


def _open_photo(page, photo):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".preset").first).to_be_visible(timeout=SERVER_TIMEOUT_MS)
    page.set_input_files("#file-input", photo)
    expect(page.locator("#stage")).to_have_attribute("data-photo", "loaded", timeout=SERVER_TIMEOUT_MS)


def _paint(page):
    """Press Paint; the request sent and the finished painting resource."""
    expect = _expect()
    page.fill("#max-size-input", str(MAX_SIZE))
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/api/v1/paintings")) as info:
        page.get_by_role("button", name="Paint", exact=True).click()
    response = info.value
    assert response.status == 202, response.text()
    expect(page.locator("#job")).to_have_attribute("data-status", "done", timeout=PAINT_TIMEOUT_MS)
    painting = page.request.get(f"/api/v1/paintings/{response.json()['id']}").json()
    assert painting["status"] == "done", painting
    return response.request.post_data_json, painting


def _changed(sent):
    """The changed values a painting request carries: "params" (with the registry), or "style"."""
    return sent["params"] if "painter" in sent else sent["style"]


def _stored(painting):
    """The full parameters a painting resource reports."""
    parameters = painting["parameters"]
    return parameters["params"] if parameters.get("painter") else parameters["style"]


def _choice_parameter(parameters):
    return next(p for p in parameters.values() if p["choices"])


def test_a_choice_parameter_is_a_select_of_its_names(page, photo):
    expect = _expect()
    _open_photo(page, photo)
    choice = _choice_parameter(_layered_parameters(page))
    control = page.get_by_label(choice["label"], exact=True)
    assert control.evaluate("el => el.tagName") == "SELECT"
    options = control.locator("option")
    expect(options).to_have_text(choice["choices"])
    assert page.locator(f"[data-name={choice['name']}] input").count() == 0  # no slider, no number box

    # Pick the choice the preset does not use: it is sent (as its integer) and the painting has it.
    current = int(control.input_value())
    other = next(v for v in range(choice["min"], choice["max"] + 1) if v != current)
    control.select_option(label=choice["choices"][other - choice["min"]])
    expect(page.locator(f"[data-name={choice['name']}]")).to_have_class(re.compile(r"\bis-changed\b"))
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")
    sent, painting = _paint(page)
    assert _changed(sent) == {choice["name"]: other}
    assert _stored(painting)[choice["name"]] == other


def test_a_log_scale_parameter_has_a_logarithmic_slider(page):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".param").first).to_be_visible()
    logs = [p for p in _layered_parameters(page).values() if p["scale"] == "log"]
    assert logs, "the layered painter has a log-scale parameter"
    assert any(p["min"] == 0 for p in logs), "a log-scale length starting at 0"
    for closed in (".param-group:not([open]) > summary", ".param-advanced:not([open]) > summary"):
        while page.locator(closed).count():             # every group open, the advanced parts too
            page.locator(closed).first.click()
    for param in logs:
        slider = page.get_by_role("slider", name=param["label"], exact=True)
        number = page.get_by_label(f"{param['label']}, exact value")
        expect(slider).to_have_attribute("data-scale", "log")
        # Halfway along the slider is the geometric mean of the range, not the arithmetic one (of the
        # range shifted by 1 for an integer range from 0, by a thousandth of it for a real one).
        slider.evaluate("r => { r.value = String(Number(r.max) / 2);"
                        " r.dispatchEvent(new Event('input', {bubbles: true})); }")
        middle = float(number.input_value())
        if param["min"] > 0:
            expected = math.sqrt(param["min"] * param["max"])
        else:
            offset = 1 if param["integer"] else (param["max"] - param["min"]) / 1000
            expected = math.sqrt(offset * (param["max"] - param["min"] + offset)) + param["min"] - offset
        assert middle == pytest.approx(round(expected) if param["integer"] else expected, rel=0.02), param
        assert middle < (param["min"] + param["max"]) / 4
        slider.focus()
        page.keyboard.press("End")
        assert float(number.input_value()) == pytest.approx(param["max"])
        page.keyboard.press("Home")
        assert float(number.input_value()) == pytest.approx(param["min"])
        # Every arrow key press moves the value, and always the same way.
        seen = [float(number.input_value())]
        for _ in range(5):
            page.keyboard.press("ArrowRight")
            seen.append(float(number.input_value()))
        assert all(b > a for a, b in zip(seen, seen[1:])), seen
        if param["unit"]:
            expect(page.locator(f"[data-name={param['name']}] .unit")).to_have_text(param["unit"])
            expect(slider).to_have_attribute("aria-valuetext", re.compile(f"{re.escape(param['unit'])}$"))
        # The help is the tooltip of the label and the description of the slider.
        label = page.locator(f"[data-name={param['name']}] label")
        expect(label).to_have_attribute("title", param["help"])
        expect(slider).to_have_accessible_description(param["help"])


def _painters(page):
    """The registry as the server gives it, by name."""
    return {p["name"]: p for p in page.request.get("/api/v1/painters").json()["painters"]}


def _shown_parameters(page):
    return page.locator(".param").evaluate_all("rows => rows.map((r) => r.dataset.name)")


def test_the_segmentation_painter_has_its_own_controls_and_paints_a_changed_p4(page, photo):
    expect = _expect()
    _open_photo(page, photo)
    painters = _painters(page)
    layered, segmentation = painters["layered"], painters["segmentation"]
    picker = page.get_by_label("Painter", exact=True)
    expect(picker.locator("option")).to_have_text([p["label"] for p in painters.values()])
    # Every parameter, basic ones first in each group, then its advanced ones.
    assert sorted(_shown_parameters(page)) == sorted(p["name"] for p in layered["parameters"])

    # Its eight parameters p1..p8 and nothing of the layered painter's; its description; its presets.
    picker.select_option(label=segmentation["label"])
    expect(page.locator(".param")).to_have_count(len(segmentation["parameters"]))
    shown = _shown_parameters(page)
    assert sorted(shown) == sorted(p["name"] for p in segmentation["parameters"]) and len(shown) == 8
    assert not set(shown) & {p["name"] for p in layered["parameters"]}
    expect(page.locator("#painter-description")).to_contain_text(segmentation["description"][:40])
    expect(page.locator(".preset")).to_have_count(len(segmentation["presets"]))
    if not segmentation["presets"]:
        expect(page.locator("#preset-gallery")).to_contain_text("has no presets")

    # The panels it does not use say so and cannot be reached; the options it takes stay usable.
    for panel in ("regions", "field"):
        assert ("regions" if panel == "regions" else "field") not in segmentation["options"]
        note = page.locator(f"#{panel}-unused")
        expect(note).to_be_visible()
        expect(note).to_contain_text(f"{segmentation['label']} does not use")
        assert page.locator(f"#{panel}").evaluate("el => el.inert")
    expect(page.locator("#regions-card")).to_have_class(re.compile(r"\bis-unused\b"))
    for option, control in (("ordering", "#ordering-select"), ("lighting", "#lighting-input")):
        if option in segmentation["options"]:
            expect(page.locator(control)).to_be_enabled()
        else:
            expect(page.locator(control)).to_be_disabled()

    # p4 changed: the request names the painter and that one value, and the painting reports both.
    p4 = segmentation["parameters"][3]
    value = round(p4["min"] + 0.8 * (p4["max"] - p4["min"]), 2)
    assert value != p4["default"]
    expect(page.locator(f"[data-name={p4['name']}]")).to_be_visible()  # a painter of few parameters shows all
    page.get_by_label(f"{p4['label']}, exact value").fill(str(value))
    page.keyboard.press("Tab")
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")
    page.fill("#seed-input", "5")
    sent, painting = _paint(page)
    assert sent["painter"] == "segmentation" and sent["params"] == {p4["name"]: value}
    assert not {"style", "regions", "elements", "zero_field_regions"} & set(sent)
    assert painting["parameters"]["painter"] == "segmentation"
    assert painting["parameters"]["params"][p4["name"]] == pytest.approx(value)
    expect(page.locator("#result-image")).to_be_visible()
    expect(page.locator(".history-item").first).to_contain_text(segmentation["label"])

    # Back to the layered painter: its controls and panels return.
    picker.select_option(label=layered["label"])
    expect(page.locator(".param")).to_have_count(len(layered["parameters"]))
    expect(page.locator("#regions-unused")).to_be_hidden()
    assert not page.locator("#regions").evaluate("el => el.inert")
    expect(page.locator("#regions-segment")).to_be_enabled()

    # "Use these settings" brings back the painter and the exact value of the painting shown.
    page.get_by_role("button", name="Use these settings").click()
    expect(picker).to_have_value("segmentation")
    expect(page.get_by_label(f"{p4['label']}, exact value")).to_have_value(str(value))
    expect(page.locator("#seed-input")).to_have_value("5")
    expect(page.locator("#params-summary")).to_contain_text("1 value differs")


def test_without_the_registry_the_studio_offers_the_layered_painter(page, console, photo):
    """A server without GET /api/v1/painters (404): the layered painter built from GET /api/v1/presets,
    painted with that server's request shape (preset and style)."""
    expect = _expect()
    console.allow_refused("/api/v1/painters")
    page.route("**/api/v1/painters", lambda route: route.fulfill(
        status=404, content_type="application/json",
        body='{"error": {"code": "not_found", "message": "Not found."}}'))
    _open_photo(page, photo)
    presets = page.request.get("/api/v1/presets").json()
    expect(page.locator(".preset")).to_have_count(len(presets["presets"]))
    expect(page.get_by_label("Painter", exact=True).locator("option")).to_have_count(1)
    assert sorted(_shown_parameters(page)) == sorted(p["name"] for p in presets["parameters"])
    expect(page.locator("#regions-unused")).to_be_hidden()
    spaces = page.locator("#evolve-space option").evaluate_all("os => os.map((o) => o.value)")
    assert spaces[0] == "segmentation" and set(spaces[1:]) == {p["name"] for p in presets["presets"]}

    choice = _choice_parameter({p["name"]: p for p in presets["parameters"]})
    control = page.get_by_label(choice["label"], exact=True)
    other = next(v for v in range(choice["min"], choice["max"] + 1) if v != int(control.input_value()))
    control.select_option(str(other))
    sent, painting = _paint(page)
    assert "painter" not in sent and "params" not in sent
    assert sent["preset"] and sent["style"] == {choice["name"]: other}
    assert painting["parameters"]["style"][choice["name"]] == other


def test_a_painter_without_an_option_disables_it_and_does_not_send_it(page, photo):
    """Nothing in the studio knows which painter takes what: a painter whose registry entry takes no stroke
    order and no lighting (here the segmentation painter with those options taken away) gets both
    controls disabled with a note, and its paintings are requested without them."""
    import json

    expect = _expect()

    def without_options(route):
        document = route.fetch().json()
        for painter in document["painters"]:
            if painter["name"] == "segmentation":
                painter["options"] = [o for o in painter["options"] if o not in ("ordering", "lighting")]
        route.fulfill(status=200, content_type="application/json", body=json.dumps(document))

    page.route("**/api/v1/painters", without_options)
    _open_photo(page, photo)
    segmentation = _painters(page)["segmentation"]
    page.get_by_label("Painter", exact=True).select_option("segmentation")
    for control, help_id, text in (("#ordering-select", "#ordering-help", "does not use a stroke order"),
                                   ("#lighting-input", "#lighting-help", "does not light its paint")):
        expect(page.locator(control)).to_be_disabled()
        expect(page.locator(help_id)).to_have_text(f"{segmentation['label']} {text}.")
    sent, _ = _paint(page)
    assert sent["painter"] == "segmentation"
    assert not {"ordering", "lighting"} & set(sent)

    # The layered painter takes both again, with their own help.
    page.get_by_label("Painter", exact=True).select_option("layered")
    expect(page.locator("#ordering-select")).to_be_enabled()
    expect(page.locator("#lighting-input")).to_be_enabled()
    expect(page.locator("#ordering-help")).not_to_contain_text("does not")
