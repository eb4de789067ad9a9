"""Faults: killed workers, restarts, duplicate deliveries, cancellation, limits.

A job must end ``done`` (redone) or ``failed``, never stay ``running``; the
jobs table decides, the broker only carries ids.
"""

from __future__ import annotations

import datetime as dt
import os
import signal
import time

import numpy as np
import pytest
from PIL import Image
from serverkit import (
    TERMINAL,
    HttpClient,
    children,
    free_port,
    kill_tree,
    log_tail,
    png_bytes,
    spawn,
    start_painting,
    stop,
    upload_ok,
    wait_for,
    worker_for,
)

#: The result kinds stored when a job is done (SVG and JSON follow on demand).
STORED = ["png", "strokeset"]

#: A painting that takes a few seconds, long enough to be interrupted.
SLOW = {"preset": "expressionist", "max_size": 1024, "seed": 3, "style": {"layers": 4}}


@pytest.fixture(scope="module")
def large_png():
    from skimage import data

    image = Image.fromarray(data.astronaut()).resize((1024, 1024), Image.BICUBIC)
    return png_bytes(np.asarray(image))


def _job_row(app, job_id):
    from server.db import database
    from server.models import Job

    with database(app).session() as session:
        return session.get(Job, job_id)


def _set_job(app, job_id, **values):
    from sqlalchemy import update

    from server.db import database
    from server.models import Job

    with database(app).session() as session:
        session.execute(update(Job).where(Job.id == job_id).values(**values))
        session.commit()


def _result_kinds(app, job_id):
    from sqlalchemy import select

    from server.db import database
    from server.models import Result

    with database(app).session() as session:
        return sorted(session.scalars(select(Result.kind).where(Result.job_id == job_id)))


def _ago(seconds):
    return dt.datetime.now(dt.timezone.utc) - dt.timedelta(seconds=seconds)


def _in_context(app, fn, *args, **kwargs):
    with app.app_context():
        return fn(*args, **kwargs)


# ----------------------------------------------------- duplicate delivery
def test_job_delivered_three_times_is_painted_and_stored_once(bare_app, bare_client,
                                                              astronaut_png):
    from server.paintings import tasks, worker

    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"], max_size=32)
    celery = bare_app.extensions["celery"]
    for _ in range(2):
        celery.send_task(tasks.PAINT_TASK, args=[painting["id"]],
                         queue=bare_app.config["QUEUE_NAME"])
    follow = start_painting(bare_client, image["id"], max_size=16)
    with worker_for(bare_app, concurrency=1):
        # One pool thread takes messages in order: all three deliveries of
        # the first job are handled before the follow-up job is done.
        assert wait_for(bare_client, follow["id"])["status"] == "done"
    body = bare_client.get(painting["links"]["self"]).get_json()
    assert body["status"] == "done" and body["attempts"] == 1
    assert _result_kinds(bare_app, painting["id"]) == STORED
    # Yet another delivery, now run by hand, does nothing.
    assert _in_context(bare_app, worker.run_job, painting["id"]) == worker.Outcome.SKIPPED


def test_storing_a_result_twice_keeps_one(bare_app, bare_client, astronaut_png):
    from painter.painters.layered import paint
    from painter.style import get_preset
    from server.paintings import worker
    from server.paintings.results import encode_painting

    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"], max_size=32)
    with bare_app.app_context():
        claim, job = worker._claim(painting["id"], "test")
        assert claim is not None
        result = paint(np.full((16, 16, 3), 0.5, np.float32),
                       get_preset("pointillist").style, seed=1)
        outputs = encode_painting(result)
        assert worker._store_result(job.id, claim, result, outputs, {"total": 0.1})
        assert not worker._store_result(job.id, claim, result, outputs, {"total": 0.1})
    assert _result_kinds(bare_app, painting["id"]) == STORED


