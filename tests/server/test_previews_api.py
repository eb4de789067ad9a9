"""Studio previews: POST /api/v1/previews (bounded, deterministic, superseded per
stream, fair across owners) and preset thumbnails painted from the user's photo."""

from __future__ import annotations

import io
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from serverkit import png_bytes, upload_ok

from server.errors import ApiError
from server.previews.gate import PreviewGate, Stopped

GRACE = Path(__file__).resolve().parents[1] / "data" / "grace_hopper.jpg"


@pytest.fixture(scope="module")
def grace_png():
    """grace_hopper at an odd, non-square size (151 x 129)."""
    image = Image.open(GRACE).convert("RGB").resize((129, 151), Image.LANCZOS)
    return png_bytes(np.asarray(image))


@pytest.fixture
def photo(bare_client, grace_png):
    return upload_ok(bare_client, grace_png, filename="grace.png")


def _preview(client, image_id, **fields):
    return client.post("/api/v1/previews", json={"image_id": image_id, **fields})


def _pixels(response):
    assert response.status_code == 200, response.get_data(as_text=True)
    assert response.mimetype == "image/png"
    return np.asarray(Image.open(io.BytesIO(response.data)).convert("RGB"))


def test_a_preview_is_the_photo_painted_small_and_the_same_request_gives_the_same_bytes(
        bare_client, photo):
    first = _preview(bare_client, photo["id"], max_size=1024, size=64, seed=5,
                     params={"stroke_size": 24})
    pixels = _pixels(first)
    assert pixels.shape == (64, 55, 3)           # 151 x 129 photo, long side 64
    again = _preview(bare_client, photo["id"], max_size=1024, size=64, seed=5,
                     params={"stroke_size": 24})
    assert again.data == first.data
    other = _preview(bare_client, photo["id"], max_size=1024, size=64, seed=5,
                     params={"stroke_size": 4})
    assert other.data != first.data
    # A painting of the photo: its tones follow the photo's (dark suit, light face).
    source = np.asarray(Image.open(GRACE).convert("L").resize((55, 64), Image.LANCZOS), float)
    painted = pixels.mean(axis=2)
    assert np.corrcoef(source.ravel(), painted.ravel())[0, 1] > 0.5


def test_a_preview_never_exceeds_the_painting_or_the_preview_limit(bare_client, photo):
    pixels = _pixels(_preview(bare_client, photo["id"], max_size=40, size=320))
    assert max(pixels.shape[:2]) == 40           # no larger than the painting it stands for
    response = _preview(bare_client, photo["id"], size=10_000)
    assert response.status_code == 422
    assert response.get_json()["error"]["field"] == "size"


@pytest.mark.parametrize("body, status, field", [
    ({"size": "big"}, 400, "size"),
    ({"session": "no spaces"}, 400, "session"),
    ({"session": 7}, 400, "session"),
    ({"colour": "red"}, 400, None),
    ({"params": {"stroke_size": 0}}, 422, "params.stroke_size"),
    ({"max_size": 5}, 422, "max_size"),
    ({"painter": "nope"}, None, "painter"),
])
def test_bad_preview_requests_are_json_4xx(bare_client, photo, body, status, field):
    response = _preview(bare_client, photo["id"], **body)
    assert 400 <= response.status_code < 500
    if status is not None:
        assert response.status_code == status
    error = response.get_json()["error"]
    assert error["code"] and error["message"]
    if field is not None:
        assert error.get("field") == field


def test_a_preview_of_another_owners_photo_is_not_found(bare_app, photo):
    response = _preview(bare_app.test_client(), photo["id"])
    assert response.status_code == 404
    assert response.get_json()["error"]["code"] == "not_found"


def test_scaled_inputs_keep_strokes_the_same_size_relative_to_the_picture(bare_app):
    from server.paintings.painting import PaintingInputs
    from server.previews.service import scaled_inputs

    with bare_app.app_context():
        inputs = PaintingInputs(painter="layered", params={"stroke_size": 32.0, "layers": 3,
                                                           **_full_style()}, seed=1,
                                max_size=1280)
        small = scaled_inputs(inputs, (1000, 2000), 320)
    assert small.max_size == 320
    assert small.params["stroke_size"] == pytest.approx(8.0)
    assert small.params["layers"] == 3 and small.params["threshold"] == 100.0
    assert inputs.params["stroke_size"] == 32.0       # not mutated


def _full_style():
    from painter.style import Style

    values = Style().to_dict()
    values.pop("stroke_size")
    values.pop("layers")
    return values


