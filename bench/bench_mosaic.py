"""Time the mosaic painter on 512 x 512 photos.

For each photo (scikit-image's astronaut, coffee and chelsea by default)
resized to ``--size`` x ``--size``, each preset of the ``mosaic`` painter
(``--presets``), after one warm-up run (which also compiles or loads the
numba cache): the median wall and CPU time of ``--runs`` runs, split into
tiling (features, orientation field, relaxation, tile outlines) and
rendering (tile colours and the raster), the number of tiles and the SVG
encoding time, against the 1 s budget of issue 13.

Run: ``.venv/bin/python bench/bench_mosaic.py [--size 512] [--runs 3]
[--images astronaut,coffee] [--presets opus-vermiculatum,fine-tesserae]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
from skimage import data, transform

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.painters.registry import get_painter, paint_with

BUDGET = 1.0   # seconds for a 512 x 512 mosaic


def bench(name, size, preset, runs):
    image = transform.resize(getattr(data, name)(), (size, size),
                             anti_aliasing=True).astype("float32")
    paint_with("mosaic", image, preset=preset, seed=1)          # warm-up
    walls, cpus, tiling, render = [], [], [], []
    for _ in range(runs):
        c0, t0 = time.process_time(), time.perf_counter()
        painting = paint_with("mosaic", image, preset=preset, seed=1)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        tiling.append(painting.timings["tiling"])
        render.append(painting.timings["render"])
    t0 = time.perf_counter()
    svg = painting.to_svg()
    svg_time = time.perf_counter() - t0
    wall = statistics.median(walls)
    print(f"  {name:10s} {preset:18s} {painting.stroke_count:6d} tiles  median {wall:.2f} s "
          f"(CPU {statistics.median(cpus):.2f} s; tiling {statistics.median(tiling):.2f} s, "
          f"render {statistics.median(render):.2f} s)  SVG {len(svg) / 1e3:.0f} kB in "
          f"{svg_time * 1000:.0f} ms  {'within' if wall <= BUDGET else 'OVER'} {BUDGET:.0f} s")
    return wall


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--images", default="astronaut,coffee,chelsea")
    parser.add_argument("--presets", default=",".join(get_painter("mosaic").presets))
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.runs, args.images = 128, 1, "astronaut"
        args.presets = "opus-vermiculatum"
    print(f"mosaic, {args.size} x {args.size} px, {args.runs} runs, "
          f"{numba.get_num_threads()} numba threads")
    worst = max(bench(name, args.size, preset, args.runs)
                for name in args.images.split(",") for preset in args.presets.split(","))
    print(f"worst {worst:.2f} s")


if __name__ == "__main__":
    main()
