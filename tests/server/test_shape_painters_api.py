"""The stippling and mosaic painters through the HTTP API: paintings whose SVG
is their dots or tiles (one element each) and whose JSON is their shape list,
bad parameters as 4xx naming the field, and interactive searches over them."""

from __future__ import annotations

import json
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

SVG = "{http://www.w3.org/2000/svg}"
#: painter -> (params far from its defaults, the SVG element of one mark)
CASES = {"stippling": ({"dots": 900, "method": "lloyd", "size_variation": 1.0,
                        "dot_radius": 4.0}, "circle"),
         "mosaic": ({"tile_size": 24.0, "grout_width": 3.0, "grout_red": 0.1,
                     "region_borders": "on"}, "polygon")}


def _pixels(data):
    from painter.imageio import load_image

    return load_image(data)


@pytest.fixture(params=ODD_SHAPES, ids=shape_id)
def odd_image(request, client, photo_png_at):
    return upload_ok(client, photo_png_at(request.param)), request.param


@pytest.mark.parametrize("name", list(CASES))
def test_a_painting_of_shapes_downloads_as_vector_svg_and_shape_json(client, odd_image, name):
    from painter.painters.registry import paint_with

    image, (height, width) = odd_image
    params, element = CASES[name]
    job = start_painting(client, image["id"], painter=name, params=params, seed=6,
                         max_size=512)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["painter"] == name
    assert done["parameters"]["ordering"] is None and done["parameters"]["lighting"] is None
    assert (done["width"], done["height"]) == (width, height)
    photo = _pixels(client.get(image["content_url"]).data)
    expected = paint_with(name, photo, done["parameters"]["params"], seed=6)
    assert np.array_equal(_pixels(client.get(done["links"]["png"]).data),
                          _pixels(expected.to_png()))
    svg = client.get(done["links"]["svg"])
    assert svg.status_code == 200 and svg.mimetype == "image/svg+xml"
    assert svg.data.decode() == expected.to_svg()
    root = ET.fromstring(svg.data)
    marks = root.findall(f".//{SVG}{element}")
    assert len(marks) == done["stroke_count"] == expected.stroke_count > 10
    assert root.find(f".//{SVG}image") is None           # vector, not an embedded PNG
    shapes = json.loads(client.get(done["links"]["strokes"]).data)
    assert shapes["format"] == "painterly.shapes"
    assert len(shapes["shapes"]) == len(marks)
    assert {s["type"] for s in shapes["shapes"]} == {element}


@pytest.mark.parametrize("name, params, status, field", [
    ("stippling", {"dots": 1}, 422, "params.dots"),
    ("stippling", {"method": "voronoi"}, 422, "params.method"),
    ("stippling", {"gamma": "high"}, 400, "params.gamma"),
    ("mosaic", {"tile_size": 100}, 422, "params.tile_size"),
    ("mosaic", {"grout_blue": -1}, 422, "params.grout_blue"),
    ("mosaic", {"region_borders": True}, 400, "params.region_borders"),
    ("mosaic", {"tiles": 3}, 400, "params.tiles"),
])
def test_bad_parameters_are_4xx_naming_the_field(bare_client, astronaut_png, name, params,
                                                 status, field):
    image = upload_ok(bare_client, astronaut_png)["id"]
    response = bare_client.post("/api/v1/paintings",
                                json={"image_id": image, "painter": name, "params": params})
    assert_json_error(response, status, field=field)
    for option, value in (("ordering", "random"), ("lighting", False)):
        response = bare_client.post("/api/v1/paintings", json={"image_id": image,
                                                               "painter": name, option: value})
        assert_json_error(response, 400, field=option)


@pytest.mark.parametrize("name, preset", [("stippling", "deussen"), ("mosaic", "bold-tiles")])
def test_an_evolution_over_the_painter_renders_and_finishes(client, astronaut_png, name,
                                                            preset):
    image = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/evolutions", json={"image_id": image["id"], "painter": name,
                                                       "preset": preset, "seed": 2})
    assert response.status_code == 201, response.get_data(as_text=True)
    evo = response.get_json()
    assert evo["painter"] == name and all(c["painter"] == name for c in evo["candidates"])
    deadline = time.monotonic() + 180
    while evo["status"] == "rendering" and time.monotonic() < deadline:
        time.sleep(0.1)
        evo = client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
    assert evo["status"] == "ready", evo
    previews = {client.get(c["image_url"]).data for c in evo["candidates"][:3]}
    assert len(previews) == 3
    chosen = evo["candidates"][1]
    finish = client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                         json={"candidate_id": chosen["id"]})
    assert finish.status_code == 202, finish.get_data(as_text=True)
    done = wait_for(client, finish.get_json()["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["params"] == chosen["params"] and done["stroke_count"] > 0
