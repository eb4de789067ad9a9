"""Helpers of the web studio tests: service probes, settings, uploads, polling.

Imported by ``conftest.py`` and the test modules of this folder.
"""

from __future__ import annotations

import contextlib
import io
import socket
import time
import uuid

import numpy as np
import pytest
from PIL import Image

REDIS_HOST, REDIS_PORT = "127.0.0.1", 6379
PG_DSN = "host=127.0.0.1 port=5432 user=postgres dbname=test connect_timeout=3"
PG_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/test"

TERMINAL = ("done", "failed", "cancelled")


# ----------------------------------------------------------- services
def redis_reachable():
    """None if Redis answers PING, else the reason."""
    try:
        with socket.create_connection((REDIS_HOST, REDIS_PORT), timeout=2) as sock:
            sock.sendall(b"PING\r\n")
            reply = sock.recv(64)
    except OSError as exc:
        return f"Redis on {REDIS_HOST}:{REDIS_PORT} is unreachable ({exc})"
    if not reply.startswith(b"+PONG"):
        return f"Redis on {REDIS_HOST}:{REDIS_PORT} answered {reply!r} to PING"
    return None


def postgres_reachable():
    """None if PostgreSQL accepts a connection, else the reason."""
    try:
        import psycopg
    except ImportError:
        return "psycopg is not installed (pip install 'psycopg[binary]')"
    try:
        with psycopg.connect(PG_DSN) as conn:
            conn.execute("SELECT 1")
    except Exception as exc:
        return f"PostgreSQL ({PG_DSN.rsplit(' connect_timeout', 1)[0]}) is unreachable ({exc})"
    return None


def _redis_config():
    reason = redis_reachable()
    if reason:
        pytest.skip(f"{reason}: the Redis variant of this test did not run")
    return {"BROKER_URL": f"redis://{REDIS_HOST}:{REDIS_PORT}/15",
            "QUEUE_NAME": f"painterly-test-{uuid.uuid4().hex[:12]}"}


def _create_schema():
    reason = postgres_reachable()
    if reason:
        pytest.skip(f"{reason}: the PostgreSQL variant of this test did not run")
    import psycopg

    name = f"painterly_test_{uuid.uuid4().hex[:12]}"
    with psycopg.connect(PG_DSN, autocommit=True) as conn:
        conn.execute(f'CREATE SCHEMA "{name}"')
    return name


