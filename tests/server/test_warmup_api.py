"""The engine's warm-up at start: /healthz reports it, paintings asked meanwhile finish."""

from __future__ import annotations

import threading
import time

from serverkit import (
    HttpClient,
    free_port,
    log_tail,
    spawn,
    start_painting,
    stop,
    upload_ok,
    wait_for,
)

from server.warmup import start_warmup


def _engine(client):
    response = client.get("/healthz")
    assert response.status_code == 200
    body = response.get_json()
    return body["engine"], body["warmup"]


def _until(predicate, timeout=120):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def test_an_app_without_warm_up_reports_ready(bare_client):
    assert _engine(bare_client) == ("ready", {"state": "ready"})


def test_warm_up_goes_from_warming_to_ready_and_paints_meanwhile(client, app, astronaut_png):
    release = threading.Event()
    warmup = start_warmup(app, painters=["layered"], after=lambda: release.wait(120))
    try:
        state, detail = _engine(client)
        assert state == "warming" and detail["state"] == "warming"
        # A painting asked for while warming is queued and finishes.
        image = upload_ok(client, astronaut_png)
        painting = start_painting(client, image["id"], max_size=47, seed=3)
        body = wait_for(client, painting["id"])
        assert body["status"] == "done", body
        _until(lambda: _engine(client)[1]["done"] == _engine(client)[1]["total"] > 0)
        assert _engine(client)[0] == "warming"          # held by `after`
    finally:
        release.set()
    assert warmup.wait(120)
    state, detail = _engine(client)
    assert state == "ready"
    assert detail["done"] == detail["total"] > 1 and detail["seconds"] > 0


def test_a_failed_warm_up_is_reported_and_leaves_the_server_healthy(bare_app):
    def broken():
        raise RuntimeError("no thumbnails today")

    warmup = start_warmup(bare_app, painters=[], after=broken)
    assert warmup.wait(60)
    client = bare_app.test_client()
    state, detail = _engine(client)
    assert state == "failed" and detail["state"] == "failed"
    assert client.get("/healthz").get_json()["status"] == "ok"


def test_an_unknown_painter_fails_the_warm_up_not_the_server(bare_app):
    warmup = start_warmup(bare_app, painters=["no-such-painter"])
    assert warmup.wait(60)
    assert _engine(bare_app.test_client())[0] == "failed"


def test_painterly_serve_warms_up_at_start(make_app, astronaut_png, tmp_path):
    app = make_app()
    port = free_port()
    http = HttpClient(f"http://127.0.0.1:{port}")
    log = tmp_path / "serve.log"
    server = spawn("serve", app, log, "--port", str(port), "--concurrency", "1",
                   "--loglevel", "INFO", WARMUP_PAINTERS='["layered", "oil"]')
    try:
        http.wait_until_up(server)
        seen = set()
        deadline = time.monotonic() + 600
        while True:
            status, body = http.json("GET", "/healthz")
            assert status == 200, (body, log_tail(log))
            seen.add(body["engine"])
            if body["engine"] != "warming":
                break
            assert time.monotonic() < deadline, log_tail(log)
            time.sleep(0.1)
        assert body["engine"] == "ready", (body, log_tail(log))
        assert body["warmup"]["done"] == body["warmup"]["total"] > 1
        status, image = http.upload(astronaut_png)
        assert status == 201
        status, painting = http.json("POST", "/api/v1/paintings",
                                     {"image_id": image["id"], "max_size": 40})
        assert status == 202
        assert http.wait_for(painting["id"])["status"] == "done", log_tail(log)
    finally:
        stop(server)
    assert "engine warmed up" in log.read_text(encoding="utf-8", errors="replace")
