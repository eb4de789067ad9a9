"""Paintings per minute through the HTTP API: Redis workers, and the embedded default.

1. ``painterly serve --no-worker`` with 1, 2 and 4 ``painterly worker``
   processes (``--concurrency 1`` each, ``NUMBA_NUM_THREADS`` = cores /
   processes as the README advises) on Redis (127.0.0.1:6379, database 13
   and a queue name of this run only, so that nothing else is disturbed):
   ``--jobs`` small paintings posted at once, the time from the first POST to
   the last ``done``.
2. The embedded default (``painterly serve``: filesystem broker, SQLite,
   threads pool) under ``--users`` concurrent users, each a thread that
   uploads a small photo, posts a painting and polls it until done.

Every row waits for the processes' warm-up first, prints paintings per
minute, the load average while it ran, and a projection per core (paintings
per minute divided by the cores of this machine: what each core adds when
the work scales with cores).  Without Redis the worker rows are skipped with
the reason.

    python bench/bench_throughput.py [--jobs 12] [--users 20] [--size 256] [--workers 1,2,4]
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_api import ENTRY, REPO, Client, free_port, photo_png

REDIS = ("127.0.0.1", 6379)
REDIS_DB = 13
DEADLINE_S = 1800


def redis_missing():
    import socket

    try:
        with socket.create_connection(REDIS, timeout=2) as sock:
            sock.sendall(b"PING\r\n")
            if not sock.recv(64).startswith(b"+PONG"):
                return "Redis did not answer PING"
    except OSError as exc:
        return f"Redis on {REDIS[0]}:{REDIS[1]} is unreachable ({exc})"
    return None


def _env(settings, **extra):
    env = {k: v for k, v in os.environ.items() if not k.startswith("PAINTERLY_")}
    env["PYTHONPATH"] = str(REPO)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.update({f"PAINTERLY_{k}": (v if isinstance(v, str) else json.dumps(v))
                for k, v in settings.items()})
    env.update(extra)
    return env


def spawn(command, args, settings, log, **extra):
    return subprocess.Popen([sys.executable, "-c", ENTRY, command, *args], cwd=REPO,
                            env=_env(settings, **extra), stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def stop(proc):
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(60)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def wait_up(proc, client, *, ready=True):
    """Until /healthz answers (and, with ``ready``, the web process is warm)."""
    deadline = time.monotonic() + DEADLINE_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"painterly serve exited with {proc.returncode}")
        try:
            status, body = client.json("GET", "/healthz")
            if status == 200 and (not ready or body.get("engine") != "warming"):
                return
        except OSError:
            pass
        time.sleep(0.2)
    raise RuntimeError("painterly serve did not come up")


def wait_log(path, text, count, timeout=DEADLINE_S):
    """Until ``text`` occurs ``count`` times in the log at ``path``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.read_text(errors="replace").count(text) >= count:
            return True
        time.sleep(0.5)
    return False


def burst(client, image_id, jobs, size):
    """Post ``jobs`` paintings at once and wait for all; (seconds, latencies)."""
    t0 = time.perf_counter()
    ids, posted = [], {}
    for k in range(jobs):
        status, body = client.json("POST", "/api/v1/paintings", {
            "image_id": image_id, "preset": "impressionist", "max_size": size, "seed": k})
        if status != 202:
            raise RuntimeError(f"POST /paintings answered {status}: {body}")
        ids.append(body["id"])
        posted[body["id"]] = time.perf_counter()
    latencies = {}
    deadline = time.monotonic() + DEADLINE_S
    while len(latencies) < len(ids):
        if time.monotonic() > deadline:
            raise RuntimeError("the burst did not finish")
        for pid in ids:
            if pid in latencies:
                continue
            body = client.json("GET", f"/api/v1/paintings/{pid}")[1]
            if body["status"] in ("failed", "cancelled"):
                raise RuntimeError(f"painting {pid} ended {body['status']}: {body.get('error')}")
            if body["status"] == "done":
                latencies[pid] = time.perf_counter() - posted[pid]
        time.sleep(0.1)
    return time.perf_counter() - t0, list(latencies.values())


def _load():
    return os.getloadavg()[0]


def row(label, jobs, seconds, latencies, load):
    per_min = jobs / seconds * 60
    return {"setup": label, "jobs": jobs, "seconds": seconds, "per_min": per_min,
            "per_core": per_min / (os.cpu_count() or 1),
            "median_s": statistics.median(latencies), "max_s": max(latencies), "load": load}


