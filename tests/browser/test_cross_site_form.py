"""A cross-site form POST in Chromium (issue 18): a page on another port of the same host (same
site, so the SameSite=Lax session cookie goes along) submits a text/plain form to the victim's
``/evolutions/{id}/finish``; the server refuses it (403 ``cross_site_request``) and no painting is
started, while the studio's own same-origin fetches keep working."""

from __future__ import annotations

import http.server
import threading

import pytest


@pytest.fixture
def attacker():
    """A page server on another free port of 127.0.0.1: ``attacker(html)`` -> its URL."""
    pages = {}

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self):
            body = pages.get(self.path, "").encode()
            self.send_response(200 if body else 404)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()

    def serve(html):
        pages["/attack.html"] = html
        return f"http://127.0.0.1:{httpd.server_port}/attack.html"

    yield serve
    httpd.shutdown()
    thread.join(10)


def test_a_cross_site_form_post_cannot_finish_the_victims_evolution(page, live_server, attacker,
                                                                    astronaut_png, console):
    page.goto("/")                              # the victim's session cookie
    with open(astronaut_png, "rb") as fh:
        image = page.request.post("/api/v1/images", multipart={
            "file": {"name": "a.png", "mimeType": "image/png", "buffer": fh.read()}}).json()
    evo = page.request.post("/api/v1/evolutions", data={"image_id": image["id"]}).json()
    assert evo["painting_id"] is None
    # The studio's own pages still send unsafe requests (same-origin fetch: 409, not 403).
    console.allow_refused("/undo")
    status = page.evaluate(f"""fetch('/api/v1/evolutions/{evo["id"]}/undo', {{method: 'POST'}})
                               .then((r) => r.status)""")
    assert status == 409

    target = f"{live_server}/api/v1/evolutions/{evo['id']}/finish"
    console.allow_refused("/finish")
    console.allow_refused("/favicon.ico")           # asked for by the attacker's page
    url = attacker(f"""<!doctype html><form method="POST" action="{target}" enctype="text/plain">
        <input name="x" value="y"></form><script>document.forms[0].submit()</script>""")
    with page.expect_response(target) as caught:
        page.goto(url)
    response = caught.value
    assert response.status == 403
    sent = response.request.all_headers()
    assert "painterly_session=" in sent.get("cookie", "")     # SameSite=Lax let it through
    assert sent.get("origin", "").startswith("http://127.0.0.1:")
    assert sent.get("sec-fetch-site", "same-site") == "same-site"
    assert response.json()["error"]["code"] == "cross_site_request"

    after = page.request.get(f"/api/v1/evolutions/{evo['id']}").json()
    assert after["painting_id"] is None
    assert page.request.get("/api/v1/paintings").json() == {"paintings": []}
