"""CSRF: cookie-authenticated unsafe requests only from the studio's own origin
(``server.csrf``); Chromium's own cross-site form POST is in tests/browser/test_csrf.py."""

from __future__ import annotations

import pytest
from serverkit import assert_json_error, upload, upload_ok


def _finish(client, evo_id, **headers):
    return client.post(f"/api/v1/evolutions/{evo_id}/finish", data="x=y",
                       content_type="text/plain", headers=headers)


@pytest.mark.parametrize("headers", [
    {"Sec-Fetch-Site": "same-site"},
    {"Sec-Fetch-Site": "cross-site"},
    {"Sec-Fetch-Site": "cross-site", "Origin": "http://localhost"},
    {"Origin": "http://localhost:5001"},
    {"Origin": "http://evil.example"},
    {"Origin": "null"},
])
def test_cross_site_unsafe_requests_on_the_cookie_are_403(bare_client, astronaut_png, headers):
    image = upload_ok(bare_client, astronaut_png)
    for response in (upload(bare_client, astronaut_png, headers=headers),
                     bare_client.post("/api/v1/paintings", json={"image_id": image["id"]},
                                      headers=headers),
                     bare_client.delete(image["url"], headers=headers),
                     _finish(bare_client, "0" * 32, **headers),
                     bare_client.post("/api/v1/tokens", headers=headers)):
        error = assert_json_error(response, 403, "cross_site_request")
        assert "cross-site" in error["message"]
    assert bare_client.get("/api/v1/paintings").get_json() == {"paintings": []}
    assert bare_client.get(image["url"]).status_code == 200


@pytest.mark.parametrize("headers", [
    {}, {"Sec-Fetch-Site": "same-origin"}, {"Sec-Fetch-Site": "none"},
    {"Origin": "http://localhost"}, {"Sec-Fetch-Site": "same-origin", "Origin": "http://localhost"},
])
def test_same_origin_and_non_browser_requests_pass(bare_client, astronaut_png, headers):
    assert upload(bare_client, astronaut_png, headers=headers).status_code == 201


def test_trusted_origins_and_bearer_tokens_pass(make_app, astronaut_png):
    app = make_app(TRUSTED_ORIGINS=["https://paint.example.org"])
    client = app.test_client()
    assert upload(client, astronaut_png,
                  headers={"Origin": "https://paint.example.org"}).status_code == 201
    assert_json_error(upload(client, astronaut_png, headers={"Origin": "https://example.org"}),
                      403, "cross_site_request")
    token = client.post("/api/v1/tokens").get_json()["token"]
    program = app.test_client()
    response = upload(program, astronaut_png, headers={
        "Authorization": f"Bearer {token}", "Sec-Fetch-Site": "cross-site",
        "Origin": "http://evil.example"})
    assert response.status_code == 201


def test_safe_methods_are_not_checked(bare_client):
    response = bare_client.get("/api/v1/paintings", headers={"Sec-Fetch-Site": "cross-site"})
    assert response.status_code == 200
