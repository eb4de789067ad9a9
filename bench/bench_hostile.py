"""Benchmark of the server under hostile files, an owner's flood and large uploads (issue 18).

1. Time to reject each hostile file: in the engine (``painter.imageio.inspect_image``
   with the server's frame cap) and over HTTP (``POST /api/v1/images`` against
   ``painterly serve``), with Pillow's own ``n_frames`` walk for comparison.
2. An owner's flood: one owner POSTs N paintings (the quota answers 429 past
   ``MAX_ACTIVE_JOBS``), then a light user's small painting: its POST -> done
   time, how many jobs started before it, and the server's peak RSS.
3. Eight concurrent large uploads: statuses, ``/healthz`` latency meanwhile and
   the server's peak RSS (its high-water mark is reset between phases through
   ``/proc/<pid>/clear_refs``).

Every loop is bounded; it talks only to 127.0.0.1.

Usage::

    python bench/bench_hostile.py [--quick] [--flood 200] [--upload-side 5000] [--json out.json]
"""

from __future__ import annotations

import argparse
import concurrent.futures
import io
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_api import Client, free_port, rss_kib, start_server  # noqa: E402
from hostile_files import gif_frames, tiff_pages, tiff_strips  # noqa: E402

FRAME_CAP = 100            # the server's MAX_IMAGE_FRAMES default


def zero_png(side):
    """A valid all-black grey PNG of side x side: a decompression bomb of a few KB per Mpx."""
    import struct
    import zlib

    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload
                + struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))

    compressor = zlib.compressobj(9)
    row = b"\x00" * (side + 1)
    idat = b"".join(compressor.compress(row) for _ in range(side)) + compressor.flush()
    header = struct.pack(">IIBBBBB", side, side, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", idat)
            + chunk(b"IEND", b""))


def hostile_files(quick):
    if quick:
        return {"tiff_5000_pages": tiff_pages(5_000), "gif_100000_frames": gif_frames(100_000),
                "tiff_200000_strips": tiff_strips(200_000), "png_bomb_8000sq": zero_png(8_000)}
    return {"tiff_5000_pages": tiff_pages(5_000), "tiff_20000_pages": tiff_pages(20_000),
            "tiff_300000_pages": tiff_pages(300_000), "gif_1000000_frames": gif_frames(10**6),
            "tiff_200000_strips": tiff_strips(200_000), "png_bomb_20000sq": zero_png(20_000)}


def engine_rejections(files):
    from painter.errors import ImageError
    from painter.imageio import inspect_image

    out = {}
    for name, data in files.items():
        start = time.perf_counter()
        try:
            inspect_image(data, max_frames=FRAME_CAP)
            verdict = "accepted"
        except (ImageError, ValueError) as exc:
            verdict = type(exc).__name__
        out[name] = {"bytes": len(data), "verdict": verdict,
                     "seconds": round(time.perf_counter() - start, 6)}
    return out


def pillow_n_frames(data, limit_s=60.0):
    """Seconds Pillow's own n_frames takes (what the server did before), in a thread."""
    from PIL import Image

    result = {}

    def run():
        start = time.perf_counter()
        with Image.open(io.BytesIO(data)) as im:
            result["frames"] = im.n_frames
        result["seconds"] = round(time.perf_counter() - start, 3)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(limit_s)
    return result or {"seconds": f">{limit_s}"}


def http_rejections(base, files):
    out = {}
    for name, data in files.items():
        client = Client(base)
        start = time.perf_counter()
        status, body = client.upload(data)
        out[name] = {"status": status, "code": body.get("error", {}).get("code"),
                     "seconds": round(time.perf_counter() - start, 4)}
    return out


def reset_peak(pid):
    try:
        with open(f"/proc/{pid}/clear_refs", "w", encoding="ascii") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def wait_done(client, painting_id, timeout=600):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status, body = client.json("GET", f"/api/v1/paintings/{painting_id}")
        if body["status"] in ("done", "failed", "cancelled"):
            return body
        time.sleep(0.05)
    raise RuntimeError(f"painting {painting_id} not done in {timeout} s")


