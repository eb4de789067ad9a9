"""The Litwinowicz and streamline painters through the HTTP API (issue 13):
paintings on odd canvases that are the registry's paintings, the field
designer's elements steering the streamlines, interactive searches, and bad
parameters and options answered with 4xx errors naming the field."""

from __future__ import annotations

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from serverkit import (
    assert_json_error,
    base_config,
    start_painting,
    upload_ok,
    wait_for,
)

PREVIEW = 64


@pytest.fixture(scope="module")
def app(backend, tmp_path_factory, clean_env):
    """The module's app: small previews and population, so generations are quick."""
    from server import create_app
    from server.db import database

    app = create_app(base_config(EVOLVE_PREVIEW_SIZE=PREVIEW, EVOLVE_POPULATION=200,
                                 **backend.config()),
                     instance_path=tmp_path_factory.mktemp("instance"))
    yield app
    database(app).dispose()


def _pixels(data):
    from painter.imageio import load_image

    return load_image(data)


@pytest.fixture(params=ODD_SHAPES, ids=shape_id)
def odd_image(request, client, photo_png_at):
    """``(image resource, (H, W))`` of a photo on an odd, non-square canvas."""
    return upload_ok(client, photo_png_at(request.param)), request.param


@pytest.mark.parametrize("painter, params", [
    ("litwinowicz", {"spacing": 4.0, "angle_jitter": 30.0, "direction_source": "edge field"}),
    ("streamlines", {"d_sep": 5.0, "color_source": "ink", "tone": 0.8}),
])
def test_paints_through_the_api(client, odd_image, painter, params):
    from painter.painters.registry import paint_with

    image, (height, width) = odd_image
    job = start_painting(client, image["id"], painter=painter, params=params, seed=3,
                         max_size=512, lighting=False)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    spec = client.get(f"/api/v1/painters/{painter}").get_json()
    parameters = done["parameters"]
    assert parameters["painter"] == painter and parameters["lighting"] is False
    expected_params = spec["presets"][0]["params"] if spec["default_preset"] else spec["defaults"]
    changed = {k: parameters["params"][k] for k in params}
    assert parameters["params"] == {**expected_params, **changed}
    assert (done["width"], done["height"]) == (width, height) and done["stroke_count"] > 0
    png = client.get(done["links"]["png"]).data
    photo = _pixels(client.get(image["content_url"]).data)
    expected = paint_with(painter, photo, parameters["params"], seed=3, lighting=False)
    assert np.array_equal(_pixels(png), _pixels(expected.to_png()))
    assert client.get(done["links"]["svg"]).data.decode() == expected.to_svg()


def test_design_elements_steer_the_streamlines(client, odd_image):
    from painter.imageio import resize_to_max
    from painter.painters.registry import paint_with
    from painter.studio import designed_field

    image, (height, width) = odd_image
    element = {"kind": "center", "x": width * 0.5, "y": height * 0.4, "radius": 30.0}
    plain = start_painting(client, image["id"], painter="streamlines", seed=2, max_size=96)
    steered = start_painting(client, image["id"], painter="streamlines", seed=2, max_size=96,
                             elements=[element])
    zero = start_painting(client, image["id"], painter="streamlines", seed=2, max_size=96,
                          elements=[element], zero_field_regions=[0])
    done = [wait_for(client, job["id"]) for job in (plain, steered, zero)]
    assert [d["status"] for d in done] == ["done"] * 3, done
    assert done[1]["parameters"]["elements"][0]["kind"] == "center"
    assert done[2]["parameters"]["zero_field_regions"] == [0]
    pngs = [client.get(d["links"]["png"]).data for d in done]
    assert len(set(pngs)) == 3
    # The served painting follows the designed field the studio previews.
    photo = resize_to_max(_pixels(client.get(image["content_url"]).data), 96)
    field = designed_field(photo, (height, width), elements=[element])
    expected = paint_with("streamlines", photo, done[1]["parameters"]["params"], seed=2,
                          field=field)
    assert np.array_equal(_pixels(pngs[1]), _pixels(expected.to_png()))


