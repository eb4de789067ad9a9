"""Time the oil-style painter (seed 004): a 600 x 400 photo against 1 s, and per megapixel.

For each photo (scikit-image's astronaut, coffee and chelsea by default),
resized to 600 x 400 (the paper's size: its MATLAB code took 109 s), then
to several sizes from 0.25 to 4 times as many pixels: the median wall time
of ``--runs`` warm runs of :func:`painter.painters.oil.paint_oil` with the
paper's defaults (``k = 10``; after one warm-up run, which compiles or
loads the numba cache), split into maps (edges, complexity, points,
orientation), strokes and render (stamping, mixing, hole filling), the
stroke count and the time per megapixel, which stays about flat when the
cost is linear in pixels.

Run: ``.venv/bin/python bench/bench_oil.py [--runs 5] [--images a,b] [--k 10]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np
from skimage import data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.imageio import to_float
from painter.painters.oil import OilParams, paint_oil

BUDGET = 1.0                      # seconds for 600 x 400
PAPER_SIZE = (400, 600)           # (H, W)
SCALES = (0.5, 0.71, 1.0, 1.41, 2.0)   # of the side: 0.25x .. 4x the pixels


def _photo(name, shape):
    image = to_float(getattr(data, name)())
    h, w = shape
    return np.ascontiguousarray(cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA))


def bench(image, params, runs):
    paint_oil(image, params, seed=1)      # warm-up
    totals, cpu, stages, strokes = [], [], {"maps": [], "strokes": [], "render": []}, 0
    for r in range(runs):
        c0 = time.process_time()
        t0 = time.perf_counter()
        painting = paint_oil(image, params, seed=1 + r)
        totals.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        for k in stages:
            stages[k].append(painting.timings[k])
        strokes = len(painting.strokes)
    return (statistics.median(totals), statistics.median(cpu),
            {k: statistics.median(v) for k, v in stages.items()}, strokes)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--images", default="astronaut,coffee,chelsea")
    parser.add_argument("--k", type=float, default=10.0)
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args()
    scales = SCALES
    if args.quick:
        args.runs, args.images, scales = 1, "astronaut", (0.25, 0.5)
    params = OilParams(k=args.k)
    print(f"oil painter, k = {params.k:g}, median of {args.runs} warm runs")
    print(f"{'image':10s} {'W x H':>11s} {'Mpx':>6s} {'strokes':>8s} {'maps':>7s} "
          f"{'strokes':>7s} {'render':>7s} {'total':>7s} {'s/Mpx':>7s} {'cpu':>7s} {'cpu/Mpx':>7s}")
    worst = 0.0
    for name in args.images.split(","):
        for scale in scales:
            shape = (max(8, round(PAPER_SIZE[0] * scale)), max(8, round(PAPER_SIZE[1] * scale)))
            image = _photo(name, shape)
            total, cpu, stages, n = bench(image, params, args.runs)
            mpx = shape[0] * shape[1] / 1e6
            print(f"{name:10s} {shape[1]:5d} x {shape[0]:<4d} {mpx:6.3f} {n:8d} "
                  f"{stages['maps'] * 1e3:6.0f}m {stages['strokes'] * 1e3:6.0f}m "
                  f"{stages['render'] * 1e3:6.0f}m {total:6.3f}s {total / mpx:7.3f} "
                  f"{cpu:6.3f}s {cpu / mpx:7.3f}")
            if scale == 1.0:
                worst = max(worst, total)
    if worst:
        verdict = "within" if worst <= BUDGET else "OVER"
        print(f"600 x 400: slowest {worst:.3f} s, {verdict} the {BUDGET:.0f} s budget "
              f"(the paper's MATLAB code: 109 s)")


if __name__ == "__main__":
    main()
