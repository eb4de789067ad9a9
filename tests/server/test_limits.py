"""Bounded work on request threads (issue 18, part 5): drawn shapes are bounded
before anything is drawn, decodes share a few slots per process."""

from __future__ import annotations

import threading
import time

import pytest
from serverkit import assert_json_error, upload, upload_ok

from painter.painters.registry import painter_names


@pytest.fixture
def never_drawn(monkeypatch):
    """Fails the test if RegionMap.from_shapes is reached."""
    from painter.regions import RegionMap

    calls = []
    original = RegionMap.from_shapes.__func__

    def spy(cls, shapes, **kwargs):
        calls.append(len(shapes))
        return original(cls, shapes, **kwargs)

    monkeypatch.setattr(RegionMap, "from_shapes", classmethod(spy))
    return calls


def _shapes(client, image_id, shapes):
    return client.post(f"/api/v1/images/{image_id}/segmentations", json={"shapes": shapes})


def test_shape_counts_points_and_brush_area_are_bounded_before_drawing(make_app, astronaut_png,
                                                                       never_drawn):
    app = make_app(MAX_SHAPES=50, MAX_SHAPE_POINTS=400, MAX_SHAPE_AREA=8)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)             # 96 x 96
    dab = {"type": "brush", "points": [[10, 10]], "radius": 2}
    cases = [([dab] * 51, "51 shapes, more than the limit of 50"),
             ([{"type": "brush", "points": [[5, 5]] * 401, "radius": 1}], "401 points"),
             # 40 strokes of radius 90 across the image: each fills it all.
             ([{"type": "brush", "points": [[0, 0], [95, 95]], "radius": 90}] * 40,
              "times the image's pixels")]
    for shapes, text in cases:
        error = assert_json_error(_shapes(client, image["id"], shapes), 422, "invalid_value",
                                  "shapes")
        assert text in error["message"]
    assert never_drawn == []
    # Within the bounds: drawn (8 full-image brushes are allowed).
    ok = _shapes(client, image["id"],
                 [{"type": "brush", "points": [[0, 0], [95, 95]], "radius": 90}] * 2
                 + [{"type": "polygon", "points": [[0, 0], [40, 0], [0, 40]]}])
    assert ok.status_code == 201, ok.get_data(as_text=True)
    assert never_drawn == [3]


def test_shape_area_estimate_covers_what_opencv_fills():
    import numpy as np

    from painter.regions import RegionMap
    from server.limits import shape_area

    pixels = 200 * 300
    for item in ({"type": "brush", "points": [[10, 10], [150, 80], [290, 190]], "radius": 7},
                 {"type": "brush", "points": [[50, 50]], "radius": 20},
                 {"type": "polygon", "points": [[5, 5], [120, 30], [60, 170]]}):
        drawn = RegionMap.from_shapes([item], shape=(200, 300))
        assert np.count_nonzero(drawn.labels) <= shape_area(item, pixels) <= pixels
    assert shape_area({"type": "brush", "points": "bad", "radius": 3}, pixels) == 0


def test_a_busy_decoder_answers_503_with_retry_after(make_app, astronaut_png):
    from server.limits import decode_slot

    app = make_app(DECODE_CONCURRENCY=1, DECODE_WAIT=0.2)
    client = app.test_client()
    held, release = threading.Event(), threading.Event()

    def hold():
        with app.app_context(), decode_slot():
            held.set()
            release.wait(30)

    thread = threading.Thread(target=hold)
    thread.start()
    try:
        assert held.wait(30)
        response = upload(client, astronaut_png)
        assert_json_error(response, 503, "busy")
        assert response.headers["Retry-After"] == "5"
    finally:
        release.set()
        thread.join(30)
    upload_ok(client, astronaut_png)


