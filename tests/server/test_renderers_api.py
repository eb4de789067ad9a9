"""The implicit renderer and the relaxation painter through the HTTP API."""

from __future__ import annotations

import numpy as np
import pytest
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

SHAPE = (61, 90)


@pytest.fixture
def image(client, photo_png_at):
    return upload_ok(client, photo_png_at(SHAPE))


def _pixels(client, done):
    from painter.imageio import load_image

    return load_image(client.get(done["links"]["png"]).data)


def _photo(client, image):
    from painter.imageio import load_image

    return load_image(client.get(image["content_url"]).data)


def test_layered_painting_with_the_implicit_renderer(client, image):
    from painter.imageio import load_image
    from painter.studio import paint_designed
    from painter.style import Style

    params = {"renderer": "implicit", "warp_length": 1.2, "warp_steps": 5, "falloff": 0.3,
              "warp_filter": "nearest"}
    job = start_painting(client, image["id"], painter="layered",
                         preset="kagaya-impressionism", params=params, seed=4)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    stored = done["parameters"]["params"]
    assert stored["renderer"] == 1 and stored["warp_filter"] == 1 and stored["falloff"] == 0.3
    expected = paint_designed(_photo(client, image), Style.from_dict(stored), seed=4,
                              max_size=done["parameters"]["max_size"])
    assert np.array_equal(_pixels(client, done), load_image(expected.to_png()))
    preset = wait_for(client, start_painting(client, image["id"],
                                             preset="kagaya-impressionism-implicit",
                                             seed=4)["id"])
    assert preset["status"] == "done" and preset["parameters"]["params"]["renderer"] == 1


def test_relaxation_painting_reports_its_energy(client, image):
    job = start_painting(client, image["id"], painter="relaxation",
                         params={"iterations": 80, "start": "van-gogh"}, seed=2,
                         max_size=512)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["painter"] == "relaxation"
    assert done["parameters"]["params"]["start"] == 4                # van-gogh's number
    timings = done["timings"]
    assert timings["energy_end"] < timings["energy_start"]
    assert timings["proposals"] == 80
    assert (done["width"], done["height"]) == (SHAPE[1], SHAPE[0])
    assert done["stroke_count"] > 0


@pytest.mark.parametrize("body, status, field", [
    ({"params": {"renderer": "oil"}}, 422, "params.renderer"),
    ({"params": {"warp_length": -1}}, 422, "params.warp_length"),
    ({"params": {"falloff": 1}}, 422, "params.falloff"),
    ({"params": {"warp_steps": "many"}}, 400, "params.warp_steps"),
    ({"painter": "relaxation", "params": {"iterations": -5}}, 422, "params.iterations"),
    ({"painter": "relaxation", "params": {"start": "cubism"}}, 422, "params.start"),
    ({"painter": "relaxation", "params": {"renderer": 1}}, 400, "params.renderer"),
    ({"painter": "relaxation", "regions": {"segmentation_id": "0" * 32, "styles": {}}},
     400, "regions"),
])
def test_bad_renderer_and_relaxation_parameters_are_4xx(client, image, body, status, field):
    response = client.post("/api/v1/paintings", json={"image_id": image["id"], **body})
    error = assert_json_error(response, status, field=field)
    assert field.split(".")[-1] in error["message"]
