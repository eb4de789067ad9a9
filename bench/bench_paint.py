"""Benchmark of the painting engine (``make bench``).

Paints astronaut at 512², 1024² and 2048² with the Impressionist preset and
prints, per size, the median engine time over warm runs (after one warm-up
run that also compiles the numba kernels), the stroke count, the median time
per stage and the cost per megapixel; then times whole ``painterly paint``
processes at 1024².
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np
from skimage import data

import painter


def _photo(size):
    img = painter.to_float(data.astronaut())
    return cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA if size <= 512
                      else cv2.INTER_CUBIC).clip(0, 1).astype(np.float32)


def bench_engine(sizes, runs, preset):
    style = painter.get_preset(preset).style
    print(f"engine: preset {preset!r}, median of {runs} warm runs")
    print(f"{'size':>6} {'median s':>9} {'s/Mpx':>7} {'strokes':>8}  stages (median s)")
    for size in sizes:
        image = _photo(size)
        painter.paint(image, style, seed=0)
        results = [painter.paint(image, style, seed=0) for _ in range(runs)]
        total = statistics.median(r.timings["total"] for r in results)
        stages = {k: statistics.median(r.timings[k] for r in results)
                  for k in results[0].timings if k != "total"}
        stage_text = " ".join(f"{k}={v:.3f}" for k, v in stages.items())
        print(f"{size:>5}² {total:9.3f} {total / (size * size / 1e6):7.3f} "
              f"{len(results[0].strokes):8d}  {stage_text}")


def bench_process(size, runs, preset):
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "in.png")
        with open(src, "wb") as fh:
            fh.write(painter.encode_png(_photo(size)))
        cmd = [sys.executable, "-m", "painter.cli", "paint", src, "-o",
               os.path.join(tmp, "out.png"), "--preset", preset, "--quiet"]
        subprocess.run(cmd, check=True)
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True)
            times.append(time.perf_counter() - t0)
    print(f"process: `painterly paint` at {size}², median of {runs}: "
          f"{statistics.median(times):.2f} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--preset", default="impressionist")
    ap.add_argument("--quick", action="store_true",
                    help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = ap.parse_args()
    if args.quick:
        args.sizes, args.runs = [64], 1
    bench_engine(args.sizes, args.runs, args.preset)
    bench_process(64 if args.quick else 1024, 1 if args.quick else 3, args.preset)


if __name__ == "__main__":
    main()
