"""The salience genetic search through the server (issue 11, seed 000 §2.2.4):
seconds per generation with the embedded default and with one and two
``painterly worker`` processes on Redis, and the speed-up of the second.

A search of ``--population`` (50) paintings at ``--size`` (512) px on
scikit-image's astronaut is started through the API (``POST
/api/v1/salience/paintings``, ``generations=2``); the bench polls the job and
times each generation as the server stores it: generation 0 (the first
population: includes every process's salience analysis, once) and
generation 2 (the ``population`` less its elite 10 %: new paintings bred,
rendered and scored, the analyses cached): the steady state.  Each generation is published as a
Celery group; the job's own worker evaluates what no other took.

* embedded: ``create_app`` + the embedded worker (threads pool,
  concurrency 2) on the filesystem broker, SQLite: what ``painterly serve``
  does;
* redis 1 / 2: SQLite + Redis at 127.0.0.1:6379 (skipped with a message if it
  does not answer), one then two ``painterly worker --concurrency 1``
  processes, each with ``NUMBA_NUM_THREADS=--numba-threads`` (default 1, so
  that on a 2-core machine each process stands for one machine of one core;
  with numba's default every process already uses every core for its
  kernels, and a second process on the same cores cannot add speed).

Run: ``.venv/bin/python bench/bench_salience_ga.py [--size 512] [--population 50]
[--quick]`` (``--quick``: 128 px, population 8, embedded only: a few seconds).
"""

from __future__ import annotations

import argparse
import io
import os
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ENTRY = "import sys; from server.cli import main; sys.exit(main(sys.argv[1:]))"


def _photo_png(size):
    import numpy as np
    from PIL import Image
    from skimage import data

    image = Image.fromarray(data.astronaut()).resize((size, size), Image.LANCZOS)
    buf = io.BytesIO()
    Image.fromarray(np.asarray(image)).save(buf, format="PNG")
    return buf.getvalue()


def _redis_reason():
    try:
        with socket.create_connection(("127.0.0.1", 6379), timeout=2) as sock:
            sock.sendall(b"PING\r\n")
            if not sock.recv(64).startswith(b"+PONG"):
                return "Redis on 127.0.0.1:6379 did not answer PING"
    except OSError as exc:
        return f"Redis on 127.0.0.1:6379 is unreachable ({exc})"
    return None


def _app(instance, **config):
    from server import create_app

    return create_app({"SECRET_KEY": "bench", "JOB_STALE_AFTER": 30, "PROGRESS_INTERVAL": 0.05,
                       **config}, instance_path=instance)


def _run(client, png, size, population):
    """Start a 2-generation search and time its generations; returns (g0, g2, total)."""
    image = client.post("/api/v1/images", data={"file": (io.BytesIO(png), "p.png")},
                        content_type="multipart/form-data").get_json()
    started = client.post("/api/v1/salience/paintings", json={
        "image_id": image["id"], "generations": 2, "population": population, "seed": 1,
        "max_size": size, "window": 10}).get_json()
    url = f"/api/v1/salience/paintings/{started['id']}"
    t0 = time.perf_counter()
    seen = {}
    while True:
        body = client.get(url).get_json()
        gen = body["salience"]["generation"]
        if body["status"] == "running" and "start" not in seen:
            seen["start"] = time.perf_counter()
        if gen is not None and gen not in seen:
            seen[gen] = time.perf_counter()
        if body["status"] in ("done", "failed", "cancelled"):
            break
        if time.perf_counter() - t0 > 900:
            raise RuntimeError(f"the search did not finish: {body['status']}, {body['stage']}")
        time.sleep(0.01)
    if body["status"] != "done":
        raise RuntimeError(f"the search ended {body['status']}: {body['error']}")
    start = seen.get("start", t0)
    g0 = seen[0] - start
    g2 = seen[2] - seen.get(1, seen[0])
    return g0, g2, body["timings"]


