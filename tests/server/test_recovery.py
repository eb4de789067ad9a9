"""A broker that lost its messages (issue 18): queued jobs and candidate renders are
published again by the watchdog once queued longer than ``JOB_REPUBLISH_AFTER``, in
every mode, once per period, and then run exactly once.

"Redis restarted empty" is played by deleting the test's own queue key on the
shared Redis (the service itself is not restarted: other tests use it), and for
real by a private redis-server of one test on its own port, killed and started
again empty; the embedded broker loses its queue files."""

from __future__ import annotations

import datetime as dt
import os
import time

import pytest
from serverkit import REDIS_HOST, REDIS_PORT, start_painting, upload_ok, worker_for

BACKENDS = pytest.mark.parametrize("backend", ["embedded", "redis"], indirect=True,
                                   scope="module")


def _lose_messages(app):
    """Drop every message of the app's queue; returns how many there were."""
    if app.config.get("BROKER_URL"):
        import redis

        client = redis.Redis(host=REDIS_HOST, port=REDIS_PORT, db=15)
        queue = app.config["QUEUE_NAME"]
        count = client.llen(queue)
        client.delete(queue)
        client.close()
        return count
    folder = os.path.join(app.instance_path, "broker", "queue")
    names = os.listdir(folder)
    for name in names:
        os.remove(os.path.join(folder, name))
    return len(names)


def _rows(app, model, ids):
    from server.db import database

    with database(app).session() as session:
        return [session.get(model, i) for i in ids]


def _wait(app, model, ids, status="done", timeout=180):
    deadline = time.monotonic() + timeout
    while True:
        rows = _rows(app, model, ids)
        if all(r.status in (status, "failed") for r in rows):
            return rows
        assert time.monotonic() < deadline, [r.status for r in rows]
        time.sleep(0.05)


@BACKENDS
def test_lost_messages_strand_no_job_and_no_render(make_app, astronaut_png):
    from server.models import EvolutionCandidate, Job, utcnow
    from server.watchdog import Watchdog

    app = make_app(EVOLVE_PREVIEW_SIZE=48, EVOLVE_POPULATION=60, JOB_REPUBLISH_AFTER=30)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    ids = [start_painting(client, image["id"], max_size=32, seed=i)["id"] for i in range(2)]
    evo = client.post("/api/v1/evolutions", json={"image_id": image["id"], "seed": 4})
    assert evo.status_code == 201
    cand_ids = [c["id"] for c in evo.get_json()["candidates"]]
    assert _lose_messages(app) == len(ids) + len(cand_ids)

    # Within the bound the watchdog leaves them; past it, it publishes each once.
    watchdog = Watchdog(app)
    report = watchdog.check_once()
    assert report["republished"] == [] and report["renders"] == []
    later = utcnow() + dt.timedelta(seconds=31)
    report = watchdog.check_once(now=later)
    assert report["republished"] == ids and sorted(report["renders"]) == sorted(cand_ids)
    again = Watchdog(app).check_once(now=later)            # another watchdog, same moment
    assert again["republished"] == [] and again["renders"] == []

    with worker_for(app):
        jobs = _wait(app, Job, ids)
        assert [(j.status, j.attempts) for j in jobs] == [("done", 1)] * 2
        cands = _wait(app, EvolutionCandidate, cand_ids)
        assert {c.status for c in cands} == {"done"}
    assert client.get(f"/api/v1/paintings/{ids[0]}/painting.png").status_code == 200


@BACKENDS
def test_a_broker_still_down_leaves_the_job_queued_for_the_next_pass(make_app, astronaut_png,
                                                                     monkeypatch):
    from server.models import Job, utcnow
    from server.paintings import recovery
    from server.watchdog import Watchdog

    app = make_app(JOB_REPUBLISH_AFTER=30)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    job_id = start_painting(client, image["id"], max_size=32)["id"]
    _lose_messages(app)

    def refuse(job_id):
        raise ConnectionError("broker down")

    monkeypatch.setattr(recovery, "enqueue", refuse)
    now = utcnow()
    assert Watchdog(app).check_once(now=now + dt.timedelta(seconds=31))["republished"] == []
    assert _rows(app, Job, [job_id])[0].status == "queued"          # not failed
    monkeypatch.undo()
    assert Watchdog(app).check_once(now=now + dt.timedelta(seconds=62))["republished"] == [job_id]