def redis_rows(tmp, counts, jobs, size, png, painters):
    queue = f"painterly-bench-{uuid.uuid4().hex[:10]}"
    settings = {"BROKER_URL": f"redis://{REDIS[0]}:{REDIS[1]}/{REDIS_DB}", "QUEUE_NAME": queue,
                "WARMUP_PAINTERS": painters, "MAX_ACTIVE_JOBS": 10_000}
    cores = os.cpu_count() or 1
    rows = []
    for n in counts:
        instance = tmp / f"redis-{n}"
        port = free_port()
        web_log = tmp / f"web-{n}.log"
        with open(web_log, "ab") as log:
            web = spawn("serve", ["--no-worker", "--port", str(port), "--instance",
                                  str(instance), "--loglevel", "WARNING"], settings, log)
        workers = []
        try:
            client = Client(f"http://127.0.0.1:{port}")
            wait_up(web, client)
            for k in range(n):
                wlog = tmp / f"worker-{n}-{k}.log"
                with open(wlog, "ab") as log:
                    workers.append((spawn("worker", [
                        "--instance", str(instance), "--concurrency", "1", "--loglevel", "INFO",
                        "--hostname", f"bench{k}-{queue}@%h"], settings, log,
                        NUMBA_NUM_THREADS=str(max(1, cores // n))), wlog))
            for _, wlog in workers:
                if not wait_log(wlog, "engine warmed up", 1):
                    raise RuntimeError(f"a worker did not warm up: {wlog}")
            status, image = client.upload(png)
            if status != 201:
                raise RuntimeError(f"upload answered {status}: {image}")
            load0 = _load()
            seconds, latencies = burst(client, image["id"], jobs, size)
            rows.append(row(f"redis, {n} worker{'s' if n > 1 else ''}", jobs, seconds,
                            latencies, (load0 + _load()) / 2))
        finally:
            for proc, _ in workers:
                stop(proc)
            stop(web)
    return rows


def embedded_row(tmp, users, size, png, painters):
    port = free_port()
    instance = tmp / "embedded"
    settings = {"WARMUP_PAINTERS": painters, "MAX_ACTIVE_JOBS": 10_000}
    with open(tmp / "embedded.log", "ab") as log:
        web = spawn("serve", ["--port", str(port), "--instance", str(instance),
                              "--loglevel", "WARNING"], settings, log)
    try:
        wait_up(web, Client(f"http://127.0.0.1:{port}"))

        def user(k):
            c = Client(f"http://127.0.0.1:{port}")
            status, image = c.upload(png)
            if status != 201:
                raise RuntimeError(f"upload answered {status}: {image}")
            return c.paint_and_wait({"image_id": image["id"], "preset": "impressionist",
                                     "max_size": size, "seed": k}, poll=0.1)[0]

        load0 = _load()
        t0 = time.perf_counter()
        with concurrent.futures.ThreadPoolExecutor(users) as pool:
            latencies = list(pool.map(user, range(users)))
        seconds = time.perf_counter() - t0
    finally:
        stop(web)
    return row(f"embedded, {users} users", users, seconds, latencies, (load0 + _load()) / 2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=12, help="paintings per Redis burst")
    ap.add_argument("--users", type=int, default=20, help="concurrent users of the embedded row")
    ap.add_argument("--size", type=int, default=256, help="longest side of each painting")
    ap.add_argument("--workers", default="1,2,4", help="worker process counts")
    ap.add_argument("--painters", default="layered",
                    help="painters the processes warm up (comma-separated; default layered)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: 2 jobs, 1 worker, 3 users, 96 px")
    args = ap.parse_args(argv)
    if args.quick:
        args.jobs, args.workers, args.users, args.size = 2, "1", 3, 96
    counts = [int(n) for n in args.workers.split(",") if n.strip()]
    painters = [p for p in args.painters.split(",") if p]
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}, "
          f"{os.cpu_count()} cores; impressionist at {args.size} px")
    png = photo_png(max(args.size, 64))
    rows = []
    with tempfile.TemporaryDirectory(prefix="painterly-throughput-") as tmp:
        tmp = Path(tmp)
        reason = redis_missing()
        if reason:
            print(f"Redis rows skipped: {reason}")
        else:
            rows += redis_rows(tmp, counts, args.jobs, args.size, png, painters)
        rows.append(embedded_row(tmp, args.users, args.size, png, painters))
    print(f"\n{'setup':<22} {'jobs':>5} {'seconds':>8} {'per min':>8} {'per core':>9} "
          f"{'median s':>9} {'max s':>7} {'load':>6}")
    for r in rows:
        print(f"{r['setup']:<22} {r['jobs']:>5} {r['seconds']:8.1f} {r['per_min']:8.1f} "
              f"{r['per_core']:9.1f} {r['median_s']:9.2f} {r['max_s']:7.2f} {r['load']:6.2f}")
    print("per core: paintings per minute / cores of this machine; a machine of C quiet "
          "cores projects to about C x that (the rows ran on a shared machine at the load "
          "shown)")
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
