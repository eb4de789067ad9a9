"""Painterly's speed against Hertzmann's 1998 Java painter, side by side in one run.

On the machine at hand, the same photo (skimage's astronaut, resized) and the
Impressionist style, alternating the two programs:

1. the engine in-process, warm (``painter.paint``, median of ``--runs``)
   against the Java painter's in-process time (``painting_s`` on its stderr)
   at 1024 x 1024 and 2048 x 2048; target ratio <= 1/10;
2. the whole ``painterly paint`` process (interpreter start, imports, kernel
   loading, PNG write) against the whole Java process (JVM start included)
   at 1024 x 1024; target ratio <= 1/3;
3. cost against pixels from 256 to 4096 px: engine seconds per megapixel at
   each size (flat when the cost is linear in pixels);
4. the peak resident memory of a 4096 x 4096 painting in a fresh process
   (target <= 2 GB).

Java and Xvfb are benchmark dependencies, never CI ones
(``../shared/anchors/painterJava/run``; Debian: ``apt-get install -y
default-jdk-headless xvfb``): without them the script says so and prints
Painterly's absolute numbers alone.  The load average is printed before and
after; on a shared machine only the ratios mean something.

    python bench/bench_java.py [--runs 3] [--sizes 256,512,1024,2048,4096] [--quick]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REFERENCE = REPO.parent / "shared" / "anchors" / "painterJava" / "run"

#: Run in a fresh process: paint one size, print seconds and the peak RSS.
_PEAK = """
import resource, sys, time
import painter
from bench_java import photo
image = photo(int(sys.argv[1]))
t0 = time.perf_counter()
result = painter.paint(image, painter.get_preset("impressionist").style, seed=1)
seconds = time.perf_counter() - t0
png = result.to_png()
print(seconds, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, len(result.strokes))
"""


def photo(size):
    """skimage's astronaut resized to ``size`` x ``size``, (H, W, 3) float32 in [0, 1]."""
    import cv2
    from skimage import data

    src = data.astronaut()
    interp = cv2.INTER_AREA if size < src.shape[0] else cv2.INTER_CUBIC
    image = cv2.resize(src, (size, size), interpolation=interp).astype(np.float32)
    image *= np.float32(1 / 255)               # in place: no second (H, W, 3) float array
    return image


def java_missing():
    missing = [tool for tool in ("java", "javac", "xvfb-run") if shutil.which(tool) is None]
    if missing:
        return f"missing {', '.join(missing)}"
    if not REFERENCE.exists():
        return f"missing {REFERENCE}"
    return None


def run_java(src, dst):
    """(in-process painting seconds, whole process seconds) of the Java painter."""
    t0 = time.perf_counter()
    proc = subprocess.run([str(REFERENCE), str(src), str(dst), "imp"], capture_output=True,
                          text=True, timeout=1800, check=True)
    wall = time.perf_counter() - t0
    return float(re.search(r"painting_s ([\d.]+)", proc.stderr).group(1)), wall


def run_process(src, dst):
    """Wall seconds of a whole ``painterly paint`` process."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "server.commands", "paint", str(src), "-o", str(dst),
                    "--quiet"], env=env, check=True, timeout=1800)
    return time.perf_counter() - t0


def engine_seconds(image, runs):
    import painter

    style = painter.get_preset("impressionist").style
    times = []
    for k in range(runs):
        t0 = time.perf_counter()
        painter.paint(image, style, seed=1 + k)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def peak(size):
    """(seconds, peak RSS in MiB, strokes) of one ``size``-px painting in a fresh process."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), str(HERE)])}
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    out = subprocess.run([sys.executable, "-c", _PEAK, str(size)], env=env, check=True,
                         capture_output=True, text=True, timeout=3600).stdout.split()
    return float(out[0]), int(out[1]) / 1024, int(out[2])


def _load():
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def _ratio(ours, theirs):
    return "-" if theirs is None else f"{ours / theirs:.3f} (1/{theirs / ours:.1f})"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="repetitions per measurement (median)")
    ap.add_argument("--sizes", default="256,512,1024,2048,4096",
                    help="sizes of the cost-against-pixels table")
    ap.add_argument("--peak-size", type=int, default=4096, help="size of the memory run")
    ap.add_argument("--no-java", action="store_true", help="skip the Java reference")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: one repetition, sizes 256 and 512, no Java")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    compare = (256, 512) if args.quick else (1024, 2048)
    if args.quick:
        args.runs, sizes, args.no_java, args.peak_size = 1, [256, 512], True, 512
    reason = "skipped (--no-java)" if args.no_java else java_missing()
    print(f"load average before: {_load()}, {os.cpu_count()} cores")
    if reason:
        print(f"Java reference not run: {reason}; Painterly's absolute numbers only")

    from PIL import Image

    with tempfile.TemporaryDirectory(prefix="painterly-java-") as tmp:
        tmp = Path(tmp)
        pngs = {}
        for size in compare:
            pngs[size] = tmp / f"astronaut-{size}.png"
            Image.fromarray((photo(size) * 255 + 0.5).astype(np.uint8)).save(pngs[size])
        engine_seconds(photo(compare[0]), 1)                 # compiles or loads the kernels

        # 1 and 2, alternating the two programs run by run.
        rows = {}
        for size in compare:
            ours, java_in, java_wall, proc = [], [], [], []
            image = photo(size)
            for _ in range(args.runs):
                ours.append(engine_seconds(image, 1))
                if not reason:
                    a, b = run_java(pngs[size], tmp / "java.png")
                    java_in.append(a)
                    java_wall.append(b)
                if size == compare[0]:
                    proc.append(run_process(pngs[size], tmp / "ours.png"))
            med = statistics.median
            rows[size] = {"engine": med(ours), "java_in": med(java_in) if java_in else None,
                          "java_wall": med(java_wall) if java_wall else None,
                          "process": med(proc) if proc else None}
        print(f"\nImpressionist, astronaut, median of {args.runs} (Painterly with its lighting "
              "pass, which the Java painter does not have)")
        print(f"{'':<34} {'Painterly s':>11} {'Java s':>8}  ratio")
        for size, r in rows.items():
            java = "-" if r["java_in"] is None else f"{r['java_in']:.2f}"
            print(f"{f'engine in-process {size}^2':<34} {r['engine']:11.2f} {java:>8}  "
                  f"{_ratio(r['engine'], r['java_in'])}")
        r = rows[compare[0]]
        java = "-" if r["java_wall"] is None else f"{r['java_wall']:.2f}"
        print(f"{f'whole process {compare[0]}^2':<34} {r['process']:11.2f} {java:>8}  "
              f"{_ratio(r['process'], r['java_wall'])}")

        # 3: cost against pixels.
        print("\ncost against pixels (engine, warm, median)")
        print(f"{'size':>6} {'Mpx':>6} {'seconds':>8} {'s/Mpx':>7} {'vs smallest':>11}")
        base = None
        for size in sizes:
            seconds = engine_seconds(photo(size), 1 if size >= 4096 else args.runs)
            mpx = size * size / 1e6
            base = base or seconds / mpx
            print(f"{size:>6} {mpx:6.2f} {seconds:8.2f} {seconds / mpx:7.2f} "
                  f"{seconds / mpx / base:11.2f}")

    # 4: memory.
    seconds, mib, strokes = peak(args.peak_size)
    print(f"\npeak RSS of a fresh process painting {args.peak_size}^2: {mib:.0f} MiB "
          f"({strokes} strokes, {seconds:.1f} s; target <= 2048 MiB)")
    print(f"load average after: {_load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