@BACKENDS
def test_lost_video_chunk_messages_are_published_again_once(make_app, tmp_path):
    """A video painting's chunks whose messages were lost (Redis emptied, queue files
    removed) are republished by the watchdog once past the bound, by one of several
    watchdogs, and the painting then finishes with each chunk painted once; a chunk
    whose worker died (running, no heartbeat) is republished and resumed too."""
    import io

    from video_synth import pan_frames, write_mp4

    from server.models import VideoChunk, VideoPainting, utcnow
    from server.watchdog import Watchdog

    app = make_app(JOB_REPUBLISH_AFTER=30, VIDEO_CHUNK_FRAMES=3, VIDEO_CHUNK_OVERLAP=1)
    client = app.test_client()
    clip = write_mp4(tmp_path / "pan.mp4", pan_frames((36, 52), 5)).read_bytes()
    video = client.post("/api/v1/videos", data={"file": (io.BytesIO(clip), "pan.mp4")},
                        content_type="multipart/form-data").get_json()
    job = client.post("/api/v1/video-paintings", json={"video_id": video["id"], "seed": 3,
                                                       "max_size": 48}).get_json()
    assert job["chunks"] == 2
    assert _lose_messages(app) == 2

    watchdog = Watchdog(app)
    assert watchdog.check_once()["video_chunks"] == {"republished": [], "failed": []}
    later = utcnow() + dt.timedelta(seconds=31)
    report = watchdog.check_once(now=later)["video_chunks"]
    assert report == {"republished": [[job["id"], 0], [job["id"], 1]], "failed": []}
    assert Watchdog(app).check_once(now=later)["video_chunks"]["republished"] == []
    assert _lose_messages(app) == 2                 # each published once, then lost again

    # Chunk 0 claimed by a worker that died: running, its heartbeat old.
    from server.db import database

    with database(app).session() as session:
        chunk = session.get(VideoChunk, (job["id"], 0))
        chunk.status, chunk.attempts = "running", 1
        chunk.heartbeat_at = later - dt.timedelta(seconds=60)
        session.commit()
    report = watchdog.check_once(now=later + dt.timedelta(seconds=31))["video_chunks"]
    assert sorted(report["republished"]) == [[job["id"], 0], [job["id"], 1]]
    with worker_for(app):
        painting = _wait(app, VideoPainting, [job["id"]])[0]
    assert painting.status == "done"
    with database(app).session() as session:
        attempts = [session.get(VideoChunk, (job["id"], n)).attempts for n in (0, 1)]
    assert attempts == [2, 1]
    assert client.get(f"/api/v1/video-paintings/{job['id']}/video.mp4").status_code == 200


@pytest.fixture
def private_redis(tmp_path):
    """A redis-server of this test on a free port (no persistence): ``restart()`` stops it
    and starts it again on the same port, empty, as a crashed broker comes back."""
    import shutil
    import socket
    import subprocess

    binary = shutil.which("redis-server")
    if binary is None:
        pytest.skip("no redis-server binary")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    args = [binary, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
            "--appendonly", "no", "--dir", str(tmp_path)]
    state = {}

    def start():
        import redis

        state["process"] = subprocess.Popen(args, stdout=subprocess.DEVNULL,
                                            stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 20
        while True:
            try:
                redis.Redis(host="127.0.0.1", port=port, socket_timeout=1).ping()
                return
            except redis.ConnectionError:
                assert time.monotonic() < deadline, "redis-server did not start"
                time.sleep(0.05)

    def stop():
        process = state.pop("process", None)
        if process is not None:
            process.kill()
            process.wait(10)

    def restart():
        stop()
        start()

    start()
    yield type("PrivateRedis", (), {"url": f"redis://127.0.0.1:{port}/0", "port": port,
                                    "restart": staticmethod(restart)})
    stop()


def test_a_real_redis_restart_strands_no_job(make_app, astronaut_png, private_redis):
    """A private redis-server really restarted (killed, started again empty) loses the
    queued messages; the database is the truth: the watchdog publishes them again and
    every job runs once."""
    import redis

    from server.models import Job, utcnow
    from server.watchdog import Watchdog

    app = make_app(BROKER_URL=private_redis.url, QUEUE_NAME="painterly-private",
                   JOB_REPUBLISH_AFTER=30)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    ids = [start_painting(client, image["id"], max_size=32, seed=i)["id"] for i in range(2)]
    broker = redis.Redis(host="127.0.0.1", port=private_redis.port)
    assert broker.llen("painterly-private") == 2
    private_redis.restart()
    assert broker.llen("painterly-private") == 0            # the messages are gone
    later = utcnow() + dt.timedelta(seconds=31)
    assert Watchdog(app).check_once(now=later)["republished"] == ids
    assert broker.llen("painterly-private") == 2
    with worker_for(app):
        jobs = _wait(app, Job, ids)
    assert [(j.status, j.attempts) for j in jobs] == [("done", 1)] * 2