# ------------------------------------------------------------ cancelling
def test_cancelling_a_running_job_stops_the_engine(make_app, large_png):
    from celery import signals

    app = make_app(PROGRESS_INTERVAL=0.0)
    client = app.test_client()
    outcomes = {}

    def record(sender=None, args=None, retval=None, **kwargs):
        outcomes[args[0]] = retval

    signals.task_postrun.connect(record, weak=False)
    try:
        image = upload_ok(client, large_png)
        with worker_for(app, concurrency=1):
            painting = start_painting(client, image["id"], **SLOW)
            wait_for(client, painting["id"], ("running",),
                     predicate=lambda b: b["progress"] > 0)
            response = client.delete(painting["links"]["self"])
            assert response.status_code == 202
            assert response.get_json()["status"] == "cancelled"
            follow = start_painting(client, image["id"], max_size=16)
            assert wait_for(client, follow["id"])["status"] == "done"
    finally:
        signals.task_postrun.disconnect(record)
    assert outcomes[painting["id"]] == "stopped"
    body = client.get(painting["links"]["self"]).get_json()
    assert body["status"] == "cancelled" and body["finished_at"]
    assert _result_kinds(app, painting["id"]) == []


# -------------------------------------------------------------- limits
def test_soft_time_limit_fails_the_job(make_app, astronaut_png):
    app = make_app(JOB_SOFT_TIME_LIMIT=0)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    with worker_for(app, concurrency=1):
        painting = start_painting(client, image["id"], max_size=32)
        body = wait_for(client, painting["id"])
    assert body["status"] == "failed" and body["error"]["code"] == "timeout"


def test_claim_past_the_redelivery_cap_fails(make_app, astronaut_png):
    app = make_app()
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    painting = start_painting(client, image["id"], max_size=32)
    _set_job(app, painting["id"], attempts=app.config["JOB_MAX_ATTEMPTS"])
    with worker_for(app, concurrency=1):
        body = wait_for(client, painting["id"])
    assert body["status"] == "failed" and body["error"]["code"] == "too_many_attempts"


def test_delivery_while_a_live_attempt_runs_is_busy(bare_app, bare_client, astronaut_png):
    from server.paintings import worker

    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"], max_size=32)
    _set_job(bare_app, painting["id"], status="running", claim="f" * 32, attempts=1,
             started_at=_ago(1), heartbeat_at=_ago(0))
    assert _in_context(bare_app, worker.run_job, painting["id"]) == worker.Outcome.BUSY
    row = _job_row(bare_app, painting["id"])
    assert row.status == "running" and row.claim == "f" * 32 and row.attempts == 1


def test_redelivery_takes_over_a_job_whose_worker_died(bare_app, bare_client, astronaut_png):
    from server.paintings import worker

    image = upload_ok(bare_client, astronaut_png)
    painting = start_painting(bare_client, image["id"], max_size=32)
    stale = bare_app.config["JOB_STALE_AFTER"] + 5
    _set_job(bare_app, painting["id"], status="running", claim="e" * 32, attempts=1,
             started_at=_ago(stale), heartbeat_at=_ago(stale))
    assert _in_context(bare_app, worker.run_job, painting["id"]) == worker.Outcome.DONE
    row = _job_row(bare_app, painting["id"])
    assert row.status == "done" and row.attempts == 2


# ------------------------------------------------------------ watchdog
def test_watchdog_requeues_a_stale_job_and_it_is_redone(make_app, astronaut_png):
    from server.watchdog import Watchdog

    app = make_app()
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    painting = start_painting(client, image["id"], max_size=32)
    stale = app.config["JOB_STALE_AFTER"] + 5
    _set_job(app, painting["id"], status="running", claim="d" * 32, attempts=1,
             started_at=_ago(stale), heartbeat_at=_ago(stale))
    report = Watchdog(app).check_once()
    assert report == {"failed": [], "requeued": [painting["id"]], "republished": [],
                      "renders": [], "video_chunks": {"republished": [], "failed": []},
                      "work": []}
    with worker_for(app, concurrency=1):
        body = wait_for(client, painting["id"])
    assert body["status"] == "done" and body["attempts"] == 2