@pytest.mark.parametrize("painter", ["litwinowicz", "streamlines"])
def test_an_interactive_search(client, photo_png_at, painter):
    from painter.imageio import load_image, resize_to_max
    from painter.painters.registry import paint_with

    image = upload_ok(client, photo_png_at(ODD_SHAPES[0]))["id"]
    response = client.post("/api/v1/evolutions", json={"image_id": image, "painter": painter,
                                                       "seed": 5})
    assert response.status_code == 201, response.get_data(as_text=True)
    evo = response.get_json()
    assert evo["painter"] == painter and len(evo["candidates"]) == 9
    import time

    deadline = time.monotonic() + 120
    while (body := client.get(f"/api/v1/evolutions/{evo['id']}").get_json())["status"] \
            not in ("ready", "failed"):
        assert time.monotonic() < deadline, body
        time.sleep(0.05)
    assert body["status"] == "ready", body
    photo = resize_to_max(load_image(client.get(f"/api/v1/images/{image}/content").data),
                          PREVIEW)
    previews = set()
    for cand in body["candidates"]:
        preview = client.get(cand["image_url"]).data
        previews.add(preview)
    assert len(previews) == 9
    cand = body["candidates"][0]
    expected = paint_with(painter, photo, cand["params"], seed=5)
    assert np.array_equal(load_image(client.get(cand["image_url"]).data),
                          load_image(expected.to_png()))


@pytest.mark.parametrize("body, status, field", [
    ({"painter": "litwinowicz", "params": {"spacing": 0.5}}, 422, "params.spacing"),
    ({"painter": "litwinowicz", "params": {"clip_edges": "maybe"}}, 422, "params.clip_edges"),
    ({"painter": "litwinowicz", "params": {"brush_radius": "big"}}, 400, "params.brush_radius"),
    ({"painter": "litwinowicz", "params": {"d_sep": 4}}, 400, "params.d_sep"),
    ({"painter": "litwinowicz", "preset": "pen-and-ink"}, 422, "preset"),
    ({"painter": "litwinowicz", "elements": []}, 400, "elements"),
    ({"painter": "streamlines", "params": {"d_test": 1.5}}, 422, "params.d_test"),
    ({"painter": "streamlines", "params": {"integrator": "euler"}}, 422,
     "params.integrator"),
    ({"painter": "streamlines", "params": {"d_sep": float("nan")}}, 422, "params.d_sep"),
    ({"painter": "streamlines", "ordering": "random"}, 400, "ordering"),
    ({"painter": "streamlines", "regions": {"segmentation_id": "0" * 32, "styles": {}}},
     400, "regions"),
    ({"painter": "streamlines", "elements": [{"kind": "vortex", "x": 1, "y": 1}]}, 422,
     "elements[0].kind"),
    ({"painter": "streamlines", "elements": [{"kind": "center", "x": 1e6, "y": 1}]}, 422,
     "elements[0].x"),
    ({"painter": "streamlines", "zero_field_regions": [3]}, 422, "zero_field_regions[0]"),
])
def test_bad_requests_name_the_field(bare_client, astronaut_png, body, status, field):
    import json

    image = upload_ok(bare_client, astronaut_png)["id"]
    # json.dumps writes NaN as the bare token NaN, which Python's parser reads.
    response = bare_client.post("/api/v1/paintings", data=json.dumps({"image_id": image, **body}),
                                content_type="application/json")
    assert_json_error(response, status, field=field)
    assert bare_client.get("/api/v1/paintings").get_json()["paintings"] == []


def test_openapi_lists_the_design_inputs_of_the_streamlines(client):
    spec = client.get("/api/v1/openapi.json").get_json()
    schemas = spec["components"]["schemas"]
    streamlines = schemas["StreamlinesPaintingRequest"]["properties"]
    assert {"elements", "zero_field_regions", "lighting"} <= set(streamlines)
    assert "regions" not in streamlines and "ordering" not in streamlines
    litwinowicz = schemas["LitwinowiczPaintingRequest"]["properties"]
    assert {"ordering", "lighting"} <= set(litwinowicz) and "elements" not in litwinowicz
