"""The HTTP API v1 with a real Celery worker, on every backend.

Each test runs on ``embedded`` (SQLite + filesystem transport), ``redis``
(SQLite + Redis), ``postgres`` (PostgreSQL + filesystem transport) and
``scaleout`` (PostgreSQL + Redis); a missing service skips its variants with
the reason.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image
from serverkit import (
    assert_json_error,
    png_bytes,
    start_painting,
    upload,
    upload_ok,
    wait_for,
)

pytestmark = pytest.mark.parametrize("backend", ["embedded", "redis", "postgres", "scaleout"],
                                     indirect=True, scope="module")


def _png_size(data):
    with Image.open(io.BytesIO(data)) as im:
        assert im.format == "PNG"
        im.load()
        return im.size


def test_health_reports_database_and_broker(client):
    response = client.get("/healthz")
    assert response.status_code == 200
    assert response.get_json() == {"status": "ok", "database": "ok", "broker": "ok",
                                   "engine": "ready", "warmup": {"state": "ready"}}


def test_upload_is_stored_as_uploaded_and_served(client, astronaut_png):
    body = upload_ok(client, astronaut_png)
    assert set(body) >= {"id", "width", "height", "url", "content_url", "display_url",
                         "thumbnail_url", "created_at"}
    assert len(body["id"]) == 32 and int(body["id"], 16) >= 0
    assert (body["width"], body["height"]) == (96, 96)
    again = client.get(body["url"])
    assert again.status_code == 200 and again.get_json() == body
    content = client.get(body["content_url"])
    assert content.status_code == 200 and content.mimetype == "image/png"
    assert content.data == astronaut_png            # the original bytes, not a re-encode
    assert _png_size(content.data) == (96, 96)
    # Conditional GET of an immutable blob.
    etag = content.headers["ETag"]
    assert client.get(body["content_url"], headers={"If-None-Match": etag}).status_code == 304


def test_upload_keeps_the_original_and_applies_exif_orientation(client):
    from painter.imageio import load_image

    pixels = np.zeros((20, 40, 3), np.uint8)
    pixels[:, :20] = 255
    exif = Image.Exif()
    exif[0x0112] = 6            # orientation: rotate 90° clockwise to display
    exif[0x010E] = "own description"
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="JPEG", exif=exif.tobytes(), quality=95)
    body = upload_ok(client, buffer.getvalue(), filename="photo.jpg")
    assert (body["width"], body["height"]) == (20, 40)
    content = client.get(body["content_url"])
    assert content.mimetype == "image/jpeg" and content.data == buffer.getvalue()
    # The engine sees it turned: white (the stored left half) is now the top half.
    photo = load_image(content.data)
    assert photo.shape == (40, 20, 3)
    assert photo[:18].mean() > 0.9 and photo[22:].mean() < 0.1
    # A browser applies a JPEG's orientation itself: the display copy is the original.
    assert client.get(body["display_url"]).data == buffer.getvalue()


def test_presets_list_every_preset_with_full_style(client):
    from painter.style import PRESETS, Style

    response = client.get("/api/v1/presets")
    assert response.status_code == 200
    body = response.get_json()
    assert [p["name"] for p in body["presets"]] == list(PRESETS)
    for entry in body["presets"]:
        preset = PRESETS[entry["name"]]
        assert entry["style"] == preset.style.to_dict()
        assert entry["label"] == preset.label and entry["description"] == preset.description
        assert entry["thumbnail_url"] == f"/api/v1/presets/{preset.name}/thumbnail.png"
    assert body["parameters"] == json.loads(json.dumps(Style.parameter_info()))


def test_preset_thumbnail_is_painted_once_and_cached(client, app):
    from sqlalchemy import func, select

    from server.db import database
    from server.models import Blob

    first = client.get("/api/v1/presets/pointillist/thumbnail.png")
    assert first.status_code == 200 and first.mimetype == "image/png"
    assert max(_png_size(first.data)) == app.config["THUMBNAIL_SIZE"]
    second = client.get("/api/v1/presets/pointillist/thumbnail.png")
    assert second.data == first.data
    with database(app).session() as session:
        count = session.scalar(select(func.count()).select_from(Blob)
                               .where(Blob.kind == "thumbnail"))
    assert count == 1
    assert_json_error(client.get("/api/v1/presets/no-such-preset/thumbnail.png"), 404,
                      "not_found")


def _result_kinds(app, job_id):
    from sqlalchemy import select

    from server.db import database
    from server.models import Result

    with database(app).session() as session:
        return sorted(session.scalars(select(Result.kind).where(Result.job_id == job_id)))


def test_paint_end_to_end(app, client, astronaut_png_any):
    from painter.strokes import StrokeSet

    photo_png, (height, width) = astronaut_png_any
    # Painted with the longest side at 64 and the aspect ratio kept.
    factor = 64 / max(height, width)
    size = (round(width * factor), round(height * factor))
    image = upload_ok(client, photo_png)
    response = client.post("/api/v1/paintings",
                           json={"image_id": image["id"], "preset": "impressionist",
                                 "seed": 7, "max_size": 64, "style": {"opacity": 0.9}})
    assert response.status_code == 202
    queued = response.get_json()
    assert response.headers["Location"] == queued["links"]["self"]
    assert queued["status"] in ("queued", "running")
    for kind in ("png", "svg", "strokes"):
        response = client.get(queued["links"][kind])
        if response.status_code == 200:       # the worker was quicker than this request
            assert client.get(queued["links"]["self"]).get_json()["status"] == "done"
        else:
            assert_json_error(response, 409, "not_ready")
    done = wait_for(client, queued["id"])
    assert done["status"] == "done", done
    assert done["progress"] == 1.0 and done["error"] is None
    assert done["started_at"] and done["finished_at"]
    assert done["timings"]["total"] > 0 and done["timings"]["server_paint"] > 0
    params = done["parameters"]
    assert params["seed"] == 7 and params["max_size"] == 64 and params["ordering"] == "random"
    assert params["style"]["opacity"] == 0.9 and params["style"]["stroke_size"] == 16
    assert (done["width"], done["height"]) == size
    # Done means the PNG and the stroke set are stored; SVG and JSON follow
    # on their first download and are kept.
    assert _result_kinds(app, done["id"]) == ["png", "strokeset"]
    png = client.get(done["links"]["png"])
    assert png.status_code == 200 and png.mimetype == "image/png"
    assert _png_size(png.data) == size
    svg = client.get(done["links"]["svg"])
    assert svg.status_code == 200 and svg.mimetype == "image/svg+xml"
    assert b"<svg" in svg.data[:500]
    strokes = client.get(done["links"]["strokes"])
    assert strokes.status_code == 200 and strokes.mimetype == "application/json"
    stroke_set = StrokeSet.from_json(strokes.data)
    assert len(stroke_set) == done["stroke_count"] > 0
    assert (stroke_set.width, stroke_set.height) == size
    assert _result_kinds(app, done["id"]) == ["png", "strokes", "strokeset", "svg"]
    again = client.get(done["links"]["svg"])
    assert again.data == svg.data and again.headers["ETag"] == svg.headers["ETag"]
    assert client.get(done["links"]["strokes"],
                      headers={"If-None-Match": strokes.headers["ETag"]}).status_code == 304


def test_same_seed_same_painting(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    ids = [start_painting(client, image["id"], preset="pointillist", seed=11,
                          max_size=48)["id"] for _ in range(2)]
    pngs = []
    for painting_id in ids:
        assert wait_for(client, painting_id)["status"] == "done"
        pngs.append(client.get(f"/api/v1/paintings/{painting_id}/painting.png").data)
    assert pngs[0] == pngs[1]


def test_seed_is_chosen_and_recorded_when_omitted(bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)
    body = start_painting(bare_client, image["id"])
    assert isinstance(body["parameters"]["seed"], int) and body["parameters"]["seed"] >= 0
    assert body["parameters"]["max_size"] == 64      # the configured default
    assert body["parameters"]["preset"] == "impressionist"


def test_results_are_409_until_done(bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"])
    assert painting["status"] == "queued" and painting["progress"] == 0
    for kind in ("png", "svg", "strokes"):
        assert_json_error(bare_client.get(painting["links"][kind]), 409, "not_ready")


def test_list_is_newest_first_and_owner_only(bare_app, bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)
    ids = [start_painting(bare_client, image["id"], seed=i)["id"] for i in range(3)]
    listed = bare_client.get("/api/v1/paintings").get_json()["paintings"]
    assert [p["id"] for p in listed] == ids[::-1]
    assert [p["id"] for p in
            bare_client.get("/api/v1/paintings?limit=2").get_json()["paintings"]] == ids[:0:-1]
    other = bare_app.test_client()
    assert other.get("/api/v1/paintings").get_json() == {"paintings": []}


def test_delete_cancels_active_and_deletes_finished(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    painting = start_painting(client, image["id"], max_size=32)
    done = wait_for(client, painting["id"])
    assert done["status"] == "done"
    response = client.delete(f"/api/v1/paintings/{painting['id']}")
    assert response.status_code == 204
    assert_json_error(client.get(f"/api/v1/paintings/{painting['id']}"), 404, "not_found")
    assert_json_error(client.get(done["links"]["png"]), 404)


def test_delete_of_queued_painting_cancels_it(bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"])
    response = bare_client.delete(f"/api/v1/paintings/{painting['id']}")
    assert response.status_code == 202
    assert response.get_json()["status"] == "cancelled"
    assert bare_client.get(painting["links"]["self"]).get_json()["status"] == "cancelled"
    # A second DELETE removes the cancelled job.
    assert bare_client.delete(f"/api/v1/paintings/{painting['id']}").status_code == 204


def test_cancelled_queued_job_is_never_painted(bare_app, bare_client, astronaut_png):
    from server.paintings import worker

    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"])
    bare_client.delete(painting["links"]["self"])
    # The job's message is still on the broker: its delivery does nothing.
    with bare_app.app_context():
        assert worker.run_job(painting["id"]) == worker.Outcome.SKIPPED
    body = bare_client.get(painting["links"]["self"]).get_json()
    assert body["status"] == "cancelled" and body["started_at"] is None
    assert body["attempts"] == 0


def test_tokens_identify_programs(app, astronaut_png):
    anonymous = app.test_client(use_cookies=False)
    response = anonymous.post("/api/v1/tokens")
    assert response.status_code == 201
    token = response.get_json()
    assert set(token) == {"token", "owner_id"} and len(token["owner_id"]) == 32
    mine = {"Authorization": f"Bearer {token['token']}"}
    image = upload_ok(anonymous, astronaut_png, headers=mine)
    assert anonymous.get(image["url"], headers=mine).status_code == 200
    # Without the token, or with another one, the image does not exist.
    assert_json_error(anonymous.get(image["url"]), 404, "not_found")
    other = {"Authorization": "Bearer " + anonymous.post("/api/v1/tokens").get_json()["token"]}
    assert_json_error(anonymous.get(image["url"], headers=other), 404, "not_found")
    assert_json_error(anonymous.get(image["url"], headers={"Authorization": "Bearer nope"}),
                      401, "unauthorized")
    assert_json_error(anonymous.get(image["url"], headers={"Authorization": "Basic eDp5"}),
                      401, "unauthorized")
    assert_json_error(anonymous.post("/api/v1/tokens", json={"label": "x"}), 400,
                      "invalid_request", "label")


def test_browser_session_cookie_identifies_owner(app, astronaut_png):
    browser = app.test_client()
    page_visit = browser.get("/api/v1/paintings")
    assert "painterly_session" in page_visit.headers.get("Set-Cookie", "")
    assert "HttpOnly" in page_visit.headers["Set-Cookie"]
    image = upload_ok(browser, astronaut_png)
    assert browser.get(image["url"]).status_code == 200
    token = browser.post("/api/v1/tokens").get_json()
    # A token made from a session belongs to the session's owner.
    assert browser.get(image["url"], headers={
        "Authorization": f"Bearer {token['token']}"}).status_code == 200


def test_upload_of_png_with_alpha_and_gif(client):
    rgba = np.zeros((10, 12, 4), np.uint8)
    rgba[..., 3] = 0
    from painter.imageio import load_image

    body = upload_ok(client, png_bytes(rgba))
    # Stored as uploaded; the engine composites the alpha over white.
    assert client.get(body["content_url"]).data == png_bytes(rgba)
    assert np.all(load_image(client.get(body["content_url"]).data) == 1.0)
    buffer = io.BytesIO()
    Image.new("P", (8, 6)).save(buffer, format="GIF")
    assert (upload_ok(client, buffer.getvalue(), filename="a.gif")["width"]) == 8


def test_upload_error_is_reported(client):
    error = assert_json_error(upload(client, b"<html><body>hi</body></html>",
                                     filename="photo.jpg"), 415, "unsupported_media_type")
    assert error["field"] == "file"


def test_server_paints_exactly_what_the_engine_paints(client, astronaut_png_any):
    from painter.imageio import load_image, resize_to_max
    from painter.painters.layered import paint
    from painter.style import Style

    image = upload_ok(client, astronaut_png_any[0])
    painting = start_painting(client, image["id"], preset="expressionist", seed=21,
                              max_size=48, ordering="hsv:S(max)H(warm)V(min)@30",
                              style={"jitter_value": 0.2})
    done = wait_for(client, painting["id"])
    assert done["status"] == "done", done
    params = done["parameters"]
    assert params["ordering"] == "hsv:S(max)H(warm)V(min)@30"
    photo = resize_to_max(load_image(client.get(image["content_url"]).data), 48)
    expected = paint(photo, Style.from_dict(params["style"]), seed=21,
                     ordering=params["ordering"], lighting=True)
    assert client.get(done["links"]["strokes"]).data.decode() == expected.strokes_json()
    assert client.get(done["links"]["svg"]).data.decode() == expected.to_svg()
    served = load_image(client.get(done["links"]["png"]).data)
    assert np.array_equal(served, load_image(expected.to_png()))


def test_choice_parameters_accept_their_names(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    ok = client.post("/api/v1/paintings", json={
        "image_id": image["id"], "preset": "van-gogh", "max_size": 48,
        "style": {"direction_source": "gradient"}})
    assert ok.status_code == 202, ok.get_data(as_text=True)
    done = wait_for(client, ok.get_json()["id"])
    assert done["status"] == "done" and done["parameters"]["style"]["direction_source"] == 1
    bad = client.post("/api/v1/paintings", json={
        "image_id": image["id"], "style": {"direction_source": "sideways"}})
    assert bad.status_code == 422
    error = bad.get_json()["error"]
    assert "direction_source" in error["message"] and "gradient" in error["message"]
