"""Benchmark of the web studio over HTTP, against ``painterly serve`` on loopback.

1. Time from ``POST /api/v1/paintings`` to status ``done`` for a 1024² photo
   with the Impressionist preset, on the embedded default (filesystem broker,
   SQLite, threads pool), and the API overhead beyond the engine's own time
   (``timings.total``), split into: waiting in the queue, decoding the upload,
   encoding PNG/SVG/JSON, storing and noticing ``done``.
2. N concurrent clients, each uploading a photo and painting it: errors,
   total time, and the server's resident memory before and at its peak.

Every loop is bounded in count and time and talks only to 127.0.0.1.

Usage::

    python bench/bench_api.py [--runs 3] [--concurrent 20] [--json bench/out/bench_api.json]
"""

from __future__ import annotations

import argparse
import concurrent.futures
import datetime as dt
import http.cookiejar
import io
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import uuid
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
ENTRY = "import sys; from server.cli import main; sys.exit(main(sys.argv[1:]))"
DEADLINE_S = 600          # no single wait in this script lasts longer


class Client:
    """HTTP with a cookie jar (one owner per client)."""

    def __init__(self, base):
        self.base = base
        self.opener = urllib.request.build_opener(
            urllib.request.HTTPCookieProcessor(http.cookiejar.CookieJar()))

    def call(self, method, path, body=None, headers=None):
        req = urllib.request.Request(self.base + path, data=body, method=method,
                                     headers=headers or {})
        try:
            with self.opener.open(req, timeout=60) as resp:
                return resp.status, resp.read()
        except urllib.error.HTTPError as exc:
            return exc.code, exc.read()

    def json(self, method, path, payload=None):
        body = None if payload is None else json.dumps(payload).encode()
        status, data = self.call(method, path, body,
                                 {"Content-Type": "application/json"} if body else None)
        return status, json.loads(data) if data else None

    def upload(self, png):
        boundary = uuid.uuid4().hex
        body = (f'--{boundary}\r\nContent-Disposition: form-data; name="file"; '
                f'filename="photo.png"\r\nContent-Type: image/png\r\n\r\n').encode()
        body += png + f"\r\n--{boundary}--\r\n".encode()
        status, data = self.call("POST", "/api/v1/images", body,
                                 {"Content-Type": f"multipart/form-data; boundary={boundary}"})
        return status, json.loads(data)

    def paint_and_wait(self, payload, poll=0.025):
        """POST a painting and poll it; returns (seconds POST->done, final body)."""
        start = time.perf_counter()
        status, body = self.json("POST", "/api/v1/paintings", payload)
        if status != 202:
            raise RuntimeError(f"POST /paintings answered {status}: {body}")
        deadline = time.monotonic() + DEADLINE_S
        while body["status"] not in ("done", "failed", "cancelled"):
            if time.monotonic() > deadline:
                raise RuntimeError(f"painting {body['id']} not done in {DEADLINE_S} s")
            time.sleep(poll)
            status, body = self.json("GET", f"/api/v1/paintings/{body['id']}")
        elapsed = time.perf_counter() - start
        if body["status"] != "done":
            raise RuntimeError(f"painting {body['id']} ended {body['status']}: {body['error']}")
        return elapsed, body


def photo_png(size):
    import numpy as np
    from PIL import Image
    from skimage import data

    image = Image.fromarray(data.astronaut()).resize((size, size), Image.BICUBIC)
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image)).save(buffer, format="PNG")
    return buffer.getvalue()


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def rss_kib(pid):
    """(VmRSS, VmHWM) of ``pid`` in KiB."""
    values = {}
    with open(f"/proc/{pid}/status", encoding="ascii") as fh:
        for line in fh:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = int(rest.split()[0])
    return values.get("VmRSS", 0), values.get("VmHWM", 0)


def wait_for_thumbnails(client, timeout=120):
    """Let ``serve``'s warm-up (engine load + preset thumbnails) finish first."""
    status, body = client.json("GET", "/api/v1/presets")
    deadline = time.monotonic() + timeout
    for preset in body["presets"]:
        while client.call("GET", preset["thumbnail_url"])[0] != 200:
            if time.monotonic() > deadline:
                raise RuntimeError("thumbnails not ready")
            time.sleep(0.1)


