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
    expect(page.locator(".preset").first).to_be_visible()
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
    assert sent["style"] == {choice["name"]: other}
    assert painting["parameters"]["style"][choice["name"]] == other


def test_a_log_scale_parameter_has_a_logarithmic_slider(page):
    expect = _expect()
    page.goto("/")
    expect(page.locator(".param").first).to_be_visible()
    logs = [p for p in _layered_parameters(page).values() if p["scale"] == "log"]
    assert logs, "the layered painter has a log-scale parameter"
    for param in logs:
        slider = page.get_by_role("slider", name=param["label"], exact=True)
        number = page.get_by_label(f"{param['label']}, exact value")
        expect(slider).to_have_attribute("data-scale", "log")
        # Halfway along the slider is the geometric mean of the range, not the arithmetic one.
        slider.evaluate("r => { r.value = String(Number(r.max) / 2);"
                        " r.dispatchEvent(new Event('input', {bubbles: true})); }")
        middle = float(number.input_value())
        assert middle == pytest.approx(math.sqrt(param["min"] * param["max"]), rel=0.02)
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
