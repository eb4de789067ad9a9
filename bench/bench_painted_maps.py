"""Time rasterising a painted weight map (painter.regions.paint_weight_map).

The worst case the API lets through on a large photo: ``--strokes`` brush
strokes of ``--points`` points each, radius ``--radius`` photo pixels,
painted on a ``--photo`` px photo and rasterised at a working size of
``--size`` px (the painting's ``max_size``), after one warm-up call (which
also compiles or loads the numba cache).  Prints the median wall time of
``--runs`` runs and the time per million covered pixel visits.

Run: ``.venv/bin/python bench/bench_painted_maps.py [--size 1024] [--strokes 200]
[--points 100] [--radius 40] [--runs 3]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.regions import paint_weight_map


def strokes(rng, count, points, radius, shape):
    h, w = shape
    out = []
    for _ in range(count):
        start = rng.uniform((0, 0), (w - 1, h - 1))
        walk = np.cumsum(rng.normal(0, radius / 2, (points, 2)), axis=0) + start
        walk = np.clip(walk, 0, (w - 1, h - 1))
        out.append({"points": walk.round(1).tolist(), "radius": radius,
                    "value": float(rng.uniform())})
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photo", type=int, default=4000)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--strokes", type=int, default=200)
    parser.add_argument("--points", type=int, default=100)
    parser.add_argument("--radius", type=float, default=40.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="a fast smoke run")
    args = parser.parse_args(argv)
    if args.quick:
        args.photo, args.size, args.strokes, args.points, args.runs = 800, 256, 20, 30, 1
    source = (args.photo * 3 // 4, args.photo)
    shape = (args.size * 3 // 4, args.size)
    painted = strokes(np.random.default_rng(0), args.strokes, args.points, args.radius, source)
    paint_weight_map(shape, painted[:1], source_shape=source)          # warm-up
    walls = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        result = paint_weight_map(shape, painted, base=1.0, source_shape=source)
        walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    r = args.radius * args.size / args.photo
    visits = args.strokes * (args.points - 1) * (2 * r + 2) ** 2
    print(f"{args.strokes} strokes x {args.points} points, radius {args.radius:g} px on a "
          f"{source[1]}x{source[0]} photo, rasterised at {shape[1]}x{shape[0]}: median "
          f"{wall * 1000:.1f} ms ({wall / visits * 1e9:.0f} ns per pixel visit, "
          f"about {visits / 1e6:.1f} M visits); mean value {result.mean():.3f}")


if __name__ == "__main__":
    main()
