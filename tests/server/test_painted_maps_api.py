"""Painted weight and density maps (``weights``, ``density``) through the HTTP API."""

from __future__ import annotations

import numpy as np
import pytest
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

SHAPE = (61, 90)
#: Less detail over the left third of the photo, in its pixels.
WEIGHTS = {"base": 0.9, "strokes": [
    {"points": [[2, 5], [25, 5], [25, 30], [2, 55]], "radius": 9, "value": 0.0},
    {"points": [[60, 30]], "radius": 4.5, "value": 0.5}]}


@pytest.fixture
def image(client, photo_png_at):
    return upload_ok(client, photo_png_at(SHAPE))


def _load(client, url):
    from painter.imageio import load_image

    return load_image(client.get(url).data)


def _expected(client, image, done, option, painted):
    """The engine's painting of the job, with the map rasterised at its size."""
    from painter.imageio import load_image, resize_to_max
    from painter.painters.registry import paint_with
    from painter.regions import paint_weight_map

    photo = resize_to_max(_load(client, image["content_url"]), done["parameters"]["max_size"])
    weight_map = paint_weight_map(photo.shape[:2], painted["strokes"], base=painted["base"],
                                  source_shape=SHAPE)
    options = {k: done["parameters"][k] for k in ("ordering", "lighting")
               if done["parameters"][k] is not None}
    painting = paint_with(done["parameters"]["painter"], photo, done["parameters"]["params"],
                          seed=done["parameters"]["seed"], **options, **{option: weight_map})
    return load_image(painting.to_png()), weight_map


def test_relaxation_paints_with_the_painted_weights(client, image):
    job = start_painting(client, image["id"], painter="relaxation", weights=WEIGHTS,
                         params={"iterations": 60}, seed=3, max_size=45)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    stored = done["parameters"]["weights"]
    assert stored["base"] == 0.9 and len(stored["strokes"]) == 2
    assert stored["strokes"][1] == {"points": [[60.0, 30.0]], "radius": 4.5, "value": 0.5}
    assert done["parameters"]["density"] is None
    assert (done["width"], done["height"]) == (45, 30)           # painted at max_size
    expected, weight_map = _expected(client, image, done, "weights", WEIGHTS)
    assert weight_map.min() == 0.0 and weight_map.max() == pytest.approx(0.9)
    assert np.array_equal(_load(client, done["links"]["png"]), expected)
    # Without the map it is another painting (the default, edge-based w_app).
    plain = wait_for(client, start_painting(client, image["id"], painter="relaxation",
                                            params={"iterations": 60}, seed=3,
                                            max_size=45)["id"])
    assert plain["parameters"]["weights"] is None
    assert not np.array_equal(_load(client, plain["links"]["png"]), expected)


def test_stippling_paints_with_the_painted_density(client, image):
    density = {"base": 0.0, "strokes": [{"points": [[10, 10], [10, 50]], "radius": 12,
                                         "value": 1.0}]}
    job = start_painting(client, image["id"], painter="stippling", density=density,
                         params={"dots": 200, "iterations": 4}, seed=5)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    expected, _ = _expected(client, image, done, "density", density)
    assert np.array_equal(_load(client, done["links"]["png"]), expected)
    dots = client.get(done["links"]["strokes"]).get_json()
    assert "painterly.shapes" in str(dots.get("format"))


