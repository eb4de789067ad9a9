"""The videos API (issue 14) against a REAL Celery worker: uploads and their errors,
frame previews, video paintings with keyframes, frames, downloads, cancel, resume."""

from __future__ import annotations

import io
import json
import time
import zipfile

import numpy as np
import pytest
from serverkit import assert_json_error
from video_synth import pan_frames, write_mp4

import painter


@pytest.fixture(scope="module")
def mp4_bytes(tmp_path_factory):
    path = tmp_path_factory.mktemp("clips") / "pan.mp4"
    return write_mp4(path, pan_frames((48, 64), 6)).read_bytes()


def _upload(client, data, name="clip.mp4"):
    return client.post("/api/v1/videos", data={"file": (io.BytesIO(data), name)},
                       content_type="multipart/form-data")


@pytest.fixture
def video(client, mp4_bytes):
    response = _upload(client, mp4_bytes)
    assert response.status_code == 201, response.get_data(as_text=True)
    return response.get_json()


def _paint(client, video_id, **fields):
    response = client.post("/api/v1/video-paintings", json={"video_id": video_id, **fields})
    assert response.status_code == 202, response.get_data(as_text=True)
    return response.get_json()


def _wait(client, painting_id, statuses=("done", "failed", "cancelled"), timeout=180):
    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/v1/video-paintings/{painting_id}").get_json()
        if body["status"] in statuses:
            return body
        assert time.monotonic() < deadline, body
        time.sleep(0.05)


def test_upload_describes_the_clip(client, video):
    assert (video["width"], video["height"], video["frames"]) == (64, 48, 6)
    assert video["fps"] == pytest.approx(10) and video["duration"] == pytest.approx(0.6)
    frame = client.get(f"/api/v1/videos/{video['id']}/frames/2.png")
    assert frame.status_code == 200 and frame.mimetype == "image/png"
    assert painter.load_image(frame.data).shape == (48, 64, 3)
    assert client.get(f"/api/v1/videos/{video['id']}/frames/6.png").status_code == 404
    assert client.get(video["content_url"]).status_code == 200


