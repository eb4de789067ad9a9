"""Hostile requests: each gets a clear 4xx JSON error, never a 500 or HTML."""

from __future__ import annotations

import io
import struct
import zlib

import pytest
from hostile_files import gif_frames, tiff_pages
from PIL import Image
from serverkit import assert_json_error, start_painting, upload, upload_ok


def _chunk(kind, payload):
    return (struct.pack(">I", len(payload)) + kind + payload
            + struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))


def png_declaring(width, height, idat):
    """A PNG whose header declares ``width`` x ``height`` (8-bit grey)."""
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", idat)
            + _chunk(b"IEND", b""))


def zero_png(width, height):
    """A real, valid all-black PNG of ``width`` x ``height``: tiny on disk."""
    compressor = zlib.compressobj(9)
    row = b"\x00" * (width + 1)
    parts = [compressor.compress(row) for _ in range(height)]
    parts.append(compressor.flush())
    return png_declaring(width, height, b"".join(parts))


# ------------------------------------------------------------- uploads
def test_declared_100000_square_png_is_refused_before_decoding(client):
    data = png_declaring(100_000, 100_000, zlib.compress(b"\x00" * 1000))
    error = assert_json_error(upload(client, data), 422, "invalid_image", "file")
    assert "pixels" in error["message"]


def test_20000_square_zero_png_bomb_is_refused(client):
    data = zero_png(20_000, 20_000)
    assert len(data) < 2_000_000          # a bomb: small file, 400 million pixels
    error = assert_json_error(upload(client, data), 422, "invalid_image", "file")
    assert "pixels" in error["message"]


