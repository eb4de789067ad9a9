"""Segmentations and field previews of large images are deferred to a worker (issue 18):
above ``SYNC_MAX_PIXELS`` the request answers 202 with a work resource, polled until
it holds what the synchronous request answers for a small image."""

from __future__ import annotations

import datetime as dt
import io
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from serverkit import png_bytes, upload_ok, worker_for

GRACE = Path(__file__).resolve().parents[1] / "data" / "grace_hopper.jpg"


@pytest.fixture(scope="module")
def grace_png():
    """grace_hopper.jpg at an odd, non-square size: 83 x 61 (5,063 pixels)."""
    image = Image.open(GRACE).convert("RGB").resize((83, 61), Image.LANCZOS)
    return png_bytes(np.asarray(image))


def _deferred(response):
    assert response.status_code == 202, response.get_data(as_text=True)
    body = response.get_json()
    assert body["status"] == "queued" and response.headers["Location"] == body["work_url"]
    assert response.headers["Retry-After"] == "1"
    return body


def _labels(client, seg):
    return np.asarray(Image.open(io.BytesIO(client.get(seg["labels_url"]).data)))


def test_a_large_images_segmentation_is_made_by_a_worker(make_app, grace_png):
    from server.work.worker import run_work

    sync = make_app().test_client()               # 5,063 px: answered in the request
    app = make_app(SYNC_MAX_PIXELS=5_000)          # the same image: deferred
    client = app.test_client()
    body = {"method": "slic", "granularity": 0.3}
    expected = sync.post(f"/api/v1/images/{upload_ok(sync, grace_png)['id']}/segmentations",
                         json=body)
    assert expected.status_code == 201
    image = upload_ok(client, grace_png)
    work = _deferred(client.post(f"/api/v1/images/{image['id']}/segmentations", json=body))
    polled = client.get(work["work_url"])
    assert polled.status_code == 200 and polled.get_json()["status"] == "queued"
    assert "result" not in polled.get_json()
    with app.app_context():
        assert run_work(work["id"]) == "done"
        assert run_work(work["id"]) == "skipped"      # a duplicate delivery does nothing
    done = client.get(work["work_url"]).get_json()
    assert done["status"] == "done" and done["finished_at"]
    seg = done["result"]
    assert seg["image_id"] == image["id"] and seg["method"] == "slic"
    assert len(seg["regions"]) == len(expected.get_json()["regions"])
    assert np.array_equal(_labels(client, seg), _labels(sync, expected.get_json()))
    assert client.get(f"/api/v1/images/{image['id']}/segmentations/{seg['id']}"
                      ).status_code == 200
    # Another owner does not see the work; drawn shapes stay synchronous (bounded).
    assert app.test_client().get(work["work_url"]).status_code == 404
    shapes = {"shapes": [{"type": "polygon", "points": [[2, 3], [40, 3], [40, 30], [2, 30]]}]}
    assert client.post(f"/api/v1/images/{image['id']}/segmentations",
                       json=shapes).status_code == 201


def test_a_large_images_field_preview_is_drawn_by_a_worker_and_errors_come_back(
        make_app, grace_png):
    from server.work.worker import run_work

    sync = make_app().test_client()
    app = make_app(SYNC_MAX_PIXELS=1_000)
    client = app.test_client()
    request = {"elements": [{"kind": "center", "x": 40, "y": 30, "radius": 20}],
               "max_size": 64}
    expected = sync.post(f"/api/v1/images/{upload_ok(sync, grace_png)['id']}/field-preview",
                         json=request)
    assert expected.status_code == 200
    image = upload_ok(client, grace_png)["id"]
    url = f"/api/v1/images/{image}/field-preview"
    # A bad element is refused before any work, as for a small image.
    bad = client.post(url, json={"elements": [{"kind": "center", "x": 900, "y": 3}]})
    assert bad.status_code == 422 and bad.get_json()["error"]["field"].startswith("elements")
    work = _deferred(client.post(url, json=request))
    with app.app_context():
        assert run_work(work["id"]) == "done"
    assert client.get(work["work_url"]).get_json()["result"] == expected.get_json()
    # The image deleted before a worker took the work: it fails with the request's error.
    late = _deferred(client.post(url, json=request))
    assert client.delete(f"/api/v1/images/{image}").status_code == 204
    with app.app_context():
        assert run_work(late["id"]) == "failed"
    failed = client.get(late["work_url"]).get_json()
    assert failed["status"] == "failed" and failed["error"]["code"] == "not_found"


def test_deferred_work_runs_on_a_worker_and_a_lost_message_is_published_again(
        make_app, grace_png):
    from server.models import utcnow
    from server.watchdog import Watchdog

    app = make_app(SYNC_MAX_PIXELS=1_000, JOB_REPUBLISH_AFTER=30)
    client = app.test_client()
    image = upload_ok(client, grace_png)["id"]
    work = _deferred(client.post(f"/api/v1/images/{image}/segmentations",
                                 json={"method": "felzenszwalb", "granularity": 0.5}))
    from test_recovery import _lose_messages

    assert _lose_messages(app) == 1
    assert Watchdog(app).check_once()["work"] == []
    later = utcnow() + dt.timedelta(seconds=31)
    assert Watchdog(app).check_once(now=later)["work"] == [work["id"]]
    assert Watchdog(app).check_once(now=later)["work"] == []     # once per period
    with worker_for(app, concurrency=1):
        deadline = time.monotonic() + 120
        while (body := client.get(work["work_url"]).get_json())["status"] != "done":
            assert body["status"] in ("queued", "running"), body
            assert time.monotonic() < deadline, "the work was never done"
            time.sleep(0.05)
    assert body["result"]["method"] == "felzenszwalb"
