"""Time the single-layer stroke painters: one painting per painter, photo and preset.

Warm ``paint_with(name, ...)`` with lighting for ``litwinowicz`` and
``streamlines`` (or ``--painters``), split into each painting's own stages
(its ``timings``), median of ``--runs``, against the 1 s budget of issue 13 at
512 px.  Photos: skimage's astronaut, coffee and chelsea and the public-domain
``tests/data/grace_hopper.jpg``, each at its own aspect ratio (longest side
``--size``), so non-square canvases are timed too.

Run: ``.venv/bin/python bench/bench_stroke_painters.py [--size 512] [--runs 5]
[--painters litwinowicz,streamlines] [--images a,b] [--quick]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
from skimage import data

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from painter.imageio import load_image, resize_to_max, to_float
from painter.painters.registry import get_painter

BUDGET = 1.0   # seconds per painting at 512 px
PAINTERS = ("litwinowicz", "streamlines")
IMAGES = ("astronaut", "coffee", "chelsea", "grace_hopper")


def photo(name, size):
    if name == "grace_hopper":
        image = load_image(str(ROOT / "tests" / "data" / "grace_hopper.jpg"))
    else:
        image = to_float(getattr(data, name)())
    return resize_to_max(image, size)


def bench(spec, image, preset, runs):
    spec.paint(image, seed=1, preset=preset)          # warm-up
    totals, stages = [], {}
    for _ in range(runs):
        t0 = time.perf_counter()
        painting = spec.paint(image, seed=1, preset=preset)
        totals.append(time.perf_counter() - t0)
        for key, seconds in painting.timings.items():
            if key != "total":
                stages.setdefault(key, []).append(seconds)
    return (statistics.median(totals), {k: statistics.median(v) for k, v in stages.items()},
            painting.stroke_count)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--painters", default=",".join(PAINTERS))
    parser.add_argument("--images", default=",".join(IMAGES))
    parser.add_argument("--presets", default=None, help="default: every preset of each painter")
    parser.add_argument("--quick", action="store_true", help="a fast smoke run")
    args = parser.parse_args(argv)
    images = args.images.split(",")
    if args.quick:
        args.size, args.runs, images = 96, 1, ["coffee"]
    print(f"stroke painters, longest side {args.size} px, {args.runs} warm runs, "
          f"{numba.get_num_threads()} numba threads")
    worst = 0.0
    for painter in args.painters.split(","):
        spec = get_painter(painter)
        presets = args.presets.split(",") if args.presets else list(spec.presets)
        if args.quick:
            presets = presets[:1]
        print(f"\n{painter}: image, preset, size, strokes, then each stage and the total in ms")
        for name in images:
            image = photo(name, args.size)
            h, w = image.shape[:2]
            for preset in presets:
                total, stages, count = bench(spec, image, preset, args.runs)
                worst = max(worst, total)
                print(f"  {name:12s} {preset:12s} {w:4d}x{h:<4d} {count:7d}  "
                      + "  ".join(f"{k} {v * 1000:.1f}" for k, v in stages.items())
                      + f"  total {total * 1000:.1f}")
    print(f"\nworst painting {worst * 1000:.0f} ms -> "
          f"{'within' if worst <= BUDGET else 'OVER'} the {BUDGET:.0f} s budget")


if __name__ == "__main__":
    main()