def test_truncated_image_is_refused(client, astronaut_png):
    assert_json_error(upload(client, astronaut_png[: len(astronaut_png) // 2]), 422,
                      "invalid_image", "file")


def test_truncated_jpeg_is_refused(client):
    buffer = io.BytesIO()
    Image.new("RGB", (200, 150), (200, 30, 40)).save(buffer, format="JPEG")
    assert_json_error(upload(client, buffer.getvalue()[:300], filename="cut.jpg"), 422,
                      "invalid_image", "file")


def test_html_named_jpg_is_unsupported(client):
    page = b"<!DOCTYPE html><html><script>alert(1)</script></html>"
    assert_json_error(upload(client, page, filename="photo.jpg"), 415,
                      "unsupported_media_type", "file")


@pytest.mark.parametrize("data", [b"", b"GIF89a", b"%PDF-1.7\n" + b"0" * 100,
                                  b'<svg xmlns="http://www.w3.org/2000/svg"/>'])
def test_empty_and_foreign_files_are_unsupported(client, data):
    response = upload(client, data)
    assert response.status_code in (415, 422)
    assert_json_error(response, response.status_code, field="file")


def test_upload_over_max_content_length_is_413(make_app):
    app = make_app(MAX_CONTENT_LENGTH=100_000)
    response = upload(app.test_client(), b"\x89PNG" + b"\x00" * 200_000)
    assert_json_error(response, 413, "too_large")


def test_upload_without_file_field_or_with_extra_field(client, astronaut_png):
    assert_json_error(client.post("/api/v1/images", data={"other": "x"},
                                  content_type="multipart/form-data"), 400,
                      "invalid_request", "other")
    assert_json_error(client.post("/api/v1/images", data={},
                                  content_type="multipart/form-data"), 400,
                      "invalid_request", "file")
    assert_json_error(client.post("/api/v1/images", data=astronaut_png,
                                  content_type="image/png"), 415, "unsupported_media_type")


# ------------------------------------------------------------ identifiers
@pytest.mark.parametrize("path", [
    "/api/v1/images/../../instance/secret_key",
    "/api/v1/images/..%2F..%2Fsecret_key",
    "/api/v1/images/%2e%2e%2f%2e%2e%2fetc%2fpasswd/content",
    "/api/v1/paintings/..%2Fpainterly.sqlite3/painting.png",
    "/api/v1/paintings/' OR '1'='1",
    "/api/v1/paintings/" + "a" * 31 + "G",
    "/api/v1/paintings/" + "A" * 32,
    "/api/v1/presets/..%2F..%2Fserver/thumbnail.png",
    "/static/../server/config.py",
    "/static/..%2Fserver%2Fconfig.py",
])
def test_path_traversal_in_ids_is_not_found(client, path):
    response = client.get(path)
    assert_json_error(response, 404)
    assert b"SECRET" not in response.data and b"import" not in response.data


def test_path_traversal_in_body_id_is_not_found(client):
    response = client.post("/api/v1/paintings", json={"image_id": "../../etc/passwd"})
    assert_json_error(response, 404, "not_found", "image_id")


def test_another_owners_ids_are_not_found(app, client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    painting = start_painting(client, image["id"], max_size=32)
    intruder = app.test_client()
    for path in (image["url"], image["content_url"], painting["links"]["self"],
                 painting["links"]["png"], painting["links"]["svg"],
                 painting["links"]["strokes"]):
        assert_json_error(intruder.get(path), 404, "not_found")
    assert_json_error(intruder.delete(painting["links"]["self"]), 404, "not_found")
    assert_json_error(intruder.post("/api/v1/paintings", json={"image_id": image["id"]}),
                      404, "not_found", "image_id")
    assert intruder.get("/api/v1/paintings").get_json() == {"paintings": []}
    # The owner still sees both.
    assert client.get(painting["links"]["self"]).status_code == 200


def test_forged_session_cookie_is_a_new_owner(app, client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    forger = app.test_client()
    forger.set_cookie("painterly_session", "eyJvd25lciI6IjAwMDAifQ.forged.signature")
    assert_json_error(forger.get(image["url"]), 404, "not_found")


# ------------------------------------------------------------ JSON bodies
def test_ten_megabyte_json_body_is_413(client):
    body = b'{"image_id": "' + b"a" * (10 * 1024 * 1024) + b'"}'
    response = client.post("/api/v1/paintings", data=body, content_type="application/json")
    assert_json_error(response, 413, "too_large")


def test_deeply_nested_json_is_400(client):
    body = "[" * 100_000 + "]" * 100_000
    response = client.post("/api/v1/paintings", data=body, content_type="application/json")
    assert response.status_code in (400, 413)
    assert_json_error(response, response.status_code)


@pytest.mark.parametrize("text, field", [
    ('{"image_id": "%s", "style": {"opacity": NaN}}', "style.opacity"),
    ('{"image_id": "%s", "style": {"stroke_size": Infinity}}', "style.stroke_size"),
    ('{"image_id": "%s", "style": {"stroke_size": -5}}', "style.stroke_size"),
    ('{"image_id": "%s", "style": {"threshold": -0.5}}', "style.threshold"),
    ('{"image_id": "%s", "style": {"layers": -1}}', "style.layers"),
    ('{"image_id": "%s", "style": {"jitter_rgb": 1e308}}', "style.jitter_rgb"),
    ('{"image_id": "%s", "style": {"min_length": 10, "max_length": 2}}', "style.min_length"),
    ('{"image_id": "%s", "seed": -1}', "seed"),
    ('{"image_id": "%s", "seed": 18446744073709551616}', "seed"),
    ('{"image_id": "%s", "max_size": -64}', "max_size"),
    ('{"image_id": "%s", "max_size": 0}', "max_size"),
    ('{"image_id": "%s", "max_size": 100000}', "max_size"),
    ('{"image_id": "%s", "preset": "no-such-preset"}', "preset"),
    ('{"image_id": "%s", "ordering": "hsv:H(min)"}', "ordering"),
    ('{"image_id": "%s", "ordering": "../../etc"}', "ordering"),
    ('{"image_id": "%s", "style": {"direction_source": "sideways"}}', "style.direction_source"),
    ('{"image_id": "%s", "style": {"direction_source": 2}}', "style.direction_source"),
])
def test_bad_values_are_422_naming_the_field(bare_client, astronaut_png, text, field):
    image = upload_ok(bare_client, astronaut_png)
    response = bare_client.post("/api/v1/paintings", data=text % image["id"],
                                content_type="application/json")
    assert_json_error(response, 422, "invalid_value", field)


@pytest.mark.parametrize("text, field", [
    ('{"image_id": "%s", "colour": "red"}', "colour"),
    ('{"image_id": "%s", "style": {"brush": 3}}', "style.brush"),
    ('{"image_id": "%s", "style": {"layers": "3"}}', "style.layers"),
    ('{"image_id": "%s", "style": {"layers": 2.5}}', "style.layers"),
    ('{"image_id": "%s", "style": {"opacity": true}}', "style.opacity"),
    ('{"image_id": "%s", "style": {"opacity": null}}', "style.opacity"),
    ('{"image_id": "%s", "style": [1, 2]}', "style"),
    ('{"image_id": "%s", "seed": 1.5}', "seed"),
    ('{"image_id": "%s", "seed": NaN}', "seed"),
    ('{"image_id": "%s", "seed": "7"}', "seed"),
    ('{"image_id": "%s", "max_size": 64.5}', "max_size"),
    ('{"image_id": "%s", "lighting": "yes"}', "lighting"),
    ('{"image_id": "%s", "ordering": 3}', "ordering"),
    ('{"image_id": "%s", "preset": ["impressionist"]}', "preset"),
    ('{"image_id": 12345, "x": "%s"}', "x"),
    ('{"image_ids": "%s"}', "image_ids"),
    ('{"image_id": "%s", "style": {"direction_source": true}}', "style.direction_source"),
])
def test_unknown_fields_and_wrong_types_are_400_naming_the_field(bare_client, astronaut_png,
                                                                 text, field):
    image = upload_ok(bare_client, astronaut_png)
    response = bare_client.post("/api/v1/paintings", data=text % image["id"],
                                content_type="application/json")
    assert_json_error(response, 400, "invalid_request", field)


@pytest.mark.parametrize("given, stored", [("gradient", 1), ("field", 0), (1, 1)])
def test_a_choice_field_takes_its_name_or_its_number(bare_client, astronaut_png, given,
                                                     stored):
    image = upload_ok(bare_client, astronaut_png)
    response = bare_client.post("/api/v1/paintings", json={
        "image_id": image["id"], "preset": "van-gogh", "style": {"direction_source": given}})
    assert response.status_code == 202, response.get_data(as_text=True)
    assert response.get_json()["parameters"]["style"]["direction_source"] == stored


def test_missing_image_id_and_non_object_bodies(bare_client):
    assert_json_error(bare_client.post("/api/v1/paintings", json={}), 400, "invalid_request",
                      "image_id")
    assert_json_error(bare_client.post("/api/v1/paintings", json=[1, 2]), 400,
                      "invalid_request")
    assert_json_error(bare_client.post("/api/v1/paintings", data="{not json",
                                       content_type="application/json"), 400, "invalid_json")
    assert_json_error(bare_client.post("/api/v1/paintings", data=b"\xff\xfe",
                                       content_type="application/json"), 400, "invalid_json")
    assert_json_error(bare_client.post("/api/v1/paintings", data="image_id=x",
                                       content_type="application/x-www-form-urlencoded"),
                      415, "unsupported_media_type")


# --------------------------------------------------------------- routing
def test_unknown_routes_and_methods_are_json(client):
    assert_json_error(client.get("/api/v1/nothing-here"), 404, "not_found")
    assert_json_error(client.get("/no/such/page"), 404, "not_found")
    response = client.put("/api/v1/paintings")
    assert_json_error(response, 405, "method_not_allowed")
    assert "GET" in response.headers["Allow"]
    assert_json_error(client.delete("/api/v1/images"), 405, "method_not_allowed")
    assert_json_error(client.get("/api/v1/paintings?limit=0"), 400, "invalid_request", "limit")


def test_unexpected_errors_are_json_without_traceback(make_app):
    app = make_app()

    @app.get("/boom")
    def boom():
        raise RuntimeError("secret internal detail")

    response = app.test_client().get("/boom")
    assert_json_error(response, 500, "internal_error")
    assert b"secret internal detail" not in response.data
    assert b"Traceback" not in response.data


def test_unreachable_database_is_503(make_app):
    from server.db import Database

    app = make_app()
    client = app.test_client()
    assert client.get("/healthz").status_code == 200
    # The database goes away: nothing listens on port 1.
    app.extensions["painterly.db"] = Database(
        "postgresql+psycopg://postgres@127.0.0.1:1/test?connect_timeout=2")
    health = client.get("/healthz")
    assert health.status_code == 503
    body = health.get_json()
    assert body["database"] == "unavailable" and body["broker"] == "ok"
    assert body["error"]["code"] == "unavailable"
    assert_json_error(client.get("/api/v1/paintings"), 503, "unavailable")


def test_unreachable_broker_is_503_and_the_job_fails(make_app, astronaut_png):
    app = make_app(BROKER_URL="redis://127.0.0.1:1/0")
    client = app.test_client()
    health = client.get("/healthz")
    assert health.status_code == 503 and health.get_json()["broker"] == "unavailable"
    image = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/paintings", json={"image_id": image["id"]})
    assert_json_error(response, 503, "unavailable")
    listed = client.get("/api/v1/paintings").get_json()["paintings"]
    assert [p["status"] for p in listed] == ["failed"]
    assert listed[0]["error"]["code"] == "broker_unavailable"


# ------------------------------------------------------- many frames
@pytest.mark.parametrize("make", [tiff_pages, gif_frames], ids=["tiff", "gif"])
def test_5000_page_file_is_refused_after_counting_101_frames(client, monkeypatch, make):
    from painter import imageio

    walked = []
    count_frames = imageio.count_frames

    def spy(im, *, cap):
        frames = count_frames(im, cap=cap)
        walked.append((cap, frames))
        return frames

    monkeypatch.setattr(imageio, "count_frames", spy)
    data = make(5_000)
    error = assert_json_error(upload(client, data, filename="pages.tif"), 422,
                              "invalid_image", "file")
    assert "at least 101 frames, more than the limit of 100" in error["message"]
    assert walked == [(100, 101)]          # counting stopped at cap + 1
    assert upload(client, make(3)).status_code == 201


# --------------------------------------------------- headers and error shapes
def test_pages_have_a_csp_and_cannot_be_framed(client):
    for path in ("/", "/api/v1/paintings", "/no/such/page"):
        response = client.get(path)
        csp = response.headers["Content-Security-Policy"]
        assert "frame-ancestors 'none'" in csp and "default-src 'self'" in csp
        assert "'unsafe-inline'" not in csp.split("script-src")[1].split(";")[0]
        assert response.headers["X-Frame-Options"] == "DENY"


def test_downloads_are_attachments_in_a_sandbox(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    response = client.get(image["content_url"])
    assert response.status_code == 200
    assert response.headers["Content-Disposition"].startswith("attachment;")
    assert "sandbox" in response.headers["Content-Security-Policy"]
    assert "default-src 'none'" in response.headers["Content-Security-Policy"]


@pytest.mark.parametrize("path", ["/api/v1//paintings", "/api/v1/paintings//",
                                  "/static//js/main.js", "/api//v1/openapi.json"])
def test_double_slashes_are_json_404_not_html_redirects(client, path):
    response = client.get("/", environ_overrides={"PATH_INFO": path})
    assert_json_error(response, 404, "not_found")


def test_leading_double_slash_is_the_path_itself(client):
    # Werkzeug reads "//api/v1/paintings" as "/api/v1/paintings": no redirect either.
    response = client.get("/", environ_overrides={"PATH_INFO": "//api/v1/paintings"})
    assert response.status_code == 200 and response.is_json


def _multipart(parts):
    boundary = "b0undary"
    body = b"".join(
        f'--{boundary}\r\nContent-Disposition: form-data; name="{name}"'
        f'{"; filename=" + chr(34) + "x.png" + chr(34) if data is not None else ""}\r\n\r\n'
        .encode() + (data if data is not None else b"v") + b"\r\n"
        for name, data in parts) + f"--{boundary}--\r\n".encode()
    return body, f"multipart/form-data; boundary={boundary}"


def test_too_many_multipart_parts_quote_the_parts_limit(client, astronaut_png):
    body, content_type = _multipart([("file", astronaut_png)] + [(f"f{i}", None)
                                                                 for i in range(1_200)])
    error = assert_json_error(client.post("/api/v1/images", data=body,
                                          content_type=content_type), 413, "too_large")
    assert "more than 16 parts" in error["message"]
    assert "bytes at most" not in error["message"]


def test_a_second_file_part_is_refused(client, astronaut_png):
    body, content_type = _multipart([("file", astronaut_png), ("file", astronaut_png)])
    error = assert_json_error(client.post("/api/v1/images", data=body,
                                          content_type=content_type), 400, "invalid_request",
                              "file")
    assert "more than one" in error["message"].lower()
    assert client.get("/api/v1/paintings").get_json() == {"paintings": []}


def test_waitress_answers_bodies_over_the_limit_in_json(make_app):
    import http.client
    import json
    import threading

    from server.wsgi import make_server

    app = make_app(MAX_CONTENT_LENGTH=100_000)
    server = make_server(app, host="127.0.0.1", port=0, threads=2)
    stop = threading.Event()

    def run():                       # waitress's loop, stopped and closed in its thread
        while not stop.is_set():
            server.asyncore.loop(timeout=0.05, map=server._map, count=1)
        server.close()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        for headers, body in (({"Content-Length": "5000000"}, b"x" * 1000),
                              ({"Transfer-Encoding": "chunked"},
                               b"".join(b"10000\r\n" + b"x" * 0x10000 + b"\r\n"
                                        for _ in range(3)) + b"0\r\n\r\n")):
            conn = http.client.HTTPConnection("127.0.0.1", server.effective_port, timeout=30)
            conn.putrequest("POST", "/api/v1/images")
            conn.putheader("Content-Type", "multipart/form-data; boundary=x")
            for key, value in headers.items():
                conn.putheader(key, value)
            conn.endheaders()
            try:
                conn.send(body)
            except OSError:
                pass                         # refused before the body was read
            response = conn.getresponse()
            assert response.status == 413
            assert response.getheader("Content-Type") == "application/json"
            error = json.loads(response.read())["error"]
            assert error["code"] == "too_large" and "100,000 bytes at most" in error["message"]
            conn.close()
    finally:
        stop.set()
        thread.join(10)
