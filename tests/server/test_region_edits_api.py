"""Drawing over an automatic segmentation (``base``) and feathered region borders
(``regions.feather``, the style map's ``feather``) through the HTTP API."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image
from serverkit import assert_json_error, png_bytes, start_painting, upload_ok, wait_for

SHAPE = (61, 83)   # (H, W) odd, non-square


def _segments(image_id):
    return f"/api/v1/images/{image_id}/segmentations"


def _labels(client, seg):
    with Image.open(io.BytesIO(client.get(seg["labels_url"]).data)) as im:
        return np.asarray(im).astype(np.int64)


def _three_bands():
    image = np.zeros(SHAPE + (3,), np.uint8)
    image[:, :28] = (220, 40, 30)
    image[:, 28:56] = (30, 200, 60)
    image[:, 56:] = (40, 50, 220)
    return image


@pytest.fixture
def bands(client):
    return upload_ok(client, png_bytes(_three_bands()))


def _upload_labels(client, image_id):
    """A segmentation of three vertical bands (as an automatic one would be)."""
    response = client.post(_segments(image_id), json={"method": "slic", "granularity": 0.1})
    assert response.status_code == 201, response.get_data(as_text=True)
    seg = response.get_json()
    labels = np.zeros(SHAPE, np.uint16)
    labels[:, 28:56] = 1
    labels[:, 56:] = 2
    buffer = io.BytesIO()
    Image.fromarray(labels).save(buffer, format="PNG")
    response = client.put(seg["url"], data=buffer.getvalue(), content_type="image/png")
    assert response.status_code == 200, response.get_data(as_text=True)
    return response.get_json()


def test_a_shape_drawn_over_a_segmentation_is_cut_out_of_it(client, bands):
    base = _upload_labels(client, bands["id"])
    square = [[20, 20], [40, 20], [40, 40], [20, 40]]
    response = client.post(_segments(bands["id"]), json={
        "base": base["id"], "shapes": [{"type": "polygon", "points": square, "name": "Region 4"}]})
    assert response.status_code == 201, response.get_data(as_text=True)
    edited = response.get_json()
    assert [r["name"] for r in edited["regions"]] == [r["name"] for r in base["regions"]] + ["Region 4"]
    assert [r["color"] for r in edited["regions"][:3]] == [r["color"] for r in base["regions"]]
    labels = _labels(client, edited)
    assert labels[30, 30] == 3                                   # the new region
    assert labels[5, 5] == 0 and labels[5, 40] == 1 and labels[5, 70] == 2   # the segments kept
    # The base is untouched; PUT replays over it again, and an eraser gives pixels back.
    assert np.array_equal(_labels(client, base)[:, :3], np.zeros((SHAPE[0], 3)))
    response = client.put(edited["url"], json={"base": base["id"], "shapes": [
        {"type": "polygon", "points": square},
        {"type": "eraser", "points": [[30, 30]], "radius": 4},
        {"type": "brush", "points": [[70, 10]], "radius": 3, "region": 0}]})
    assert response.status_code == 200, response.get_data(as_text=True)
    labels = _labels(client, response.get_json())
    assert labels[30, 30] == 1 and labels[30, 22] == 3           # erased back to the green band
    assert labels[10, 70] == 0                                   # brushed into the red band


def test_bad_bases_are_refused_by_name(app, client, bands, astronaut_png):
    base = _upload_labels(client, bands["id"])
    url = _segments(bands["id"])
    dab = [{"type": "brush", "points": [[5, 5]], "radius": 2}]
    assert_json_error(client.post(url, json={"base": 7, "shapes": dab}), 400,
                      "invalid_request", "base")
    assert_json_error(client.post(url, json={"base": base["id"], "method": "slic"}), 400,
                      "invalid_request", "base")
    assert_json_error(client.post(url, json={"base": "0" * 32, "shapes": dab}), 404,
                      "not_found", "base")
    other = upload_ok(client, astronaut_png)
    assert_json_error(client.post(_segments(other["id"]), json={"base": base["id"], "shapes": dab}),
                      422, "invalid_value", "base")
    assert_json_error(client.put(base["url"], json={"base": base["id"], "shapes": dab}), 422,
                      "invalid_value", "base")


def test_feathered_borders_in_the_style_map_and_the_painting(client, bands):
    seg = _upload_labels(client, bands["id"])
    styles = {"0": {"preset": "impressionist", "style": {"stroke_size": 4}},
              "2": {"preset": "impressionist", "style": {"stroke_size": 30}}}
    url = f"/api/v1/images/{bands['id']}/style-map"
    body = {"segmentation_id": seg["id"], "styles": styles, "param": "stroke_size",
            "max_size": max(SHAPE)}
    hard = client.post(url, json=body)
    soft = client.post(url, json={**body, "feather": 10})
    assert hard.status_code == soft.status_code == 200
    assert hard.data != soft.data
    assert_json_error(client.post(url, json={**body, "feather": -2}), 422, "invalid_value",
                      "feather")
    assert_json_error(client.post(url, json={**body, "feather": "wide"}), 400,
                      "invalid_request", "feather")
    common = {"preset": "impressionist", "seed": 3, "max_size": max(SHAPE)}
    job = start_painting(client, bands["id"], **common,
                         regions={"segmentation_id": seg["id"], "styles": styles, "feather": 6})
    assert job["parameters"]["regions"]["feather"] == 6
    assert wait_for(client, job["id"])["status"] == "done"
    response = client.post("/api/v1/paintings", json={
        "image_id": bands["id"], **common,
        "regions": {"segmentation_id": seg["id"], "styles": styles, "feather": 1000}})
    assert_json_error(response, 422, "invalid_value", "regions.feather")
