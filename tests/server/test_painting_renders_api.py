"""Exports of a done painting (issue 16, items 8 and 9): PNG / JPEG / WebP at 1x,
re-rendered from its strokes at 2x and 4x, its time-lapse as animated WebP and
MP4, all with file names people keep, through the export task (202 +
Retry-After) for the re-renders, and their caps as 4xx JSON."""

from __future__ import annotations

import io
import itertools
import pathlib
import tempfile

import numpy as np
import pytest
from PIL import Image
from serverkit import assert_json_error, start_painting, upload_ok

GRACE_HOPPER = pathlib.Path(__file__).parents[1] / "data" / "grace_hopper.jpg"


def _decode(data):
    from painter.imageio import load_image

    return load_image(data)


def _painting(app, client, **fields):
    from server.paintings.worker import Outcome, run_job

    image = upload_ok(client, GRACE_HOPPER.read_bytes(), filename="grace.jpg")
    fields = {"preset": "impressionist", "seed": 7, "max_size": 83, **fields}
    painting = start_painting(client, image["id"], **fields)
    with app.app_context():
        assert run_job(painting["id"]) == Outcome.DONE
    return client.get(painting["links"]["self"]).get_json()


@pytest.fixture
def built(bare_app, monkeypatch):
    """``(app, client, build)``: ``build(response)`` runs the export task a 202 asked for."""
    from server.paintings import exports

    published = []
    monkeypatch.setattr(exports, "_publish", lambda *args: published.append(args))
    client = bare_app.test_client()

    def build(response):
        assert response.status_code == 202, response.get_data(as_text=True)[:300]
        assert int(response.headers["Retry-After"]) >= 1
        body = response.get_json()
        assert body["status"] == "building" and published[-1] == (body["painting_id"],
                                                                  body["kind"])
        with bare_app.app_context():
            assert exports.build_export(*published[-1]) == "done"
        return body["kind"]

    return bare_app, client, build


def _disposition(response):
    return response.headers["Content-Disposition"]


def test_formats_at_1x_decode_and_carry_their_names(built):
    app, client, _ = built
    painting = _painting(app, client)
    png = client.get(painting["links"]["png"])
    assert _disposition(png) == 'attachment; filename="painterly-impressionist-7.png"'
    reference = _decode(png.data)
    assert reference.shape[:2] == (painting["height"], painting["width"]) != (83, 83)
    for fmt, media_type, ext in (("jpeg", "image/jpeg", "jpg"), ("webp", "image/webp", "webp"),
                                 ("png", "image/png", "png")):
        response = client.get(painting["links"]["export"], query_string={"format": fmt})
        assert response.status_code == 200 and response.mimetype == media_type
        assert _disposition(response) == f'attachment; filename="painterly-impressionist-7.{ext}"'
        assert np.abs(_decode(response.data) - reference).mean() < 0.02
    assert _disposition(client.get(painting["links"]["svg"])).endswith(
        '"painterly-impressionist-7.svg"')
    assert _disposition(client.get(painting["links"]["strokes"])).endswith(
        '"painterly-impressionist-7.json"')


def test_a_2x_export_is_the_same_painting_with_twice_the_pixels(built):
    from painter.imageio import resize_area

    app, client, build = built
    painting = _painting(app, client)
    reference = _decode(client.get(painting["links"]["png"]).data)
    url = painting["links"]["export"]
    assert build(client.get(url, query_string={"scale": 2})) == "png@2x"
    response = client.get(url, query_string={"scale": 2})
    assert response.status_code == 200 and response.mimetype == "image/png"
    assert _disposition(response) == 'attachment; filename="painterly-impressionist-7-2x.png"'
    big = _decode(response.data)
    h, w = reference.shape[:2]
    assert big.shape == (2 * h, 2 * w, 3)
    down = resize_area(big, (w, h))
    assert np.abs(down - reference).mean() < 0.04
    # Strokes at the same relative places: no shift matches better than none.
    def error(dy, dx):
        a = down[2 + dy:h - 2 + dy, 2 + dx:w - 2 + dx]
        return np.abs(a - reference[2:h - 2, 2:w - 2]).mean()
    assert all(error(0, 0) < error(dy, dx) for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0)))
    # A WebP at 4x goes through the same task, and decodes.
    assert build(client.get(url, query_string={"scale": 4, "format": "webp"})) == "webp@4x"
    response = client.get(url, query_string={"scale": 4, "format": "webp"})
    assert response.mimetype == "image/webp"
    assert _decode(response.data).shape == (4 * h, 4 * w, 3)
    assert _disposition(response).endswith('"painterly-impressionist-7-4x.webp"')


