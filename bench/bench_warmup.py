"""The first painting after a fresh ``painterly serve`` against the later ones.

Copies the source tree to a temporary folder without numba's cache (as a fresh
install or ``make serve`` on a new checkout), starts ``painterly serve`` from
it, and measures:

* how long the warm-up takes (``GET /healthz`` ``engine`` from ``warming`` to
  ``ready``), compiling every kernel;
* a painting asked for right after start (during the warm-up);
* the first painting after the warm-up and the later ones, POST to done;
  the ratio first / later (issue 16's target: at most 2).

Then it restarts the server on the now cached copy and measures the same
without compiling (loading the cache only).  Prints the load average.

    python bench/bench_warmup.py [--size 512] [--runs 3] [--warm-only] [--painters a,b]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_api import ENTRY, REPO, Client, free_port, photo_png

DEADLINE_S = 1800


def copy_tree(dst, *, keep_cache=False):
    """The importable source (painter, server, templates, static), without numba's cache.

    With ``keep_cache`` the cache files are copied too (with their sources'
    modification times, so numba still finds them valid).
    """
    skip = ("*.pyc",) if keep_cache else ("*.nbi", "*.nbc", "*.pyc")
    for name in ("painter", "server", "templates", "static"):
        shutil.copytree(REPO / name, dst / name, ignore=shutil.ignore_patterns(*skip))
    return dst


def start(tree, instance, port, log, painters=None):
    env = {k: v for k, v in os.environ.items() if not k.startswith("PAINTERLY_")}
    env["PYTHONPATH"] = str(tree)
    if painters is not None:
        env["PAINTERLY_WARMUP_PAINTERS"] = json.dumps(painters)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    proc = subprocess.Popen([sys.executable, "-c", ENTRY, "serve", "--port", str(port),
                             "--instance", str(instance), "--loglevel", "INFO"],
                            cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    client = Client(f"http://127.0.0.1:{port}")
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"painterly serve exited with {proc.returncode}")
        try:
            if client.call("GET", "/healthz")[0] == 200:
                return proc, client
        except OSError:
            pass
        time.sleep(0.1)
    raise RuntimeError("painterly serve did not come up")


def stop(proc):
    try:
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(30)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def engine(client):
    return client.json("GET", "/healthz")[1]


def session(tree, instance, size, runs, label, *, during=True, painters=None):
    port = free_port()
    with open(instance.parent / f"{label}.log", "ab") as log:
        t0 = time.perf_counter()
        proc, client = start(tree, instance, port, log, painters)
        try:
            up = time.perf_counter() - t0
            status, image = client.upload(photo_png(size))
            assert status == 201, image
            payload = {"image_id": image["id"], "preset": "impressionist", "max_size": size}
            during_s = None
            if during and engine(client)["engine"] == "warming":
                during_s, _ = client.paint_and_wait({**payload, "seed": 1})
            deadline = time.monotonic() + DEADLINE_S
            while (health := engine(client))["engine"] == "warming":
                if time.monotonic() > deadline:
                    raise RuntimeError("warm-up did not end")
                time.sleep(0.2)
            ready = time.perf_counter() - t0
            walls = [client.paint_and_wait({**payload, "seed": 10 + k})[0] for k in range(runs + 1)]
        finally:
            stop(proc)
    later = statistics.median(walls[1:])
    return {"label": label, "up_s": up, "ready_s": ready, "engine": health["engine"],
            "warmup": health.get("warmup"), "during_s": during_s, "first_s": walls[0],
            "later_s": later, "ratio": walls[0] / later}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=512, help="longest side painted (default 512)")
    ap.add_argument("--runs", type=int, default=3, help="later paintings (median)")
    ap.add_argument("--warm-only", action="store_true",
                    help="skip the fresh (compiling) start: copy this tree's numba cache")
    ap.add_argument("--painters", default=None,
                    help="comma-separated painters to warm up (default: all)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: --size 256 --runs 1 --warm-only --painters layered")
    args = ap.parse_args(argv)
    if args.quick:
        args.size, args.runs, args.warm_only, args.painters = 256, 1, True, "layered"
    painters = None if args.painters is None else [p for p in args.painters.split(",") if p]
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}, "
          f"{os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="painterly-warmup-") as tmp:
        tmp = Path(tmp)
        tree = copy_tree(tmp / "tree", keep_cache=args.warm_only)
        rows = []
        if not args.warm_only:
            rows.append(session(tree, tmp / "instance", args.size, args.runs, "fresh cache",
                                painters=painters))
        rows.append(session(tree, tmp / "instance", args.size, args.runs, "cached",
                            painters=painters))
    print(f"\nimpressionist at {args.size} px, POST to done, later = median of {args.runs}")
    print(f"{'start':<12} {'up s':>6} {'ready s':>8} {'during s':>9} {'first s':>8} "
          f"{'later s':>8} {'first/later':>11}")
    for r in rows:
        during = "-" if r["during_s"] is None else f"{r['during_s']:.2f}"
        print(f"{r['label']:<12} {r['up_s']:6.1f} {r['ready_s']:8.1f} {during:>9} "
              f"{r['first_s']:8.2f} {r['later_s']:8.2f} {r['ratio']:11.2f}")
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