class Backend:
    """Storage and broker of a test: ``embedded``, ``redis``, ``postgres`` or ``scaleout``.

    Each :meth:`config` call gives fresh isolation: a queue name of its own on
    Redis, a schema of its own in PostgreSQL (dropped by :meth:`close`).
    """

    NAMES = ("embedded", "redis", "postgres", "scaleout")

    def __init__(self, name):
        if name not in self.NAMES:
            raise ValueError(f"unknown backend {name!r}")
        self.name = name
        self.schemas = []
        self.queues = []

    @property
    def uses_redis(self):
        return self.name in ("redis", "scaleout")

    @property
    def uses_postgres(self):
        return self.name in ("postgres", "scaleout")

    def config(self):
        config = {}
        if self.uses_redis:
            config.update(_redis_config())
            self.queues.append(config["QUEUE_NAME"])
        if self.uses_postgres:
            schema = _create_schema()
            self.schemas.append(schema)
            config["DATABASE_URL"] = f"{PG_URL}?options=-csearch_path%3D{schema}"
        return config

    def close(self):
        if self.queues:
            import redis

            client = redis.Redis(host=REDIS_HOST, port=REDIS_PORT, db=15)
            for queue in self.queues:
                client.delete(queue, f"_kombu.binding.{queue}",
                              f"_kombu.binding_permanent.{queue}")
            client.close()
            self.queues.clear()
        if self.schemas:
            import psycopg

            with psycopg.connect(PG_DSN, autocommit=True) as conn:
                for schema in self.schemas:
                    conn.execute(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE')
            self.schemas.clear()


def base_config(**overrides):
    config = {
        "TESTING": True,
        "SECRET_KEY": "test-secret",
        "DEFAULT_MAX_SIZE": 64,
        "JOB_STALE_AFTER": 2,
        "WATCHDOG_INTERVAL": 0.5,
        "PROGRESS_INTERVAL": 0.02,
        "THUMBNAIL_SIZE": 64,
    }
    config.update(overrides)
    return config


_running_workers = []


@contextlib.contextmanager
def worker_for(app, concurrency=2):
    """A real Celery worker (threads pool) for ``app``, in a thread of this process.

    Only one at a time: Celery keeps worker state in globals (its shutdown
    flag stops every worker of the process, and tasks are looked up in the
    current app), so a second in-process worker would stop the first.
    """
    from celery.contrib.testing.worker import start_worker

    if _running_workers:
        raise RuntimeError("another in-process test worker is running; use one per test "
                           "module (the module's `worker`) or a `make_app` app without it")
    _running_workers.append(app)
    try:
        with start_worker(app.extensions["celery"], pool="threads", concurrency=concurrency,
                          perform_ping_check=False, queues=[app.config["QUEUE_NAME"]],
                          loglevel="WARNING", shutdown_timeout=60) as worker:
            yield worker
    finally:
        _running_workers.remove(app)


def png_bytes(array):
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(array, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def upload(client, data, *, filename="photo.png", headers=None):
    return client.post("/api/v1/images", data={"file": (io.BytesIO(data), filename)},
                       headers=headers or {}, content_type="multipart/form-data")


def upload_ok(client, data, **kwargs):
    response = upload(client, data, **kwargs)
    assert response.status_code == 201, response.get_data(as_text=True)
    return response.get_json()


def start_painting(client, image_id, headers=None, **fields):
    response = client.post("/api/v1/paintings", json={"image_id": image_id, **fields},
                           headers=headers or {})
    assert response.status_code == 202, response.get_data(as_text=True)
    return response.get_json()


def wait_for(client, painting_id, statuses=TERMINAL, *, timeout=120, headers=None,
             predicate=None):
    """Poll a painting until its status is in ``statuses`` (bounded)."""
    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/v1/paintings/{painting_id}", headers=headers or {}).get_json()
        if body["status"] in statuses and (predicate is None or predicate(body)):
            return body
        if time.monotonic() > deadline:
            raise AssertionError(f"painting {painting_id} never reached {statuses}: {body}")
        time.sleep(0.02)


def assert_json_error(response, status, code=None, field=None):
    """The response is the JSON error shape with ``status`` (and ``code``/``field``)."""
    assert response.status_code == status, (response.status_code,
                                            response.get_data(as_text=True)[:500])
    assert response.mimetype == "application/json"
    body = response.get_json()
    assert set(body) == {"error"}, body
    error = body["error"]
    assert isinstance(error["code"], str) and isinstance(error["message"], str)
    assert error["message"] and "Traceback" not in error["message"]
    if code is not None:
        assert error["code"] == code, error
    if field is not None:
        assert error.get("field") == field, error
        if field != "file":       # image errors explain the image instead
            assert field.split(".")[-1] in error["message"], error
    return error


# ------------------------------------------------------- subprocesses
REPO_ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
_ENTRY = "import sys; from server.cli import main; sys.exit(main(sys.argv[1:]))"


def server_env(app, **extra):
    """Environment for a ``painterly`` subprocess sharing ``app``'s storage and broker."""
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith("PAINTERLY_")}
    env["PYTHONPATH"] = str(REPO_ROOT)
    # The warm-up of every painter (server.warmup) would add a minute of CPU to
    # each subprocess on a busy machine; the layered painter's is what tests use.
    settings = {"WARMUP_PAINTERS": '["layered"]',
                "SECRET_KEY": app.config["SECRET_KEY"], "QUEUE_NAME": app.config["QUEUE_NAME"],
                "JOB_STALE_AFTER": app.config["JOB_STALE_AFTER"],
                "WATCHDOG_INTERVAL": app.config["WATCHDOG_INTERVAL"],
                "PROGRESS_INTERVAL": app.config["PROGRESS_INTERVAL"]}
    for key in ("DATABASE_URL", "BROKER_URL"):
        if app.config.get(key):
            settings[key] = app.config[key]
    settings.update(extra)
    for key, value in settings.items():
        env[f"PAINTERLY_{key}"] = str(value)
    return env


def spawn(command, app, log_path, *args, **extra_env):
    """Start ``painterly <command> --instance <app's> *args`` in a new session."""
    import subprocess
    import sys

    log = open(log_path, "ab")
    return subprocess.Popen([sys.executable, "-c", _ENTRY, command, "--instance",
                             app.instance_path, *args],
                            env=server_env(app, **extra_env), cwd=REPO_ROOT,
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def log_tail(path, lines=40):
    """The end of a subprocess log, for assertion messages."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            return "".join(fh.readlines()[-lines:])
    except FileNotFoundError:
        return f"(no log at {path})"


def kill_tree(process, sig=None):
    """Send ``sig`` (default SIGKILL) to the process group and reap it."""
    import os
    import signal

    sig = signal.SIGKILL if sig is None else sig
    try:
        os.killpg(process.pid, sig)
    except ProcessLookupError:
        pass
    try:
        process.wait(timeout=60)
    except Exception:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)


def stop(process):
    """Warm shutdown (SIGTERM), then SIGKILL if it lingers."""
    import signal
    import subprocess

    try:
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=60)
    except subprocess.TimeoutExpired:
        pass
    kill_tree(process)


def children(pid):
    """Ids of the child processes of ``pid`` (Linux)."""
    try:
        with open(f"/proc/{pid}/task/{pid}/children", encoding="ascii") as fh:
            return [int(p) for p in fh.read().split()]
    except FileNotFoundError:
        return []


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class HttpClient:
    """A tiny HTTP client with a cookie jar, for servers run as subprocesses."""

    def __init__(self, base_url):
        import http.cookiejar
        import urllib.request

        self.base_url = base_url.rstrip("/")
        self.opener = urllib.request.build_opener(
            urllib.request.HTTPCookieProcessor(http.cookiejar.CookieJar()))

    def request(self, method, path, body=None, headers=None):
        import urllib.error
        import urllib.request

        req = urllib.request.Request(self.base_url + path, data=body, method=method,
                                     headers=headers or {})
        try:
            with self.opener.open(req, timeout=30) as response:
                return response.status, response.read()
        except urllib.error.HTTPError as exc:
            return exc.code, exc.read()

    def json(self, method, path, payload=None):
        import json

        body = None if payload is None else json.dumps(payload).encode()
        status, data = self.request(method, path, body,
                                    {"Content-Type": "application/json"} if body else {})
        return status, (json.loads(data) if data else None)

    def upload(self, data, filename="photo.png"):
        import json

        boundary = uuid.uuid4().hex
        body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; "
                f"filename=\"{filename}\"\r\nContent-Type: application/octet-stream\r\n\r\n"
                ).encode() + data + f"\r\n--{boundary}--\r\n".encode()
        status, raw = self.request("POST", "/api/v1/images", body,
                                   {"Content-Type": f"multipart/form-data; boundary={boundary}"})
        return status, json.loads(raw)

    def wait_until_up(self, process, timeout=120):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if process.poll() is not None:
                raise AssertionError(f"the server exited with {process.returncode}")
            try:
                status, _ = self.request("GET", "/healthz")
                if status == 200:
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise AssertionError("the server did not come up")

    def wait_for(self, painting_id, statuses=TERMINAL, *, timeout=300, predicate=None):
        deadline = time.monotonic() + timeout
        while True:
            status, body = self.json("GET", f"/api/v1/paintings/{painting_id}")
            assert status == 200, body
            if body["status"] in statuses and (predicate is None or predicate(body)):
                return body
            if time.monotonic() > deadline:
                raise AssertionError(f"painting {painting_id} never reached {statuses}: {body}")
            time.sleep(0.05)
