"""Benchmark of a large painting's SVG / stroke JSON export (issue 18): memory and progress.

A painting of N strokes (default 1,000,000; 2 to 8 control points each, as
the layered painter's long strokes have) is stored as a real done painting
of an embedded app (its stroke set blob swapped for the synthetic one), and
its export is built two ways, each in a fresh process:

* ``whole``: the way exports were built before they were written in pieces
  (the whole text made by ``strokes_to_svg`` / ``StrokeSet.to_json``,
  encoded, hashed and written);
* ``pieces``: ``server.paintings.exports.build_export`` as it is now
  (``EXPORT_CHUNK`` strokes a piece, written to the blob folder as they come).

For each: the peak RSS above the process's footprint once the stroke set is
loaded (``VmHWM`` reset through ``/proc/self/clear_refs``), the build time,
and for ``pieces`` the 202 answers a client polling the download gets while a
worker thread builds (time to first byte of each, and the ``progress``
fraction), then the time to first byte of the streamed file.

Usage::

    python bench/bench_exports.py [--strokes 1000000] [--kind svg|strokes] [--quick]
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "server"))


def _status_kib(key):
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


def _reset_peak():
    with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
        fh.write("5")


def synthetic_strokeset(n, seed=1):
    import numpy as np

    from painter.strokes import StrokeSet

    rng = np.random.default_rng(seed)
    lengths = rng.integers(2, 9, n)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=offsets[1:])
    return StrokeSet(rng.random((offsets[-1], 2), dtype=np.float32) * 4000, offsets,
                     rng.random(n, dtype=np.float32) * 6 + 1, rng.random((n, 4), dtype=np.float32),
                     rng.integers(0, 4, n), rng.integers(0, 2**31, n), width=4096, height=3072)


def _app(folder):
    from serverkit import base_config

    from server import create_app

    return create_app(base_config(EXPORT_INLINE_STROKES=0), instance_path=folder)


def _painting(app, strokeset_path, n):
    """A done painting of ``app`` whose stored stroke set is the file's."""
    import numpy as np
    from PIL import Image
    from sqlalchemy import select

    from server.db import get_db, store_blob
    from server.models import Job, Result
    from server.paintings.worker import run_job

    client = app.test_client()
    buffer = io.BytesIO()
    Image.fromarray((np.random.default_rng(0).random((61, 83, 3)) * 255).astype(np.uint8)).save(
        buffer, format="PNG")
    image = client.post("/api/v1/images", data={"file": (io.BytesIO(buffer.getvalue()),
                                                         "p.png")}).get_json()
    painting = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                      "max_size": 64}).get_json()
    with app.app_context():
        run_job(painting["id"])
        db = get_db()
        with open(strokeset_path, "rb") as fh:
            blob = store_blob(db, fh.read(), kind="result.strokeset",
                              media_type="application/x-npz")
        db.flush()
        row = db.scalar(select(Result).where(Result.job_id == painting["id"],
                                             Result.kind == "strokeset"))
        row.blob_id = blob.id
        db.get(Job, painting["id"]).stroke_count = n
        db.commit()
    return client, painting