def _embedded(png, size, population):
    from server.embedded import EmbeddedWorker

    with tempfile.TemporaryDirectory() as tmp:
        app = _app(tmp)
        worker = EmbeddedWorker(app, concurrency=2).start()
        try:
            return _run(app.test_client(), png, size, population)
        finally:
            worker.stop()


def _spawn(instance, env, log):
    return subprocess.Popen([sys.executable, "-c", ENTRY, "worker", "--instance", instance,
                             "--concurrency", "1", "--loglevel", "WARNING"],
                            env=env, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def _redis(png, size, population, workers, numba_threads):
    import signal

    queue = f"painterly-bench-{uuid.uuid4().hex[:10]}"
    config = {"BROKER_URL": "redis://127.0.0.1:6379/14", "QUEUE_NAME": queue}
    with tempfile.TemporaryDirectory() as tmp:
        app = _app(tmp, **config)
        env = {k: v for k, v in os.environ.items() if not k.startswith("PAINTERLY_")}
        env.update({"PYTHONPATH": str(ROOT), "PAINTERLY_SECRET_KEY": "bench",
                    "PAINTERLY_BROKER_URL": config["BROKER_URL"],
                    "PAINTERLY_QUEUE_NAME": queue, "PAINTERLY_JOB_STALE_AFTER": "30"})
        if numba_threads:
            env["NUMBA_NUM_THREADS"] = str(numba_threads)
        log = open(Path(tmp) / "workers.log", "ab")
        procs = [_spawn(tmp, env, log) for _ in range(workers)]
        try:
            client = app.test_client()
            # Warm every process (imports, compiled kernels) with a tiny painting each.
            tiny = client.post("/api/v1/images", data={"file": (io.BytesIO(_photo_png(16)),
                                                                  "t.png")},
                               content_type="multipart/form-data").get_json()
            for _ in range(2 * workers):
                client.post("/api/v1/paintings", json={"image_id": tiny["id"],
                                                        "painter": "salience", "max_size": 16})
            time.sleep(1.0)
            deadline = time.perf_counter() + 300
            while any(p["status"] in ("queued", "running") for p in
                      client.get("/api/v1/paintings").get_json()["paintings"]):
                if time.perf_counter() > deadline:
                    raise RuntimeError("the workers did not start")
                time.sleep(0.1)
            return _run(client, png, size, population)
        finally:
            for p in procs:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                    p.wait(timeout=30)
                except Exception:
                    os.killpg(p.pid, signal.SIGKILL)
            log.close()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--numba-threads", type=int, default=1,
                        help="NUMBA_NUM_THREADS of each worker process (default 1: a worker "
                             "process stands for one core of its own machine; 0: numba's "
                             "default, all cores)")
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    size, population = (128, 8) if args.quick else (args.size, args.population)
    png = _photo_png(size)
    print(f"salience GA through the server: {population} paintings at {size} x {size} px, "
          f"generation 0 (with the analyses) and generation 2 "
          f"({population - max(1, round(0.1 * population))} bred)")
    g0, g2, timings = _embedded(png, size, population)
    print(f"  embedded (threads pool x2, filesystem broker): generation 0 {g0:6.2f} s, "
          f"generation 2 {g2:6.2f} s  (driver evaluated {timings['evaluated_by_driver']:.0f} "
          f"of {timings['evaluations']:.0f})")
    if args.quick:
        print("  --quick: the worker-process comparison on Redis is skipped")
        return 0
    reason = _redis_reason()
    if reason:
        print(f"  skipped the Redis runs: {reason}")
        return 0
    results = {}
    for workers in (1, 2):
        g0, g2, timings = _redis(png, size, population, workers, args.numba_threads)
        results[workers] = g2
        print(f"  redis, {workers} worker process(es), NUMBA_NUM_THREADS "
              f"{args.numba_threads or 'default'}: generation 0 {g0:6.2f} s, generation 2 "
              f"{g2:6.2f} s  (driver evaluated {timings['evaluated_by_driver']:.0f} of "
              f"{timings['evaluations']:.0f})")
    print(f"  speed-up of a second worker process: {results[1] / results[2]:.2f}x "
          f"(generation 2)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
