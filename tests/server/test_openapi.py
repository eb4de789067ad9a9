"""The served OpenAPI document, and schemathesis against it: generated valid
and invalid requests for every operation, with a live worker; no 5xx and
every response conforms to the document (status, content type, headers,
body schema).

The operations are driven through schemathesis' Python API with Hypothesis
(one pytest case per operation and generation mode).
"""

from __future__ import annotations

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis import GenerationMode

from server.openapi import openapi_document

OPERATIONS = [(method.upper(), path) for path, methods in openapi_document()["paths"].items()
              for method in methods]


def test_document_is_openapi_3_1_and_covers_every_route(app):
    document = app.test_client().get("/api/v1/openapi.json").get_json()
    assert document["openapi"].startswith("3.1")
    rules = {str(rule) for rule in app.url_map.iter_rules()
             if not str(rule).startswith("/static") and str(rule) != "/"}
    documented = {path.replace("{", "<").replace("}", ">") for path in document["paths"]}
    assert rules == documented


@pytest.mark.parametrize("mode", [GenerationMode.POSITIVE, GenerationMode.NEGATIVE],
                         ids=["positive", "negative"])
@pytest.mark.parametrize("method, path", OPERATIONS, ids=[f"{m} {p}" for m, p in OPERATIONS])
def test_api_conforms_to_its_schema(app, worker, method, path, mode):
    schema = schemathesis.openapi.from_wsgi("/api/v1/openapi.json", app)
    operation = schema[path][method]

    @given(case=operation.as_strategy(generation_mode=mode))
    @settings(max_examples=30, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    def check(case):
        case.call_and_validate()

    check()