def test_eight_concurrent_uploads_decode_two_at_a_time(make_app, astronaut_png, monkeypatch):
    from painter import imageio

    app = make_app(DECODE_CONCURRENCY=2, DECODE_WAIT=60)
    original = imageio.check_upload
    lock, state = threading.Lock(), {"now": 0, "most": 0}

    def counting(data, **kwargs):
        with lock:
            state["now"] += 1
            state["most"] = max(state["most"], state["now"])
        try:
            time.sleep(0.05)               # hold the slot long enough to overlap
            return original(data, **kwargs)
        finally:
            with lock:
                state["now"] -= 1

    monkeypatch.setattr(imageio, "check_upload", counting)
    statuses = []

    def one():
        statuses.append(upload(app.test_client(), astronaut_png).status_code)

    threads = [threading.Thread(target=one) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert statuses == [201] * 8
    assert state["most"] == 2


def test_the_overlay_is_the_region_colours(client, astronaut_png):
    import io

    import numpy as np
    from PIL import Image

    from painter.regions import Region, RegionMap

    image = upload_ok(client, astronaut_png)
    seg = client.post(f"/api/v1/images/{image['id']}/segmentations",
                      json={"method": "slic", "granularity": 0.4}).get_json()
    overlay = np.asarray(Image.open(io.BytesIO(client.get(seg["overlay_url"]).data)))
    labels = np.asarray(Image.open(io.BytesIO(client.get(seg["labels_url"]).data)))
    region_map = RegionMap(labels.astype(np.int32),
                           tuple(Region(r["id"], r["name"], r["color"]) for r in seg["regions"]))
    # What the overlay was before it skipped the float32 image: the same bytes.
    expected = np.clip(np.rint(region_map.colored() * 255), 0, 255).astype(np.uint8)
    assert overlay.shape == labels.shape + (4,)
    assert np.array_equal(overlay[..., :3], expected)
    assert set(np.unique(overlay[..., 3]).tolist()) <= {115, 255}


def test_the_overlay_of_a_large_photo_is_bounded_in_pixels(make_app, astronaut_png):
    """Whatever the photo's size, the overlay is made at most OVERLAY_MAX_SIZE px long
    (the studio draws it scaled over the photo): the same picture, nearest-neighbour
    reduced, with the borders of the reduced labels."""
    import io

    import numpy as np
    from PIL import Image

    from painter.regions import label_boundaries, resize_labels

    client = make_app(OVERLAY_MAX_SIZE=41).test_client()
    image = upload_ok(client, astronaut_png)
    seg = client.post(f"/api/v1/images/{image['id']}/segmentations",
                      json={"method": "slic", "granularity": 0.4}).get_json()
    overlay = np.asarray(Image.open(io.BytesIO(client.get(seg["overlay_url"]).data)))
    labels = np.asarray(Image.open(io.BytesIO(client.get(seg["labels_url"]).data)))
    h, w = labels.shape
    assert max(overlay.shape[:2]) == 41 and max(h, w) > 41
    assert abs(overlay.shape[1] / overlay.shape[0] - w / h) < 0.03
    small = resize_labels(labels.astype(np.int32), overlay.shape[:2])
    palette = np.array([r["color"] for r in seg["regions"]], np.float32)
    expected = np.clip(np.rint(palette * 255), 0, 255).astype(np.uint8)[small]
    assert np.array_equal(overlay[..., :3], expected)
    assert np.array_equal(overlay[..., 3] == 255, label_boundaries(small))


# ------------------------------------------------------------ stroke budget
def test_a_layered_painting_over_the_stroke_budget_is_refused_before_it_starts(make_app,
                                                                               astronaut_png):
    from test_quotas import _count

    from server.models import Job

    app = make_app(MAX_STROKES=5_000)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)          # 96 x 96
    response = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                      "preset": "pointillist", "max_size": 96})
    error = response.get_json()["error"]
    assert response.status_code == 422 and error["code"] == "too_many_strokes"
    # It names the parameter that lowers the bound most, and what it gives there.
    assert error["field"] in ("stroke_size", "grid_factor", "layers")
    assert f"'{error['field']}'" in error["message"] and "max_size" in error["message"]
    assert "up to 11,520 strokes" in error["message"] and "5,000" in error["message"]
    assert _count(app, Job) == 0
    # Coarser, or smaller: within the budget.
    for body in ({"preset": "pointillist", "max_size": 32},
                 {"preset": "pointillist", "params": {"stroke_size": 32}}):
        assert client.post("/api/v1/paintings", json={"image_id": image["id"], **body}
                           ).status_code == 202


@pytest.mark.parametrize("name", painter_names())
def test_every_painters_painting_over_the_budget_is_refused_before_it_starts(make_app,
                                                                            astronaut_png,
                                                                            name):
    from test_quotas import _count

    from painter.painters.registry import get_painter
    from server.models import Job

    app = make_app(MAX_STROKES=3)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                      "painter": name, "max_size": 48})
    error = response.get_json()["error"]
    assert response.status_code == 422 and error["code"] == "too_many_strokes", error
    names = {p.name for p in get_painter(name).parameters}
    assert error["field"] in names | {"max_size"} and "limit of 3" in error["message"]
    assert _count(app, Job) == 0


def test_a_painting_past_the_budget_when_painted_still_fails_clearly(make_app, astronaut_png):
    from server.paintings.worker import Outcome, run_job

    client = make_app().test_client()
    image = upload_ok(client, astronaut_png)
    job = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                 "painter": "segmentation", "max_size": 48})
    assert job.status_code == 202, job.get_data(as_text=True)
    strict = make_app(MAX_STROKES=3)          # the limit lowered after it was queued
    with strict.app_context():
        assert run_job(job.get_json()["id"]) == Outcome.FAILED
    body = client.get(job.get_json()["links"]["self"]).get_json()
    assert body["error"]["code"] == "too_many_strokes"


def test_a_video_painting_over_the_budget_per_frame_is_refused_before_it_starts(make_app,
                                                                               tmp_path):
    import io

    from test_quotas import _count
    from video_synth import pan_frames, write_mp4

    from server.models import VideoPainting

    app = make_app(MAX_STROKES=2_000)
    client = app.test_client()
    clip = write_mp4(tmp_path / "pan.mp4", pan_frames((37, 53), 3)).read_bytes()
    video = client.post("/api/v1/videos", data={"file": (io.BytesIO(clip), "pan.mp4")},
                        content_type="multipart/form-data").get_json()
    body = {"video_id": video["id"], "preset": "pointillist", "max_size": 53}
    response = client.post("/api/v1/video-paintings", json=body)
    error = response.get_json()["error"]
    assert response.status_code == 422 and error["code"] == "too_many_strokes"
    assert "video frame" in error["message"] and error["field"] in (
        "stroke_size", "grid_factor", "layers")
    # capacity multiplies the bound: a coarser style within budget at capacity 1 ...
    coarse = {**body, "params": {"stroke_size": 16}}
    assert client.post("/api/v1/video-paintings", json=coarse).status_code == 202
    # ... is refused at capacity 16.
    crowded = {**coarse, "options": {"capacity": 16}}
    assert client.post("/api/v1/video-paintings", json=crowded).status_code == 422
    assert _count(app, VideoPainting) == 1