def test_preset_thumbnails_are_painted_from_the_users_photo_and_kept(bare_client, photo,
                                                                    photo_png_at):
    url = f"/api/v1/images/{photo['id']}/thumbnails/layered/impressionist.png?max_size=1024"
    first = bare_client.get(url)
    pixels = _pixels(first)
    assert max(pixels.shape[:2]) == 128
    again = bare_client.get(url)
    assert again.data == first.data and again.headers["ETag"] == first.headers["ETag"]
    # Another photo gets its own thumbnail.
    other = upload_ok(bare_client, photo_png_at((83, 61)), filename="cat.png")
    theirs = _pixels(bare_client.get(
        f"/api/v1/images/{other['id']}/thumbnails/layered/impressionist.png?max_size=1024"))
    assert theirs.shape[:2] != pixels.shape[:2]
    assert bare_client.get(f"/api/v1/images/{photo['id']}/thumbnails/layered/nope.png") \
        .status_code == 404
    assert bare_client.get(f"/api/v1/images/{photo['id']}/thumbnails/nope/x.png") \
        .status_code == 404
    bad = bare_client.get(url.replace("1024", "abc"))
    assert bad.status_code == 422 and bad.get_json()["error"]["field"] == "max_size"


def test_deleting_the_photo_deletes_its_thumbnails(bare_app, bare_client, photo):
    from sqlalchemy import func, select

    from server.db import database
    from server.models import Blob

    bare_client.get(f"/api/v1/images/{photo['id']}/thumbnails/layered/impressionist.png")

    def kept():
        with database(bare_app).session() as session:
            return session.scalar(select(func.count()).select_from(Blob).where(
                Blob.cache_key.like(f"preset-thumb:{photo['id']}:%")))

    assert kept() == 1
    assert bare_client.delete(f"/api/v1/images/{photo['id']}").status_code == 204
    assert kept() == 0


# -- the gate ------------------------------------------------------------------------


def _enter_later(gate, owner, session, results, *, wait=5.0):
    def run():
        try:
            ticket = gate.enter(owner, session, wait=wait, time_limit=60)
            results.append((owner, session, "in", ticket))
        except ApiError as exc:
            results.append((owner, session, exc.code, None))

    thread = threading.Thread(target=run)
    thread.start()
    return thread


def _until(condition, timeout=5.0):
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.005)


def test_a_newer_preview_of_a_stream_drops_the_waiting_one_and_stops_the_painting_one():
    gate = PreviewGate(1, 3)
    painting = gate.enter("a", "s", wait=1, time_limit=60)
    results = []
    waiting = _enter_later(gate, "a", "t", results)
    _until(lambda: gate.stats()["waiting"] == 1)
    newer = _enter_later(gate, "a", "t", results)
    waiting.join(5)
    assert results[0][2] == "superseded"
    gate.check(painting)                        # its own stream is untouched
    results2 = []
    thread = _enter_later(gate, "a", "s", results2)   # supersedes the painting one
    _until(lambda: not gate.is_current(painting))
    with pytest.raises(Stopped) as stopped:
        gate.check(painting)
    assert stopped.value.reason == "superseded"
    gate.leave(painting)
    newer.join(5)
    thread.join(5)
    entered = [r for r in results + results2 if r[2] == "in"]
    assert len(entered) == 2 or gate.stats()["waiting"] == 0
    for r in entered:
        gate.leave(r[3])
    assert gate.stats() == {"free": 1, "waiting": 0, "painting": 0}


def test_a_freed_slot_goes_to_the_owner_painting_least():
    gate = PreviewGate(1, 5)
    first = gate.enter("heavy", "s0", wait=1, time_limit=60)
    results = []
    threads = [_enter_later(gate, "heavy", f"s{i}", results) for i in (1, 2, 3)]
    _until(lambda: gate.stats()["waiting"] == 3)
    threads.append(_enter_later(gate, "light", "s", results))
    _until(lambda: gate.stats()["waiting"] == 4)
    gate.leave(first)
    _until(lambda: len(results) == 1)
    assert results[0][0] == "light"             # not the heavy owner's older tickets
    while len(results) < 4:
        _until(lambda: any(r[3] is not None and not getattr(r[3], "left", False)
                           for r in results))
        for r in results:
            if r[3] is not None and not getattr(r[3], "left", False):
                r[3].left = True
                gate.leave(r[3])
    for thread in threads:
        thread.join(5)
    assert [r[0] for r in results].count("heavy") == 3


def test_an_owner_holds_a_few_live_previews_and_a_busy_gate_answers_503():
    gate = PreviewGate(1, 2)
    held = gate.enter("a", "s1", wait=1, time_limit=60)
    results = []
    thread = _enter_later(gate, "a", "s2", results, wait=0.2)
    _until(lambda: gate.stats()["waiting"] == 1)
    with pytest.raises(ApiError) as refused:
        gate.enter("a", "s3", wait=1, time_limit=60)
    assert refused.value.status == 429
    thread.join(5)
    assert results[0][2] == "busy"
    gate.leave(held)
    timed = gate.enter("a", "s4", wait=1, time_limit=0)
    time.sleep(0.01)
    with pytest.raises(Stopped) as stopped:
        gate.check(timed)
    assert stopped.value.reason == "timeout"
    gate.leave(timed)
