"""Time the stippling painter: 20,000 dots on a 512 x 512 photo.

For each photo (scikit-image's camera and astronaut by default) resized to
``--size`` x ``--size``: the ``stippling`` painter with Secord's weighted
Voronoi stippling (``--method``), ``--dots`` dots and its default iterations,
after one warm-up run (which also compiles or loads the numba cache).  Prints
the median wall and CPU time of ``--runs`` runs with the split into density,
relaxation and rendering, the SVG encoding time, and the verdict against the
5 s budget of issue 13.

Run: ``.venv/bin/python bench/bench_stippling.py [--size 512] [--dots 20000] [--runs 3]
[--method secord]``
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

from painter.painters.registry import paint_with

BUDGET = 5.0   # seconds for 20,000 dots at 512 x 512


def bench_image(name, size, dots, runs, method):
    image = getattr(data, name)()
    if image.ndim == 2:
        image = image[..., None].repeat(3, axis=2)
    image = transform.resize(image, (size, size), anti_aliasing=True).astype("float32")
    params = {"dots": dots, "method": method}
    paint_with("stippling", image, params, seed=1)            # warm-up
    walls, cpus, parts = [], [], {"density": [], "relaxation": [], "render": []}
    for _ in range(runs):
        c0, t0 = time.process_time(), time.perf_counter()
        painting = paint_with("stippling", image, params, seed=1)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        for k in parts:
            parts[k].append(painting.timings[k])
    t0 = time.perf_counter()
    svg = painting.to_svg()
    svg_time = time.perf_counter() - t0
    wall = statistics.median(walls)
    print(f"{name} {size}x{size}: {painting.stroke_count} dots, median {wall:.2f} s "
          f"(CPU {statistics.median(cpus):.2f} s; density "
          f"{statistics.median(parts['density']) * 1000:.0f} ms, relaxation "
          f"{statistics.median(parts['relaxation']):.2f} s, render "
          f"{statistics.median(parts['render']) * 1000:.0f} ms); SVG {len(svg) / 1e6:.1f} MB "
          f"in {svg_time * 1000:.0f} ms -> {'within' if wall <= BUDGET else 'OVER'} the "
          f"{BUDGET:.0f} s budget")
    return wall


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--dots", type=int, default=20000)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--method", default="secord", choices=("secord", "lloyd"))
    parser.add_argument("--images", default="camera,astronaut")
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.dots, args.runs, args.images = 128, 1500, 1, "camera"
    print(f"stippling ({args.method}), {args.size} px, {args.dots} dots, {args.runs} runs, "
          f"{numba.get_num_threads()} numba threads")
    worst = max(bench_image(n, args.size, args.dots, args.runs, args.method)
                for n in args.images.split(","))
    print(f"worst {worst:.2f} s")


if __name__ == "__main__":
    main()