def start_server(instance, port, log):
    env = {k: v for k, v in os.environ.items() if not k.startswith("PAINTERLY_")}
    env["PYTHONPATH"] = str(REPO)
    proc = subprocess.Popen([sys.executable, "-c", ENTRY, "serve", "--port", str(port),
                             "--instance", str(instance), "--loglevel", "WARNING"],
                            cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    client = Client(f"http://127.0.0.1:{port}")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"painterly serve exited with {proc.returncode}")
        try:
            if client.call("GET", "/healthz")[0] == 200:
                return proc
        except OSError:
            pass
        time.sleep(0.1)
    raise RuntimeError("painterly serve did not come up in 120 s")


def _seconds(a, b):
    return (dt.datetime.fromisoformat(b.replace("Z", "+00:00"))
            - dt.datetime.fromisoformat(a.replace("Z", "+00:00"))).total_seconds()


def latency(client, image_id, runs, size):
    """One cold and ``runs`` warm paintings of the uploaded image, one at a time."""
    rows = []
    for i in range(runs + 1):
        wall, body = client.paint_and_wait({"image_id": image_id, "preset": "impressionist",
                                            "max_size": size, "seed": 100 + i})
        t = body["timings"]
        rows.append({
            "cold": i == 0,
            "post_to_done_s": wall,
            "engine_total_s": t["total"],
            "overhead_s": wall - t["total"],
            "queue_wait_s": _seconds(body["created_at"], body["started_at"]),
            "decode_resize_s": t["server_paint"] - t["total"],
            "encode_png_svg_json_s": t["server_encode"],
            "finish_to_seen_s": wall - _seconds(body["created_at"], body["finished_at"]),
            "stroke_count": body["stroke_count"],
        })
    return rows


def concurrent_run(base, png, clients, size):
    def one(k):
        c = Client(base)
        status, image = c.upload(png)
        if status != 201:
            raise RuntimeError(f"upload answered {status}: {image}")
        wall, body = c.paint_and_wait({"image_id": image["id"], "preset": "impressionist",
                                       "max_size": size, "seed": k}, poll=0.05)
        return wall

    start = time.perf_counter()
    errors, walls = [], []
    with concurrent.futures.ThreadPoolExecutor(clients) as pool:
        for future in concurrent.futures.as_completed([pool.submit(one, k)
                                                       for k in range(clients)]):
            try:
                walls.append(future.result())
            except Exception as exc:
                errors.append(str(exc))
    return {"clients": clients, "size": size, "errors": errors,
            "total_s": time.perf_counter() - start,
            "per_job_post_to_done_s": {"min": min(walls, default=0),
                                       "median": statistics.median(walls) if walls else 0,
                                       "max": max(walls, default=0)}}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="warm latency runs (after 1 cold)")
    parser.add_argument("--size", type=int, default=1024, help="photo and painting size")
    parser.add_argument("--concurrent", type=int, default=20, help="concurrent clients")
    parser.add_argument("--concurrent-size", type=int, default=512,
                        help="photo and painting size of the concurrent run")
    parser.add_argument("--json", type=Path, default=None, help="also write results here")
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.runs, args.size, args.concurrent, args.concurrent_size = 1, 64, 2, 64

    with tempfile.TemporaryDirectory(prefix="painterly-bench-") as tmp:
        port = free_port()
        base = f"http://127.0.0.1:{port}"
        with open(Path(tmp) / "serve.log", "wb") as log:
            proc = start_server(Path(tmp) / "instance", port, log)
            try:
                owner = Client(base)
                wait_for_thumbnails(owner)
                status, image = owner.upload(photo_png(args.size))
                if status != 201:
                    raise RuntimeError(f"upload answered {status}: {image}")
                rows = latency(owner, image["id"], args.runs, args.size)
                rss_before, _ = rss_kib(proc.pid)
                conc = concurrent_run(base, photo_png(args.concurrent_size), args.concurrent,
                                      args.concurrent_size)
                rss_after, rss_peak = rss_kib(proc.pid)
                conc["server_rss_mib"] = {"before": rss_before / 1024,
                                          "after": rss_after / 1024,
                                          "peak": rss_peak / 1024}
            finally:
                os.killpg(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()

    warm = [r for r in rows if not r["cold"]] or rows
    summary = {
        "size": args.size, "cpus": os.cpu_count(),
        "latency_runs": rows,
        "warm_median": {k: statistics.median(r[k] for r in warm)
                        for k in warm[0] if k.endswith("_s")},
        "concurrent": conc,
    }
    text = json.dumps(summary, indent=2)
    print(text)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n")
    return 1 if conc["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
