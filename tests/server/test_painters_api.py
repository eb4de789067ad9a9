"""The painter registry through the HTTP API (issue 10): ``GET /api/v1/painters``,
paintings by any registered painter with its own parameters, and a painter the
server has never heard of (registered by this test) listed, documented, painted
and searched with no edit in the server."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass

import jsonschema
import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from PIL import Image
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

from painter.imageio import encode_png
from painter.parameters import ParameterSet, param
from painter.painters.result import Painting, Progress

#: Chosen p1..p8, each far from its default.
CHOSEN = {"colour_jitter": 0.6, "max_bend": 0.1, "turbulence": 1.0, "pleasure": 0.9,
          "arousal": 0.15, "jaggedness": 1.0, "undulation": 0.8, "dampening": 0.0}


def _photo(client, content_url):
    from painter.imageio import load_image

    return load_image(client.get(content_url).data)


def _png_pixels(data):
    from painter.imageio import load_image

    return load_image(data)


def _size(data):
    with Image.open(io.BytesIO(data)) as im:
        return im.size


# ------------------------------------------------------------- the listing
def test_painters_are_the_registry_and_cacheable(client):
    from painter.painters.registry import available_painters

    response = client.get("/api/v1/painters")
    assert response.status_code == 200
    assert response.headers["Cache-Control"].startswith("public")
    listed = response.get_json()["painters"]
    registry = available_painters()
    assert [p["name"] for p in listed] == list(registry)
    assert {"layered", "segmentation"} <= set(registry)
    for entry in listed:
        assert entry == json.loads(json.dumps(registry[entry["name"]].to_dict()))
        # Its defaults and every preset are valid against its own schema, and the
        # schema refuses what the parameters refuse.
        schema = entry["schema"]
        jsonschema.validate(entry["defaults"], schema)
        for preset in entry["presets"]:
            jsonschema.validate(preset["params"], schema)
        first = entry["parameters"][0]
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({first["name"]: first["max"] + 1}, schema)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({"no_such_parameter": 1}, schema)
        single = client.get(f"/api/v1/painters/{entry['name']}")
        assert single.status_code == 200 and single.get_json() == entry
        assert single.headers["Cache-Control"].startswith("public")


def test_an_unknown_painter_is_a_json_404(client):
    error = assert_json_error(client.get("/api/v1/painters/cubism"), 404, "not_found")
    assert "cubism" in error["message"] and "segmentation" in error["message"]


# ------------------------------------------------------------- paintings
@pytest.fixture(params=ODD_SHAPES, ids=shape_id)
def odd_image(request, client, photo_png_at):
    """``(image resource, (H, W))`` of a photo on an odd, non-square canvas."""
    shape = request.param
    return upload_ok(client, photo_png_at(shape)), shape


def test_segmentation_painting_with_chosen_parameters(client, odd_image):
    from painter.painters.registry import paint_with

    image, (height, width) = odd_image
    default = start_painting(client, image["id"], painter="segmentation", seed=5,
                             max_size=512)
    chosen = start_painting(client, image["id"], painter="segmentation", seed=5,
                            max_size=512, params=CHOSEN)
    pngs = []
    for job, params in ((default, {}), (chosen, CHOSEN)):
        done = wait_for(client, job["id"])
        assert done["status"] == "done", done
        parameters = done["parameters"]
        assert parameters["painter"] == "segmentation"
        assert parameters["params"] == {**client.get("/api/v1/painters/segmentation")
                                        .get_json()["defaults"], **params}
        assert parameters["preset"] is None and parameters["style"] is None
        assert (done["width"], done["height"]) == (width, height)
        assert done["stroke_count"] > 0
        png = client.get(done["links"]["png"]).data
        assert _size(png) == (width, height)
        pngs.append(png)
        # The served painting is the registry's painting of these parameters.
        expected = paint_with("segmentation", _photo(client, image["content_url"]),
                              parameters["params"], seed=5)
        assert np.array_equal(_png_pixels(png), _png_pixels(expected.to_png()))
        svg = client.get(done["links"]["svg"])
        assert svg.status_code == 200 and svg.data.decode() == expected.to_svg()
    assert not np.array_equal(_png_pixels(pngs[0]), _png_pixels(pngs[1]))


def test_layered_params_and_style_are_one_thing(client, odd_image):
    image, _ = odd_image
    overrides = {"stroke_size": 9, "layers": 2, "opacity": 0.8, "direction_source": "gradient"}
    jobs = [start_painting(client, image["id"], preset="pointillist", style=overrides, seed=3),
            start_painting(client, image["id"], preset="pointillist", params=overrides,
                           seed=3),
            start_painting(client, image["id"], painter="layered", preset="pointillist",
                           params=overrides, seed=3)]
    done = [wait_for(client, job["id"]) for job in jobs]
    assert [d["status"] for d in done] == ["done"] * 3
    first = done[0]["parameters"]
    assert first["painter"] == "layered" and first["preset"] == "pointillist"
    assert first["style"] == first["params"]
    assert first["params"]["direction_source"] == 1        # the choice's number
    assert first["params"]["stroke_size"] == 9 and first["params"]["layers"] == 2
    assert all(d["parameters"] == first for d in done)
    pngs = {client.get(d["links"]["png"]).data for d in done}
    assert len(pngs) == 1


@pytest.mark.parametrize("body, status, field", [
    ({"painter": 3}, 400, "painter"),
    ({"painter": None}, 400, "painter"),
    ({"painter": "cubism"}, 422, "painter"),
    ({"painter": "segmentation", "params": []}, 400, "params"),
    ({"painter": "segmentation", "params": {"pleasure": "high"}}, 400, "params.pleasure"),
    ({"painter": "segmentation", "params": {"pleasure": True}}, 400, "params.pleasure"),
    ({"painter": "segmentation", "params": {"p9": 0.5}}, 400, "params.p9"),
    ({"painter": "segmentation", "params": {"stroke_size": 4}}, 400, "params.stroke_size"),
    ({"painter": "segmentation", "params": {"pleasure": 1.5}}, 422, "params.pleasure"),
    ({"painter": "segmentation", "params": {"arousal": -0.01}}, 422, "params.arousal"),
    ({"painter": "segmentation", "preset": "impressionist"}, 422, "preset"),
    ({"painter": "segmentation", "preset": 7}, 400, "preset"),
    ({"painter": "segmentation", "preset": None}, 400, "preset"),
    ({"painter": "segmentation", "style": {"opacity": 0.5}}, 400, "style"),
    ({"painter": "segmentation", "regions": {"segmentation_id": "0" * 32, "styles": {}}},
     400, "regions"),
    ({"painter": "segmentation", "elements": []}, 400, "elements"),
    ({"painter": "segmentation", "zero_field_regions": [0]}, 400, "zero_field_regions"),
    ({"style": {"opacity": 0.5}, "params": {"opacity": 0.5}}, 400, "params"),
    ({"params": {"opacity": 2}}, 422, "params.opacity"),
    ({"params": {"direction_source": "sideways"}}, 422, "params.direction_source"),
    ({"params": {"pleasure": 0.5}}, 400, "params.pleasure"),
    ({"painter": "layered", "preset": "segmentation"}, 422, "preset"),
])
def test_bad_painters_parameters_and_options_name_the_field(bare_client, astronaut_png, body,
                                                            status, field):
    image = upload_ok(bare_client, astronaut_png)["id"]
    response = bare_client.post("/api/v1/paintings", json={"image_id": image, **body})
    error = assert_json_error(response, status, field=field)
    if field == "painter" and status == 422:
        assert "layered" in error["message"] and "segmentation" in error["message"]
    if field in ("regions", "elements", "zero_field_regions"):
        assert error["message"].startswith(f"painter 'segmentation' does not take {field}")
    assert bare_client.get("/api/v1/paintings").get_json()["paintings"] == []


# ------------------------------------------- a painter the server never saw
@dataclass(frozen=True)
class FlatParams(ParameterSet):
    """Test painter: the photo washed toward grey, a raster with no strokes."""

    kind = "flat parameter"
    wash: float = param(0.5, 0.0, 1.0, "colour", "Wash", "How far toward grey.",
                        ga=(0.1, 0.9))


@dataclass(frozen=True)
class _Preset:
    name: str
    label: str
    description: str
    source: str
    params: FlatParams


def _run_flat(image, params, *, seed, progress=None):
    report = Progress(progress, 2)
    report("washing", 1)
    canvas = (image * (1 - params.wash) + 0.5 * params.wash).astype(np.float32)
    report("done", 1)
    return Painting(canvas=canvas, unlit=canvas, height=None, strokes=None,
                    timings={"total": 0.0}, style=params, seed=seed, ordering=None)


def _flat(image, wash):
    return (image * (1 - wash) + 0.5 * wash).astype(np.float32)


@pytest.fixture
def flat_painter(monkeypatch):
    """A painter ``flat`` (no options, one preset, raster results) in the registry."""
    from painter.painters import registry

    spec = registry.PainterSpec(
        name="flat", label="Flat wash", description="The photo washed toward grey.",
        source="this test", params=FlatParams, run=_run_flat,
        estimate_strokes=lambda params, shape: 0,
        presets={"strong": _Preset("strong", "Strong", "A strong wash.", "this test",
                                   FlatParams(wash=0.8))}, rank=50)
    known = registry.available_painters

    monkeypatch.setattr(registry, "available_painters", lambda: {**known(), "flat": spec})
    return spec


def test_a_new_painter_needs_no_server_edit(client, flat_painter, odd_image):
    image, (height, width) = odd_image
    listed = client.get("/api/v1/painters").get_json()["painters"]
    assert [p["name"] for p in listed][-1] == "flat"
    assert client.get("/api/v1/painters/flat").get_json() == flat_painter.to_dict()
    document = client.get("/api/v1/openapi.json").get_json()
    schemas = document["components"]["schemas"]
    assert "flat" in schemas["PainterName"]["enum"]
    assert schemas["FlatParams"]["required"] == ["wash"]
    flat_request = schemas["FlatPaintingRequest"]["properties"]
    assert set(flat_request) == {"image_id", "painter", "preset", "params", "seed",
                                 "max_size"}

    job = start_painting(client, image["id"], painter="flat", preset="strong",
                         params={"wash": 0.3}, seed=1, max_size=512)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    parameters = done["parameters"]
    assert parameters["painter"] == "flat" and parameters["params"] == {"wash": 0.3}
    assert parameters["preset"] == "strong"
    assert parameters["ordering"] is None and parameters["lighting"] is None
    assert done["stroke_count"] == 0 and (done["width"], done["height"]) == (width, height)
    png = client.get(done["links"]["png"]).data
    expected = _flat(_photo(client, image["content_url"]), 0.3)
    assert np.array_equal(_png_pixels(png), _png_pixels(encode_png(expected)))
    svg = client.get(done["links"]["svg"])
    assert svg.status_code == 200 and svg.mimetype == "image/svg+xml"
    assert f'width="{width}" height="{height}"' in svg.data.decode()
    strokes = client.get(done["links"]["strokes"])
    assert strokes.status_code == 200 and json.loads(strokes.data)["strokes"] == []

    # Options it does not take are refused, naming them.
    for field, value in (("ordering", "random"), ("lighting", False)):
        response = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                           "painter": "flat", field: value})
        error = assert_json_error(response, 400, field=field)
        assert error["message"].startswith(f"painter 'flat' does not take {field}")
    assert_json_error(client.post("/api/v1/paintings",
                                  json={"image_id": image["id"], "painter": "flat",
                                        "params": {"wash": 1.5}}), 422, field="params.wash")


def test_a_new_painter_can_be_searched_and_finished(client, flat_painter, astronaut_png):
    image = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/evolutions", json={"image_id": image["id"],
                                                       "painter": "flat", "preset": "strong",
                                                       "seed": 4})
    assert response.status_code == 201, response.get_data(as_text=True)
    evo = response.get_json()
    assert (evo["painter"], evo["preset"], evo["space"]) == ("flat", "strong", "flat:strong")
    assert evo["parameter_names"] == ["wash"]
    washes = [c["params"]["wash"] for c in evo["candidates"]]
    assert all(c["painter"] == "flat" for c in evo["candidates"])
    assert min(abs(w - 0.8) for w in washes) < 1e-9     # seeded around the preset
    assert all(0.1 <= w <= 0.9 for w in washes) and len(set(washes)) == len(washes)
    import time

    deadline = time.monotonic() + 120
    while evo["status"] == "rendering" and time.monotonic() < deadline:
        time.sleep(0.05)
        evo = client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
    assert evo["status"] == "ready", evo
    photo = _photo(client, image["content_url"])
    for cand in evo["candidates"][:2]:
        preview = _png_pixels(client.get(cand["image_url"]).data)
        assert preview.shape == photo.shape             # 96 px: never enlarged
        assert np.array_equal(preview,
                              _png_pixels(encode_png(_flat(photo, cand["params"]["wash"]))))
    chosen = evo["candidates"][2]
    finish = client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                         json={"candidate_id": chosen["id"]})
    assert finish.status_code == 202, finish.get_data(as_text=True)
    done = wait_for(client, finish.get_json()["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["painter"] == "flat"
    assert done["parameters"]["params"] == chosen["params"]
    assert done["parameters"]["preset"] == "strong"
