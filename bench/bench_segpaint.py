"""Time the segmentation-based painter: one generation of 9 candidates.

For each photo (scikit-image's astronaut, coffee and chelsea by default),
shrunk to ``--size`` px on its longest side: :func:`painter.painters.segmentation.painter.prepare`
(mean-shift segmentation and region analysis, done once per image and not
part of the per-generation budget), then :func:`paint_candidates` for 9
random genomes (fixed seed), with lighting.  Prints the median wall time of
``--runs`` warm runs (after one warm-up run, which also compiles or loads the
numba cache), per candidate split into planning, rendering and lighting, and
the total for the generation against the 1 s budget of issue 6.

Run: ``.venv/bin/python bench/bench_segpaint.py [--size 384] [--runs 7] [--images a,b]
[--granularity 0.5]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np
from skimage import data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.imageio import to_float
from painter.painters.segmentation import SegmentationParams, paint_candidates, prepare

BUDGET = 1.0   # seconds for the 9 candidates of one generation


def _ms(values):
    return f"{statistics.median(values) * 1000:7.1f}"


def bench_image(name, size, runs, genomes, granularity):
    image = to_float(getattr(data, name)())
    prepare(image, max_size=size, granularity=granularity)   # warm-up (numba, OpenCV)
    prep_times, seg_times = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        prepared = prepare(image, max_size=size, granularity=granularity)
        prep_times.append(time.perf_counter() - t0)
        seg_times.append(prepared.timings["segmentation"])
    params = [SegmentationParams.from_genome(g) for g in genomes]
    paint_candidates(prepared, params, seed=7)  # warm-up
    totals, cpu = [], []
    per = {k: [[] for _ in params] for k in ("strokes", "render", "lighting", "total")}
    for _ in range(runs):
        c0 = time.process_time()
        t0 = time.perf_counter()
        paintings = paint_candidates(prepared, params, seed=7)
        totals.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        for i, p in enumerate(paintings):
            for k in per:
                per[k][i].append(p.timings[k])
    h, w = prepared.shape
    print(f"\n{name} {w}x{h}: {prepared.regions.count} regions; prepare median "
          f"{_ms(prep_times).strip()} ms (mean shift {_ms(seg_times).strip()} ms)")
    print("  cand  strokes   plan ms  render ms  light ms  total ms")
    for i, p in enumerate(paintings):
        print(f"  {i:4d}  {len(p.strokes):7d}  {_ms(per['strokes'][i])}  "
              f"{_ms(per['render'][i])}   {_ms(per['lighting'][i])}  {_ms(per['total'][i])}")
    total = statistics.median(totals)
    print(f"  9 candidates: median {total * 1000:.0f} ms (min {min(totals) * 1000:.0f} ms, CPU "
          f"{statistics.median(cpu) * 1000:.0f} ms) -> "
          f"{'within' if total <= BUDGET else 'OVER'} the {BUDGET:.0f} s budget")
    return statistics.median(prep_times), total


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=384)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--images", default="astronaut,coffee,chelsea")
    parser.add_argument("--granularity", type=float, default=0.5)
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.runs, args.images = 64, 1, "coffee"
    genomes = np.random.default_rng(2024).random((9, 8))
    print(f"segmentation painter, {args.size} px, granularity {args.granularity}, "
          f"{args.runs} warm runs, "
          f"{numba.get_num_threads()} numba threads")
    results = [bench_image(n, args.size, args.runs, genomes, args.granularity) for n in args.images.split(",")]
    print(f"\nworst prepare {max(r[0] for r in results) * 1000:.0f} ms, worst generation "
          f"{max(r[1] for r in results) * 1000:.0f} ms")


if __name__ == "__main__":
    main()
