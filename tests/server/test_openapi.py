"""The served OpenAPI document, and schemathesis against it: generated valid
and invalid requests for every operation, with a live worker; no 5xx and
every response conforms to the document (status, content type, headers,
body schema) under schemathesis' default checks.

The operations are driven through schemathesis' Python API with Hypothesis,
one pytest case per operation and generation mode.  Requests carry a bearer
token whose owner has uploaded a real photo; valid ("positive") upload cases
send that photo and valid painting cases name it, so they reach the engine
instead of stopping at "not an image" or "no such image".
"""

from __future__ import annotations

import io

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis import GenerationMode
from schemathesis.specs.openapi.checks import negative_data_rejection
from serverkit import upload_ok

from server.openapi import openapi_document

DOCUMENT = openapi_document()
OPERATIONS = [(method.upper(), path) for path, methods in DOCUMENT["paths"].items()
              for method in methods]


def _has_inputs(method, path):
    operation = DOCUMENT["paths"][path][method.lower()]
    return bool(operation.get("parameters") or operation.get("requestBody"))


CASES = [pytest.param(method, path, mode, id=f"{method} {path} {mode.value}")
         for method, path in OPERATIONS
         for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE)
         if mode is GenerationMode.POSITIVE or _has_inputs(method, path)]


@pytest.fixture(scope="module")
def owner(app, astronaut_png):
    """A token and an uploaded image of its owner."""
    client = app.test_client(use_cookies=False)
    token = client.post("/api/v1/tokens").get_json()["token"]
    headers = {"Authorization": f"Bearer {token}"}
    image = upload_ok(client, astronaut_png, headers=headers)
    mp4 = _tiny_mp4()
    video = client.post("/api/v1/videos", data={"file": (io.BytesIO(mp4), "clip.mp4")},
                        headers=headers, content_type="multipart/form-data").get_json()
    return {"headers": headers, "image_id": image["id"], "png": astronaut_png, "mp4": mp4,
            "video_id": video["id"]}


def _tiny_mp4():
    import tempfile

    from video_synth import pan_frames, write_mp4

    with tempfile.TemporaryDirectory() as tmp:
        path = write_mp4(f"{tmp}/clip.mp4", pan_frames((24, 32), 3))
        with open(path, "rb") as fh:
            return fh.read()


def _video_style_is_consistent(body):
    if not isinstance(body, dict):
        return True
    return _style_is_consistent({"preset": body.get("preset", "impressionist"),
                                 "params": body.get("params", {})})


def _style_is_consistent(body):
    """The cross-field parameter rules the schema states in words only."""
    from painter.errors import StyleError
    from painter.painters.registry import get_painter

    spec = get_painter(body.get("painter", "layered"))
    preset = body.get("preset", "impressionist" if spec.name == "layered" else None)
    try:
        spec.make_params(body.get("params", body.get("style", {})), preset=preset)
    except StyleError:
        return False
    return True


def _realistic(case, owner, method, path):
    if (method, path) == ("POST", "/api/v1/images") and isinstance(case.body, dict):
        case.body = {"file": owner["png"]}
    if (method, path) == ("POST", "/api/v1/paintings") and isinstance(case.body, dict):
        case.body = {**case.body, "image_id": owner["image_id"]}
        if "regions" not in case.body:
            # Element positions must lie inside the image and region ids exist in the
            # segmentation, which no schema can state (422 otherwise, by design).
            case.body.pop("elements", None)
            case.body.pop("zero_field_regions", None)
    if (method, path) == ("POST", "/api/v1/paintings") and isinstance(case.body, dict) \
            and "salience_model" in case.body:
        # A model name must be one the owner trained (422 otherwise, by design).
        case.body["salience_model"] = "default"
    if (method, path) == ("POST", "/api/v1/salience/paintings") and isinstance(case.body, dict):
        # A real image, a trained model, and a search small enough to leave the worker free.
        case.body = {**case.body, "image_id": owner["image_id"], "salience_model": "default",
                     "generations": 1, "population": 4, "max_size": 32}
    if (method, path) == ("POST", "/api/v1/evolutions") and isinstance(case.body, dict):
        case.body = {**case.body, "image_id": owner["image_id"]}
    if (method, path) == ("POST", "/api/v1/videos") and isinstance(case.body, dict):
        case.body = {"file": owner["mp4"]}
    if (method, path) == ("POST", "/api/v1/video-paintings") and isinstance(case.body, dict):
        # Keyframes and options have cross-field rules (odd windows, frames inside the
        # clip) that no schema states: 422 by design.
        case.body = {**case.body, "video_id": owner["video_id"]}
        case.body.pop("keyframes", None)
        case.body.pop("options", None)
    if (method, path) == ("POST", "/api/v1/videos/{video_id}/preview"):
        case.path_parameters = {**(case.path_parameters or {}), "video_id": owner["video_id"]}
        if isinstance(case.body, dict):
            case.body = {**case.body, "frame": 0}
            case.body.pop("keyframes", None)
    return case


def test_document_is_openapi_3_1_and_covers_every_route(app):
    document = app.test_client().get("/api/v1/openapi.json").get_json()
    assert document["openapi"].startswith("3.1")
    assert document == DOCUMENT
    # The studio's pages ("/", "/video") are HTML, not API operations.
    rules = {str(rule) for rule in app.url_map.iter_rules()
             if not str(rule).startswith("/static") and not rule.endpoint.startswith("pages.")}
    documented = {path.replace("{", "<").replace("}", ">") for path in document["paths"]}
    assert rules == documented


@pytest.mark.parametrize("method, path, mode", CASES)
def test_api_conforms_to_its_schema(app, worker, owner, method, path, mode):
    schema = schemathesis.openapi.from_wsgi("/api/v1/openapi.json", app)
    strategy = schema[path][method].as_strategy(generation_mode=mode)
    if mode is GenerationMode.POSITIVE:
        strategy = strategy.map(lambda case: _realistic(case, owner, method, path))
        if (method, path) == ("POST", "/api/v1/paintings"):
            strategy = strategy.filter(lambda case: _style_is_consistent(case.body))
        if (method, path) in (("POST", "/api/v1/video-paintings"),
                              ("POST", "/api/v1/videos/{video_id}/preview")):
            strategy = strategy.filter(lambda case: _video_style_is_consistent(case.body))
        if (method, path) == ("POST", "/api/v1/salience/paintings"):
            strategy = strategy.filter(
                lambda case: _style_is_consistent({**case.body, "painter": "salience"}))

    excluded = []
    if mode is GenerationMode.POSITIVE and (method, path) in (("POST", "/api/v1/images"),
                                                              ("POST", "/api/v1/videos")):
        # The body is replaced by a real photo (bytes), which schemathesis
        # cannot match against "string, format binary" and so counts as invalid.
        excluded = [negative_data_rejection]
    if mode is GenerationMode.NEGATIVE and (method, path) in (("POST", "/api/v1/images"),
                                                              ("POST", "/api/v1/videos")):
        # A negative multipart body (a missing or extra part) can serialise to
        # a well-formed upload of one file part, which the API rightly accepts:
        # schemathesis then reports "negative data accepted" for a valid request.
        excluded = [negative_data_rejection]

    @given(case=strategy)
    # derandomize: the same examples on every run, so CI is reproducible.
    @settings(max_examples=25, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    def check(case):
        case.call_and_validate(headers=owner["headers"], excluded_checks=excluded)

    check()