def flood(base, pid, photo, count, size):
    reset_peak(pid)
    heavy, light = Client(base), Client(base)
    _, image = heavy.upload(photo)
    statuses = []
    start = time.perf_counter()
    for k in range(count):
        status, _ = heavy.json("POST", "/api/v1/paintings",
                               {"image_id": image["id"], "max_size": size, "seed": k})
        statuses.append(status)
    flood_s = time.perf_counter() - start
    _, light_image = light.upload(photo)
    start = time.perf_counter()
    status, job = light.json("POST", "/api/v1/paintings",
                             {"image_id": light_image["id"], "max_size": 64})
    done = wait_done(light, job["id"])
    light_s = time.perf_counter() - start
    _, listed = heavy.json("GET", "/api/v1/paintings")
    before = sum(1 for p in listed["paintings"]
                 if p.get("started_at") and p["started_at"] < done["started_at"])
    for p in listed["paintings"]:
        wait_done(heavy, p["id"])
    return {"posts": count, "accepted_202": statuses.count(202),
            "refused_429": statuses.count(429), "flood_posts_s": round(flood_s, 3),
            "light_post_to_done_s": round(light_s, 3),
            "heavy_jobs_started_before_light": before,
            "server_peak_rss_mib": round(rss_kib(pid)[1] / 1024, 1)}


def large_photo(side):
    import numpy as np
    from PIL import Image
    from skimage import data

    image = Image.fromarray(data.astronaut()).resize((side, side), Image.BILINEAR)
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image)).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()


def uploads(base, pid, png, count=8):
    reset_peak(pid)
    health, stop = [], threading.Event()

    def probe():
        client = Client(base)
        while not stop.is_set():
            start = time.perf_counter()
            client.call("GET", "/healthz")
            health.append(time.perf_counter() - start)
            time.sleep(0.05)

    prober = threading.Thread(target=probe, daemon=True)
    prober.start()
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(count) as pool:
        statuses = list(pool.map(lambda _: Client(base).upload(png)[0], range(count)))
    total = time.perf_counter() - start
    stop.set()
    prober.join(10)
    return {"uploads": count, "bytes_each": len(png), "statuses": statuses,
            "total_s": round(total, 3), "healthz_max_s": round(max(health, default=0), 3),
            "server_peak_rss_mib": round(rss_kib(pid)[1] / 1024, 1)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--flood", type=int, default=200, help="paintings one owner POSTs")
    parser.add_argument("--flood-size", type=int, default=256, help="their max_size")
    parser.add_argument("--upload-side", type=int, default=5000,
                        help="side of the eight concurrent uploads (5000: 25 Mpx)")
    parser.add_argument("--json", type=Path, default=None, help="also write results here")
    parser.add_argument("--quick", action="store_true", help="a few seconds' smoke run")
    args = parser.parse_args(argv)
    if args.quick:
        args.flood, args.flood_size, args.upload_side = 10, 32, 400

    files = hostile_files(args.quick)
    summary = {"cpus": os.cpu_count(), "frame_cap": FRAME_CAP,
               "engine_reject": engine_rejections(files)}
    if not args.quick:
        summary["pillow_n_frames_before"] = {
            name: pillow_n_frames(files[name]) for name in ("tiff_5000_pages", "tiff_20000_pages")}
    with tempfile.TemporaryDirectory(prefix="painterly-bench-") as tmp:
        port = free_port()
        base = f"http://127.0.0.1:{port}"
        with open(Path(tmp) / "serve.log", "wb") as log:
            proc = start_server(Path(tmp) / "instance", port, log)
            try:
                summary["server_rss_at_start_mib"] = round(rss_kib(proc.pid)[0] / 1024, 1)
                summary["http_reject"] = http_rejections(base, files)
                summary["flood"] = flood(base, proc.pid, large_photo(256), args.flood,
                                         args.flood_size)
                summary["eight_uploads"] = uploads(base, proc.pid, large_photo(args.upload_side))
            finally:
                os.killpg(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
    text = json.dumps(summary, indent=2)
    print(text)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n")
    refused = all(v["verdict"] != "accepted" for v in summary["engine_reject"].values())
    return 0 if refused else 1


if __name__ == "__main__":
    sys.exit(main())