def test_a_weight_map_over_an_uploaded_grey_image(client, image, photo_png_at):
    """``image_id`` in place of ``base``: the grey image's luminance (here a larger
    upload of the same aspect) is the map the strokes are painted over."""
    from painter.fields.gradients import luminance
    from painter.imageio import resize_area, resize_to_max
    from painter.painters.registry import paint_with
    from painter.regions import paint_weight_map

    grey = upload_ok(client, photo_png_at((122, 180), "camera"))
    weights = {"image_id": grey["id"], "strokes": WEIGHTS["strokes"][:1]}
    job = start_painting(client, image["id"], painter="relaxation", weights=weights,
                         params={"iterations": 40}, seed=6, max_size=45)
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["weights"]["image_id"] == grey["id"]
    assert "base" not in done["parameters"]["weights"]
    photo = resize_to_max(_load(client, image["content_url"]), 45)
    h, w = photo.shape[:2]
    base = np.clip(resize_area(luminance(_load(client, grey["content_url"])), (w, h)), 0, 1)
    weight_map = paint_weight_map((h, w), weights["strokes"], base=base, source_shape=SHAPE)
    assert weight_map.min() == 0.0 and 0.2 < weight_map.mean() < 0.9
    expected = paint_with("relaxation", photo, done["parameters"]["params"], seed=6,
                          weights=weight_map)
    from painter.imageio import load_image

    assert np.array_equal(_load(client, done["links"]["png"]), load_image(expected.to_png()))
    # Only the photo's aspect; only the owner's images; the base once.
    wide = upload_ok(client, photo_png_at((61, 120)))
    for body, status, field in [
            ({"image_id": wide["id"]}, 422, "weights.image_id"),
            ({"image_id": "0" * 32}, 404, "weights.image_id"),
            ({"image_id": grey["id"], "base": 0.5}, 400, "weights.image_id"),
            ({"image_id": 7}, 400, "weights.image_id")]:
        response = client.post("/api/v1/paintings", json={
            "image_id": image["id"], "painter": "relaxation", "weights": body})
        assert_json_error(response, status, field=field)


def _stroke(**overrides):
    return {"points": [[3, 4]], "radius": 5, "value": 0.5, **overrides}


@pytest.mark.parametrize("body, status, field", [
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(value=1.5)]}}, 422,
     "weights.strokes[0].value"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(value=-0.01)]}}, 422,
     "weights.strokes[0].value"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(), _stroke(points=[[3, 400]])]}},
     422, "weights.strokes[1].points"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(radius=0)]}}, 422,
     "weights.strokes[0].radius"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(points=[])]}}, 422,
     "weights.strokes[0].points"),
    ({"painter": "relaxation", "weights": {"base": 2, "strokes": []}}, 422, "weights.base"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke()] * 1001}}, 422,
     "weights.strokes"),
    ({"painter": "relaxation",
      "weights": {"strokes": [_stroke(points=[[1, 1], [89, 60]] * 30, radius=60)] * 20}},
     422, "weights.strokes"),
    ({"painter": "stippling", "density": {"strokes": [_stroke(value=7)]}}, 422,
     "density.strokes[0].value"),
    ({"painter": "relaxation", "weights": {"base": "x", "strokes": []}}, 400, "weights.base"),
    ({"painter": "relaxation", "weights": [_stroke()]}, 400, "weights"),
    ({"painter": "relaxation", "weights": {"base": 1}}, 400, "weights.strokes"),
    ({"painter": "relaxation", "weights": {"strokes": {}}}, 400, "weights.strokes"),
    ({"painter": "relaxation", "weights": {"strokes": [3]}}, 400, "weights.strokes[0]"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(size=3)]}}, 400,
     "weights.strokes[0].size"),
    ({"painter": "relaxation", "weights": {"strokes": [_stroke(value="low")]}}, 400,
     "weights.strokes[0].value"),
    ({"painter": "relaxation", "weights": {"strokes": [], "blur": 2}}, 400, "weights.blur"),
    ({"painter": "relaxation", "density": {"strokes": []}}, 400, "density"),
    ({"painter": "stippling", "weights": {"strokes": []}}, 400, "weights"),
    ({"weights": {"strokes": []}}, 400, "weights"),                  # the layered painter
    ({"painter": "streamlines", "density": {"strokes": []}}, 400, "density"),
])
def test_bad_painted_maps_are_4xx_naming_the_field(client, image, body, status, field):
    response = client.post("/api/v1/paintings", json={"image_id": image["id"], **body})
    error = assert_json_error(response, status, field=field)
    assert field.split(".")[0] in error["message"]
