"""Time the Litwinowicz painter: one painting per photo and preset.

For each photo (scikit-image's astronaut, coffee and chelsea by default),
resized to ``--size`` x ``--size`` (512 by default, the issue's canvas), and
each preset of the painter: the median wall time of ``--runs`` warm runs
(after one warm-up run, which also compiles or loads the numba cache) of
``paint_with("litwinowicz", ...)`` with lighting, split into its stages
(field, strokes, order, render, lighting), against the 1 s budget of issue 13.

Run: ``.venv/bin/python bench/bench_litwinowicz.py [--size 512] [--runs 5]
[--images a,b] [--presets classic,fine] [--quick]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
from skimage import data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.imageio import resize_area, to_float
from painter.painters.registry import get_painter

PAINTER = "litwinowicz"
BUDGET = 1.0   # seconds per painting at 512 x 512
STAGES = ("field", "strokes", "order", "render", "lighting")


def bench(image, preset, runs):
    spec = get_painter(PAINTER)
    spec.paint(image, seed=1, preset=preset)          # warm-up
    totals, stages = [], {k: [] for k in STAGES}
    for _ in range(runs):
        t0 = time.perf_counter()
        painting = spec.paint(image, seed=1, preset=preset)
        totals.append(time.perf_counter() - t0)
        for k in STAGES:
            stages[k].append(painting.timings.get(k, 0.0))
    return statistics.median(totals), {k: statistics.median(v) for k, v in stages.items()}, \
        len(painting.strokes)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--images", default="astronaut,coffee,chelsea")
    parser.add_argument("--presets", default=None, help="default: every preset")
    parser.add_argument("--quick", action="store_true", help="a fast smoke run")
    args = parser.parse_args(argv)
    presets = args.presets.split(",") if args.presets else list(get_painter(PAINTER).presets)
    if args.quick:
        args.size, args.runs, args.images, presets = 96, 1, "coffee", presets[:1]
    print(f"{PAINTER} painter, {args.size} x {args.size} px, {args.runs} warm runs, "
          f"{numba.get_num_threads()} numba threads")
    print(f"  {'image':10s} {'preset':10s} {'strokes':>8s} "
          + " ".join(f"{k:>8s}" for k in STAGES) + "  total ms")
    worst = 0.0
    for name in args.images.split(","):
        image = resize_area(to_float(getattr(data, name)()), (args.size, args.size))
        for preset in presets:
            total, stages, count = bench(image, preset, args.runs)
            worst = max(worst, total)
            print(f"  {name:10s} {preset:10s} {count:8d} "
                  + " ".join(f"{stages[k] * 1000:8.1f}" for k in STAGES)
                  + f"  {total * 1000:8.1f}")
    print(f"\nworst painting {worst * 1000:.0f} ms -> "
          f"{'within' if worst <= BUDGET else 'OVER'} the {BUDGET:.0f} s budget")


if __name__ == "__main__":
    main()