def test_the_time_lapse_replays_the_strokes_and_ends_on_the_painting(built):
    import cv2

    from painter.imageio import resize_area

    app, client, build = built
    painting = _painting(app, client, preset="pointillist", seed=11)
    reference = _decode(client.get(painting["links"]["png"]).data)
    url = painting["links"]["timelapse_webp"]
    assert build(client.get(url)) == "timelapse.webp"
    response = client.get(url)
    assert response.status_code == 200 and response.mimetype == "image/webp"
    assert _disposition(response).endswith('"painterly-pointillist-11-timelapse.webp"')
    with Image.open(io.BytesIO(response.data)) as im:
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), np.float32) / 255)
        durations = im.info.get("duration")
    assert 3 <= len(frames) <= 96 and durations is not None
    last = frames[-1]
    assert last.shape == reference.shape
    assert np.abs(last - reference).mean() < 0.03
    # Painted progressively: from the bare canvas, closer to the result as it goes.
    distance = [np.abs(f - last).mean() for f in frames]
    quarters = [distance[round(q * (len(frames) - 1))] for q in (0, 0.25, 0.5, 0.75, 1)]
    assert quarters[0] > 0.2 and all(a > b for a, b in itertools.pairwise(quarters))
    assert all(a >= b - 0.02 for a, b in itertools.pairwise(distance))

    mp4 = painting["links"]["timelapse_mp4"]
    assert build(client.get(mp4)) == "timelapse.mp4"
    response = client.get(mp4)
    assert response.mimetype == "video/mp4"
    assert _disposition(response).endswith('"painterly-pointillist-11-timelapse.mp4"')
    with tempfile.NamedTemporaryFile(suffix=".mp4") as fh:
        fh.write(response.data)
        fh.flush()
        capture = cv2.VideoCapture(fh.name)
        count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        ok, first = capture.read()
        capture.release()
    assert ok and count > len(frames)         # the finished painting is held
    first = resize_area(first[..., ::-1].astype(np.float32) / 255, last.shape[1::-1])
    assert np.abs(first - frames[0]).mean() < 0.06


def test_exports_are_refused_with_json(built, make_app):
    app, client, _ = built
    painting = _painting(app, client)
    url = painting["links"]["export"]
    assert_json_error(client.get(url, query_string={"format": "gif"}), 400, "invalid_request")
    assert_json_error(client.get(url, query_string={"scale": "3"}), 400, "invalid_request")
    assert client.get(f"{painting['links']['self']}/timelapse.gif").status_code == 404
    small = make_app(EXPORT_MAX_PIXELS=4 * painting["width"] * painting["height"] - 1)
    small_client = small.test_client()
    other = _painting(small, small_client)
    error = assert_json_error(small_client.get(other["links"]["export"],
                                               query_string={"scale": 2}), 422,
                              "export_too_large")
    assert error["field"] == "scale" and "limit" in error["message"]
    # Oil paintings stamp their strokes their own way: no re-render.
    assert painting["replayable"] is True
    oil = _painting(app, client, painter="oil", preset="oil")
    assert oil["replayable"] is False
    assert_json_error(client.get(oil["links"]["timelapse_webp"]), 422, "not_replayable")
    assert_json_error(client.get(oil["links"]["export"], query_string={"scale": 2}), 422,
                      "not_replayable")
    assert client.get(oil["links"]["export"], query_string={"format": "jpeg"}).status_code == 200
    # Not done yet: 409.
    image = upload_ok(client, GRACE_HOPPER.read_bytes(), filename="grace.jpg")
    queued = start_painting(client, image["id"], max_size=40)
    assert_json_error(client.get(queued["links"]["timelapse_webp"]), 409, "not_ready")
