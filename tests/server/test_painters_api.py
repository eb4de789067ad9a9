"""The painter registry through the HTTP API (issue 10): ``GET /api/v1/painters``."""

from __future__ import annotations

import json

import jsonschema
import pytest
from serverkit import assert_json_error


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