def test_watchdog_fails_jobs_past_the_limits(bare_app, bare_client, astronaut_png):
    from server.watchdog import Watchdog

    image = upload_ok(bare_client, astronaut_png)
    cfg = bare_app.config
    too_long, exhausted, alive = (start_painting(bare_client, image["id"])["id"]
                                  for _ in range(3))
    _set_job(bare_app, too_long, status="running", claim="a" * 32, attempts=1,
             started_at=_ago(cfg["JOB_TIME_LIMIT"] + cfg["JOB_STALE_AFTER"] + 10),
             heartbeat_at=_ago(0))
    _set_job(bare_app, exhausted, status="running", claim="b" * 32,
             attempts=cfg["JOB_MAX_ATTEMPTS"], started_at=_ago(60), heartbeat_at=_ago(60))
    _set_job(bare_app, alive, status="running", claim="c" * 32, attempts=1,
             started_at=_ago(1), heartbeat_at=_ago(0))
    watchdog = Watchdog(bare_app, interval=0.05).start()
    try:
        deadline = time.monotonic() + 30
        while (_job_row(bare_app, too_long).status == "running"
               or _job_row(bare_app, exhausted).status == "running"):
            assert time.monotonic() < deadline, "the watchdog thread did not act"
            time.sleep(0.05)
    finally:
        watchdog.stop()
    assert (_job_row(bare_app, too_long).status,
            _job_row(bare_app, too_long).error_code) == ("failed", "timeout")
    assert (_job_row(bare_app, exhausted).status,
            _job_row(bare_app, exhausted).error_code) == ("failed", "worker_lost")
    assert _job_row(bare_app, alive).status == "running"


# ------------------------------------------------------------ restarts
def test_restart_republishes_queued_jobs_whose_messages_were_lost(make_app, astronaut_png):
    from server.embedded import recover_jobs

    first = make_app()
    client = first.test_client()
    image = upload_ok(client, astronaut_png)
    ids = [start_painting(client, image["id"], max_size=32, seed=i)["id"] for i in range(3)]
    if not first.config.get("BROKER_URL"):
        # The restart lost the queue files too.
        queue = os.path.join(first.instance_path, "broker", "queue")
        for name in os.listdir(queue):
            os.remove(os.path.join(queue, name))
    second = make_app()
    assert sorted(recover_jobs(second)) == sorted(ids)
    with worker_for(second):
        for painting_id in ids:
            deadline = time.monotonic() + 120
            while _job_row(second, painting_id).status not in ("done", "failed"):
                assert time.monotonic() < deadline, "a republished job never ran"
                time.sleep(0.05)
            row = _job_row(second, painting_id)
            assert (row.status, row.attempts) == ("done", 1)


# ---------------------------------------------- real processes, SIGKILL
#: Real processes on a busy machine (a fresh one loads or compiles the
#: engine first): more slack before silence counts as death.
SUBPROCESS_LIMITS = {"JOB_STALE_AFTER": 10}


def _wait_logged(client, painting_id, statuses, log, **kwargs):
    """``wait_for`` whose failure shows the end of a subprocess log."""
    try:
        return wait_for(client, painting_id, statuses, **kwargs)
    except AssertionError as exc:
        raise AssertionError(f"{exc}\n--- {log}:\n{log_tail(log)}") from None


def _warm(client, image_id):
    """Paint a tiny job and wait: the worker process has loaded the engine."""
    small = start_painting(client, image_id, max_size=16)
    assert wait_for(client, small["id"], timeout=300)["status"] == "done"

KILL_BACKENDS = pytest.mark.parametrize("backend", ["embedded", "scaleout"], indirect=True,
                                        scope="module")


