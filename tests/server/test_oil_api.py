"""The oil painter (issue 12) through the HTTP API, with a real worker: a
painting by ``"painter": "oil"`` downloaded as PNG, SVG and stroke JSON, its
bad parameters refused, and an interactive evolution over its parameters."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from serverkit import assert_json_error, start_painting, upload_ok, wait_for


def _pixels(data):
    from painter.imageio import load_image

    return load_image(data)


@pytest.fixture(params=ODD_SHAPES, ids=shape_id)
def odd_image(request, client, photo_png_at):
    return upload_ok(client, photo_png_at(request.param)), request.param


def test_an_oil_painting_downloads_as_png_svg_and_json(client, odd_image):
    from painter.painters.registry import paint_with

    image, (height, width) = odd_image
    listed = client.get("/api/v1/painters/oil").get_json()
    assert listed["default_preset"] == "oil" and listed["defaults"]["k"] == 10
    assert {"oil", "oil-abstract"} <= {p["name"] for p in listed["presets"]}
    job = start_painting(client, image["id"], painter="oil", preset="oil-abstract",
                         params={"max_colours": 3}, seed=9, max_size=512)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    parameters = done["parameters"]
    assert parameters["painter"] == "oil" and parameters["preset"] == "oil-abstract"
    assert parameters["params"]["k"] == 18 and parameters["params"]["max_colours"] == 3
    assert (done["width"], done["height"]) == (width, height) and done["stroke_count"] > 0

    photo = _pixels(client.get(image["content_url"]).data)
    expected = paint_with("oil", photo, parameters["params"], seed=9)
    png = client.get(done["links"]["png"])
    assert png.status_code == 200 and png.mimetype == "image/png"
    assert np.array_equal(_pixels(png.data), _pixels(expected.to_png()))
    svg = client.get(done["links"]["svg"])
    assert svg.status_code == 200 and svg.mimetype == "image/svg+xml"
    text = svg.data.decode()
    assert text == expected.to_svg()
    assert "<image" not in text and text.count("<path") > done["stroke_count"]
    strokes = client.get(done["links"]["strokes"])
    assert strokes.status_code == 200
    doc = json.loads(strokes.data)
    assert (doc["width"], doc["height"]) == (width, height)
    assert len(doc["strokes"]) == done["stroke_count"] == len(expected.strokes)
    assert {s["layer"] for s in doc["strokes"]} == {0, 1}


@pytest.mark.parametrize("body, status, field", [
    ({"params": {"k": 0}}, 422, "params.k"),
    ({"params": {"k": -1}}, 422, "params.k"),
    ({"params": {"k": "ten"}}, 400, "params.k"),
    ({"params": {"max_colours": 2.5}}, 400, "params.max_colours"),
    ({"params": {"cells": 20000}}, 422, "params.cells"),
    ({"preset": "van-gogh"}, 422, "preset"),
    ({"ordering": "random"}, 400, "ordering"),
    ({"lighting": False}, 400, "lighting"),
    # More rectangles than the painted image has pixels (40 x 27 at max_size 40).
    ({"params": {"cells": 5000}, "max_size": 40}, 422, "params.cells"),
])
def test_bad_oil_requests_are_4xx_naming_the_field(client, photo_png_at, body, status, field):
    image = upload_ok(client, photo_png_at((100, 151)))
    response = client.post("/api/v1/paintings",
                           json={"image_id": image["id"], "painter": "oil", **body})
    assert_json_error(response, status, field=field)


def test_an_evolution_over_the_oil_parameters(client, photo_png_at):
    image = upload_ok(client, photo_png_at((64, 97), "astronaut"))
    response = client.post("/api/v1/evolutions", json={"image_id": image["id"],
                                                       "painter": "oil", "preset": "oil",
                                                       "seed": 3})
    assert response.status_code == 201, response.get_data(as_text=True)
    evo = response.get_json()
    assert (evo["painter"], evo["space"]) == ("oil", "oil:oil")
    assert "k" in evo["parameter_names"] and "max_colours" in evo["parameter_names"]

    def ready(evo):
        deadline = time.monotonic() + 120
        while evo["status"] == "rendering" and time.monotonic() < deadline:
            time.sleep(0.05)
            evo = client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
        assert evo["status"] == "ready", evo
        return evo

    evo = ready(evo)
    ks = [c["params"]["k"] for c in evo["candidates"]]
    assert all(c["painter"] == "oil" for c in evo["candidates"]) and len(set(ks)) > 1
    previews = [_pixels(client.get(c["image_url"]).data) for c in evo["candidates"][:2]]
    assert previews[0].shape == (64, 97, 3) and not np.array_equal(*previews)
    rated = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                        json={"candidate_id": evo["candidates"][1]["id"], "score": 0.9})
    assert rated.status_code == 200, rated.get_data(as_text=True)
    evo = ready(rated.get_json())
    chosen = evo["candidates"][0]
    finish = client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                         json={"candidate_id": chosen["id"], "max_size": 128})
    assert finish.status_code == 202, finish.get_data(as_text=True)
    done = wait_for(client, finish.get_json()["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["painter"] == "oil"
    assert done["parameters"]["params"] == chosen["params"]
