"""The field preview's report (which singularities the design made, how much of the
picture it turns) and the photo field's weight, through the HTTP API."""

from __future__ import annotations

from pathlib import Path

import pytest
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

HOPPER = Path(__file__).resolve().parents[1] / "data" / "grace_hopper.jpg"


@pytest.fixture
def hopper(client):
    return upload_ok(client, HOPPER.read_bytes())


def _preview(client, image, **body):
    response = client.post(f"/api/v1/images/{image['id']}/field-preview",
                           json={"max_size": 128, **body})
    assert response.status_code == 200, response.get_data(as_text=True)
    return response.get_json()


def test_the_preview_says_what_the_design_changes(client, hopper):
    bare = _preview(client, hopper)
    assert bare["changed"] == 0 and len(bare["singularities"]) > 10
    assert {p["source"] for p in bare["singularities"]} == {"photo"}
    wedge = {"kind": "wedge", "x": hopper["width"] * 0.3, "y": hopper["height"] * 0.6,
             "radius": hopper["width"] * 0.15}
    light = _preview(client, hopper, elements=[wedge], image_weight=0.1)
    heavy = _preview(client, hopper, elements=[wedge], image_weight=3)
    alone = _preview(client, hopper, elements=[wedge], zero_field_regions=[0])
    assert heavy["image_weight"] == 3
    assert 0 < heavy["changed"] < light["changed"] < alone["changed"] <= 1
    ours = [p for p in alone["singularities"] if p["source"] == "design"]
    assert any(p["kind"] == "wedge" for p in ours)
    for bad, status, code in ((0, 422, "invalid_value"), (9, 422, "invalid_value"),
                              ("strong", 400, "invalid_request")):
        response = client.post(f"/api/v1/images/{hopper['id']}/field-preview",
                               json={"elements": [wedge], "image_weight": bad})
        assert_json_error(response, status, code, "image_weight")


def test_a_painting_keeps_its_photo_field_weight(client, hopper):
    wedge = {"kind": "center", "x": hopper["width"] / 2, "y": hopper["height"] / 2,
             "radius": 60}
    job = start_painting(client, hopper["id"], preset="impressionist", seed=1, max_size=96,
                         elements=[wedge], image_weight=0.2)
    assert job["parameters"]["image_weight"] == 0.2
    assert wait_for(client, job["id"])["status"] == "done"
    response = client.post("/api/v1/paintings", json={
        "image_id": hopper["id"], "painter": "segmentation", "image_weight": 0.2})
    assert_json_error(response, 400, "invalid_request", "image_weight")