@KILL_BACKENDS
def test_killed_worker_job_is_redone_by_another_worker(make_app, large_png, tmp_path):
    app = make_app()
    client = app.test_client()
    image = upload_ok(client, large_png)
    first = spawn("worker", app, tmp_path / "worker1.log", "--concurrency", "1",
                  "--loglevel", "WARNING", **SUBPROCESS_LIMITS)
    try:
        _warm(client, image["id"])
        painting = start_painting(client, image["id"], **SLOW)
        _wait_logged(client, painting["id"], ("running",), tmp_path / "worker1.log",
                     timeout=180, predicate=lambda b: b["progress"] > 0)
    finally:
        kill_tree(first)            # SIGKILL: parent and pool child, no goodbye
    assert client.get(painting["links"]["self"]).get_json()["status"] == "running"
    second = spawn("worker", app, tmp_path / "worker2.log", "--concurrency", "1",
                   "--loglevel", "WARNING", **SUBPROCESS_LIMITS)
    try:
        body = _wait_logged(client, painting["id"], TERMINAL, tmp_path / "worker2.log",
                            timeout=300)
    finally:
        stop(second)
    assert body["status"] in ("done", "failed")
    if body["status"] == "done":
        assert body["attempts"] == 2
        assert _result_kinds(app, painting["id"]) == STORED
    else:
        assert body["error"]["code"] in ("worker_lost", "too_many_attempts")


@KILL_BACKENDS
def test_killed_pool_process_job_is_redelivered_and_redone(make_app, large_png, tmp_path):
    app = make_app()
    client = app.test_client()
    image = upload_ok(client, large_png)
    worker = spawn("worker", app, tmp_path / "worker.log", "--concurrency", "1",
                   "--loglevel", "WARNING", **SUBPROCESS_LIMITS)
    try:
        _warm(client, image["id"])
        painting = start_painting(client, image["id"], **SLOW)
        _wait_logged(client, painting["id"], ("running",), tmp_path / "worker.log",
                     timeout=180, predicate=lambda b: b["progress"] > 0)
        pool = children(worker.pid)
        assert pool, "the prefork worker has no pool process"
        for pid in pool:
            os.kill(pid, signal.SIGKILL)
        body = _wait_logged(client, painting["id"], TERMINAL, tmp_path / "worker.log",
                            timeout=300)
    finally:
        stop(worker)
    assert body["status"] == "done", (body, log_tail(tmp_path / "worker.log"))
    assert body["attempts"] == 2
    assert _result_kinds(app, painting["id"]) == STORED


def test_restarted_embedded_server_runs_the_jobs_it_left(make_app, large_png, astronaut_png,
                                                         tmp_path):
    app = make_app()
    port = free_port()
    http = HttpClient(f"http://127.0.0.1:{port}")
    args = ("--port", str(port), "--concurrency", "1", "--loglevel", "WARNING")
    first_log, second_log = tmp_path / "serve1.log", tmp_path / "serve2.log"
    server = spawn("serve", app, first_log, *args, **SUBPROCESS_LIMITS)
    try:
        http.wait_until_up(server)
        status, big = http.upload(large_png)
        assert status == 201, (big, log_tail(first_log))
        status, small = http.upload(astronaut_png)
        assert status == 201, (small, log_tail(first_log))
        status, slow = http.json("POST", "/api/v1/paintings", {"image_id": big["id"], **SLOW})
        assert status == 202, (slow, log_tail(first_log))
        queued = []
        for seed in range(3):
            status, body = http.json("POST", "/api/v1/paintings",
                                     {"image_id": small["id"], "max_size": 32, "seed": seed})
            assert status == 202, (body, log_tail(first_log))
            queued.append(body["id"])
        http.wait_for(slow["id"], ("running",), predicate=lambda b: b["progress"] > 0)
    finally:
        kill_tree(server)           # the whole server, mid-painting
    states = {pid: _job_row(app, pid).status for pid in [slow["id"], *queued]}
    assert states[slow["id"]] == "running"
    assert all(states[pid] == "queued" for pid in queued), states
    server = spawn("serve", app, second_log, *args, **SUBPROCESS_LIMITS)
    try:
        http.wait_until_up(server)
        finals = [http.wait_for(pid, timeout=300) for pid in [slow["id"], *queued]]
    finally:
        stop(server)
    assert [body["status"] for body in finals] == ["done"] * 4, (finals, log_tail(second_log))
    assert finals[0]["attempts"] == 2
    assert all(body["attempts"] == 1 for body in finals[1:])