def test_bad_uploads_are_4xx(app, client, mp4_bytes):
    assert_json_error(_upload(client, b"\x00\x01 this is no video" * 40), 415,
                      "unsupported_media_type")
    assert _upload(client, mp4_bytes[: len(mp4_bytes) // 3]).status_code in (415, 422)
    empty = io.BytesIO()
    zipfile.ZipFile(empty, "w").close()
    assert_json_error(_upload(client, empty.getvalue(), "frames.zip"), 422, "invalid_video")
    app.config["VIDEO_MAX_FRAMES"] = 4
    try:
        error = assert_json_error(_upload(client, mp4_bytes), 422, "invalid_video")
        assert "frames" in error["message"]
    finally:
        app.config["VIDEO_MAX_FRAMES"] = 300
    assert_json_error(client.post("/api/v1/videos", data={}, content_type="multipart/form-data"),
                      400)


def test_video_painting_with_keyframes(client, video):
    keyframes = {"styles": [{"frame": 0, "params": {"stroke_size": 12}},
                            {"frame": 5, "params": {"stroke_size": 6}}],
                 "elements": [{"frame": 0, "kind": "regular", "x": 30, "y": 20,
                               "rotation": 45, "radius": 15}]}
    job = _paint(client, video["id"], keyframes=keyframes, seed=3, strokes=True,
                 options={"lifetime": 8, "flow": "dis"})
    assert job["frames"] == 6 and job["status"] in ("queued", "running", "done")
    done = _wait(client, job["id"])
    assert done["status"] == "done", done
    assert done["frames_done"] == 6 and done["codec"] in ("avc1", "mp4v") and done["codec_name"]
    mp4 = client.get(done["links"]["mp4"])
    assert mp4.status_code == 200 and mp4.mimetype == "video/mp4"
    from painter.video import load_video
    assert len(load_video(mp4.data)) == 6
    # the WebM beside it is what the studio's player plays
    assert done["webm_codec"] in ("VP80", "VP90") and done["webm_codec_name"] in ("VP8", "VP9")
    webm = client.get(done["links"]["webm"])
    assert webm.status_code == 200 and webm.mimetype == "video/webm"
    assert webm.data[:4] == b"\x1a\x45\xdf\xa3" and len(load_video(webm.data)) == 6
    z = zipfile.ZipFile(io.BytesIO(client.get(done["links"]["zip"]).data))
    assert len(z.namelist()) == 6
    frame = client.get(done["links"]["frame"].replace("{index}", "3"))
    assert frame.status_code == 200
    strokes = json.loads(client.get(done["links"]["strokes"].replace("{index}", "5")).data)
    radii = {round(s["radius"], 3) for s in strokes["strokes"] if s["layer"] == 0}
    assert radii == {3.0}               # stroke_size 6 at frame 5, bottom radius 6/2
    assert client.get(done["links"]["frame"].replace("{index}", "9")).status_code == 404


def test_frame_preview(client, video):
    response = client.post(f"/api/v1/videos/{video['id']}/preview",
                           json={"frame": 4, "preset": "pointillist", "seed": 1})
    assert response.status_code == 200 and response.mimetype == "image/png"
    assert painter.load_image(response.data).shape == (48, 64, 3)
    assert_json_error(client.post(f"/api/v1/videos/{video['id']}/preview", json={"frame": 99}),
                      422, field="frame")


@pytest.mark.parametrize("fields, status, field", [
    ({"keyframes": {"styles": [{"frame": 0, "params": {"opacity": 7}}]}}, 422, "keyframes"),
    ({"keyframes": {"regions": {"0": "/etc/passwd"}}}, 422, "keyframes"),
    ({"keyframes": []}, 400, "keyframes"),
    ({"options": {"capacity": 0}}, 422, "options.capacity"),
    ({"options": {"nope": 1}}, 422, "options.nope"),
    ({"preset": "nope"}, 422, "preset"),
    ({"frames": 3}, 400, "frames"),
])
def test_bad_painting_requests(client, video, fields, status, field):
    response = client.post("/api/v1/video-paintings", json={"video_id": video["id"], **fields})
    error = assert_json_error(response, status)
    assert error.get("field") == field


def test_unknown_video_is_404(client):
    response = client.post("/api/v1/video-paintings", json={"video_id": "0" * 32})
    assert_json_error(response, 404)


def test_cancel_and_delete(client, video):
    job = _paint(client, video["id"], seed=1)
    response = client.delete(f"/api/v1/video-paintings/{job['id']}")
    assert response.status_code in (202, 204)
    if response.status_code == 202:
        body = _wait(client, job["id"])
        assert body["status"] in ("cancelled", "done")
        assert client.delete(f"/api/v1/video-paintings/{job['id']}").status_code == 204
    assert client.get(f"/api/v1/video-paintings/{job['id']}").status_code == 404


class _Killed(BaseException):
    """What a worker killed mid-job looks like to the job: it just stops."""


def test_resume_after_a_killed_worker_equals_an_uninterrupted_run(make_app, mp4_bytes,
                                                                  monkeypatch):
    """Run the job body directly (no worker): kill it after frame 2, let the heartbeat go
    stale, and a new attempt resumes at frame 3 and paints the same frames."""
    import server.videos.worker as vw
    from server.db import get_db
    from server.models import VideoPainting
    from server.videos.worker import run_video_job

    app = make_app(JOB_STALE_AFTER=0)
    client = app.test_client()
    vid = _upload(client, mp4_bytes).get_json()["id"]

    def create():
        response = client.post("/api/v1/video-paintings",
                               json={"video_id": vid, "seed": 9})
        assert response.status_code in (202, 503), response.get_data(as_text=True)
        return response.get_json().get("id") or _latest(app)

    def _latest(app):
        with app.app_context():
            return get_db().query(VideoPainting).order_by(
                VideoPainting.created_at.desc()).first().id

    whole, part = create(), create()
    with app.app_context():
        for job_id in (whole, part):        # the broker may have taken them: reset
            get_db().query(VideoPainting).filter_by(id=job_id).update(
                {"status": "queued", "error_code": None, "error_message": None})
        get_db().commit()
        assert run_video_job(whole) == "done"

        def killer(job_id, index):
            if job_id == part and index == 2:
                raise _Killed()

        monkeypatch.setattr(vw, "after_frame", killer)
        with pytest.raises(_Killed):
            run_video_job(part)
        get_db().rollback()
        row = get_db().get(VideoPainting, part)
        assert row.status == "running" and row.frames_done == 3
        monkeypatch.setattr(vw, "after_frame", lambda *a: None)
        time.sleep(0.01)
        assert run_video_job(part) == "done"
        get_db().expire_all()
        assert get_db().get(VideoPainting, part).attempts == 2
    for k in range(6):
        a = client.get(f"/api/v1/video-paintings/{whole}/frames/{k}.png").data
        b = client.get(f"/api/v1/video-paintings/{part}/frames/{k}.png").data
        assert a == b, k
    assert (client.get(f"/api/v1/video-paintings/{whole}/frames.zip").data
            == client.get(f"/api/v1/video-paintings/{part}/frames.zip").data)


def test_openapi_lists_the_video_operations(client):
    doc = client.get("/api/v1/openapi.json").get_json()
    for path in ("/api/v1/videos", "/api/v1/video-paintings",
                 "/api/v1/video-paintings/{painting_id}/video.mp4",
                 "/api/v1/video-paintings/{painting_id}/video.webm",
                 "/api/v1/videos/{video_id}/preview"):
        assert path in doc["paths"]
    assert "VideoOptions" in doc["components"]["schemas"]


def test_a_long_clip_is_shared_by_the_workers_in_chunks(app, client, video):
    """Chunks of 3 frames with 1 of overlap: several tasks, the real worker's two threads
    share them, the last one assembles; the overlap frame is the cross-fade of both."""
    from painter.video.chunks import plan_chunks

    app.config.update(VIDEO_CHUNK_FRAMES=3, VIDEO_CHUNK_OVERLAP=1)
    try:
        job = _paint(client, video["id"], seed=2)
    finally:
        app.config.update(VIDEO_CHUNK_FRAMES=96, VIDEO_CHUNK_OVERLAP=6)
    chunks = plan_chunks(6, chunk_frames=3, overlap=1)
    assert job["chunks"] == len(chunks) > 1
    assert job["frames_planned"] == sum(c.stop - c.start for c in chunks)
    done = _wait(client, job["id"])
    assert done["status"] == "done", done
    assert done["chunks_done"] == done["chunks"] and done["frames_done"] == done["frames_planned"]
    z = zipfile.ZipFile(io.BytesIO(client.get(done["links"]["zip"]).data))
    assert len(z.namelist()) == 6
    from painter.video import load_video
    assert len(load_video(client.get(done["links"]["mp4"]).data)) == 6
    with app.app_context():
        from sqlalchemy import select

        from server.db import get_db, read_blob
        from server.models import VideoChunk, VideoFrame

        db = get_db()
        rows = db.scalars(select(VideoChunk).where(VideoChunk.painting_id == job["id"])).all()
        assert {r.status for r in rows} == {"done"}
        second = [r for r in rows if r.number == 1][0]
        k = second.start                       # painted by chunks 0 and 1
        frames = {f.chunk: painter.load_image(read_blob(db, f.blob_id)[0])
                  for f in db.scalars(select(VideoFrame).where(
                      VideoFrame.painting_id == job["id"], VideoFrame.index == k))}
    assert set(frames) == {0, 1}
    served = painter.load_image(client.get(done["links"]["frame"].replace("{index}",
                                                                         str(k))).data)
    assert np.array_equal(served, frames[0])      # the earlier row holds the cross-fade