def child(mode, kind, strokeset_path, n):
    """Run one build in this process; print its measurements as JSON."""
    from server.db import get_db
    from server.paintings import exports
    from server.paintings.results import stored_strokeset

    folder = tempfile.mkdtemp(prefix="bench-exports-")
    app = _app(folder)
    client, painting = _painting(app, strokeset_path, n)
    url = painting["links"]["svg" if kind == "svg" else "strokes"]
    with app.app_context():
        # The stroke set loaded once (both ways load it the same way), then freed:
        # the footprint measured is the process with the libraries warm.
        stored_strokeset(get_db(), painting["id"])
    base = _status_kib("VmRSS")
    _reset_peak()
    out = {"mode": mode, "kind": kind, "strokes": n, "rss_before_mib": base / 1024}
    if mode == "whole":
        from painter.render.svg import strokes_to_svg

        with app.app_context():
            start = time.perf_counter()
            strokes, background = stored_strokeset(get_db(), painting["id"])
            text = (strokes_to_svg(strokes, background=background) if kind == "svg"
                    else strokes.to_json())
            data = text.encode("utf-8")
            del text
            digest = hashlib.sha256(data).hexdigest()
            with open(os.path.join(folder, "whole.out"), "wb") as fh:
                fh.write(data)
            out.update(seconds=time.perf_counter() - start, bytes=len(data), sha256=digest)
    else:
        exports._publish = lambda *args: None
        polls = []
        t0 = time.perf_counter()
        response = client.get(url)
        polls.append((0.0, response.status_code, response.get_json().get("progress"),
                      time.perf_counter() - t0))

        def build():
            with app.app_context():
                exports.build_export(painting["id"], "svg" if kind == "svg" else "strokes")

        thread = threading.Thread(target=build)
        start = time.perf_counter()
        thread.start()
        while thread.is_alive():
            time.sleep(0.25)
            asked = time.perf_counter()
            response = client.get(url)
            if response.status_code != 202:
                response.close()
                break
            polls.append((asked - start, 202, response.get_json()["progress"],
                          time.perf_counter() - asked))
        thread.join()
        seconds = time.perf_counter() - start
        peak = _status_kib("VmHWM")
        asked = time.perf_counter()
        response = client.get(url)
        first = next(iter(response.response))
        ttfb = time.perf_counter() - asked
        digest = hashlib.sha256(first)
        size = len(first)
        for part in response.response:
            digest.update(part)
            size += len(part)
        response.close()
        out.update(seconds=seconds, bytes=size, sha256=digest.hexdigest(), polls=polls,
                   file_ttfb_ms=ttfb * 1000, first_202_ms=polls[0][3] * 1000,
                   peak_during_mib=peak / 1024)
    out["peak_mib"] = _status_kib("VmHWM") / 1024
    out["peak_above_mib"] = out["peak_mib"] - base / 1024
    print(json.dumps(out))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=1_000_000)
    parser.add_argument("--kind", choices=("svg", "strokes"), default="svg")
    parser.add_argument("--quick", action="store_true", help="50,000 strokes")
    parser.add_argument("--child", nargs=2, metavar=("MODE", "NPZ"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    n = 50_000 if args.quick else args.strokes
    if args.child:
        child(args.child[0], args.kind, args.child[1], n)
        return 0
    from server.paintings.results import _strokeset_bytes

    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} "
          f"(cores: {os.cpu_count()}); {n:,} strokes, {args.kind}")
    with tempfile.TemporaryDirectory() as folder:
        npz = os.path.join(folder, "strokes.npz")
        with open(npz, "wb") as fh:
            fh.write(_strokeset_bytes(synthetic_strokeset(n)))
        print(f"stroke set: {os.path.getsize(npz) / 2**20:.1f} MiB")
        results = {}
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
        for mode in ("whole", "pieces"):
            done = subprocess.run([sys.executable, __file__, "--strokes", str(n), "--kind",
                                   args.kind, "--child", mode, npz], capture_output=True,
                                  text=True, env=env, cwd=ROOT, check=False)
            if done.returncode:
                print(done.stderr[-3000:])
                return 1
            results[mode] = json.loads(done.stdout.strip().splitlines()[-1])
    whole, pieces = results["whole"], results["pieces"]
    print(f"{'':8} {'seconds':>8} {'MB out':>8} {'RSS before':>11} {'peak':>8} "
          f"{'peak - before':>14}")
    for mode, r in results.items():
        print(f"{mode:8} {r['seconds']:8.1f} {r['bytes'] / 1e6:8.1f} "
              f"{r['rss_before_mib']:9.0f} Mi {r['peak_mib']:6.0f} Mi "
              f"{r['peak_above_mib']:12.0f} Mi")
    print(f"same bytes: {whole['sha256'] == pieces['sha256']}; peak above the footprint: "
          f"{whole['peak_above_mib'] / max(pieces['peak_above_mib'], 1):.1f}x less in pieces")
    print(f"first 202: {pieces['first_202_ms']:.1f} ms; the file's first byte after the build: "
          f"{pieces['file_ttfb_ms']:.1f} ms")
    print("progress polled while building (s since start, fraction, 202 answered in ms):")
    shown = None
    for at, _, progress, latency in pieces["polls"]:
        if progress != shown:           # one line per change of the fraction
            print(f"  {at:6.2f} s  {progress:6.3f}  {latency * 1000:6.1f} ms")
            shown = progress
    latencies = sorted(p[3] for p in pieces["polls"])
    print(f"{len(latencies)} polls answered 202 in {latencies[len(latencies) // 2] * 1000:.0f} "
          f"ms median, {latencies[-1] * 1000:.0f} ms at most")
    return 0


if __name__ == "__main__":
    sys.exit(main())
