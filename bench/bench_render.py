"""Time :func:`painter.render.raster.render_strokes` on a synthetic 1024x1024 painting.

About 40k strokes in three layers (radius 8, 4 and 2 px; 1-16 control points
spaced one radius apart, gently curving), drawn with bristle texture and both
heights on.  Prints the median wall time of 5 runs after a warm-up run (which
also compiles or loads the numba cache), the CPU time they used (a steadier
figure on a busy machine) and the time of the lighting pass.

Run: ``.venv/bin/python bench/bench_render.py [--strokes N] [--size S]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.render import apply_lighting, render_strokes
from painter.strokes import StrokeSet


def synthetic_strokes(n, size, rng):
    """``n`` random curved strokes on a ``size`` x ``size`` canvas, layer by layer."""
    radii = np.repeat(np.array([8.0, 4.0, 2.0], np.float32),
                      [n // 4, (3 * n) // 8, n - n // 4 - (3 * n) // 8])
    lengths = rng.integers(1, 17, size=n)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=offsets[1:])
    stroke = np.repeat(np.arange(n), lengths)
    step = np.arange(offsets[-1]) - offsets[:-1][stroke]
    angle0 = rng.uniform(0, 2 * np.pi, n)
    turn = rng.normal(0, 0.25, offsets[-1])
    turn[offsets[:-1]] = 0.0
    # Heading of each step: the stroke's start angle plus its accumulated turns.
    cum = np.cumsum(turn)
    heading = angle0[stroke] + cum - cum[offsets[:-1]][stroke]
    r = radii[stroke]
    dx = np.where(step > 0, np.cos(heading) * r, 0.0)
    dy = np.where(step > 0, np.sin(heading) * r, 0.0)
    cx = np.cumsum(dx)
    cy = np.cumsum(dy)
    start = rng.uniform(0, size, (n, 2))
    px = start[stroke, 0] + cx - cx[offsets[:-1]][stroke]
    py = start[stroke, 1] + cy - cy[offsets[:-1]][stroke]
    color = np.concatenate([rng.uniform(0, 1, (n, 3)), np.ones((n, 1))], axis=1)
    return StrokeSet(np.stack([px, py], 1), offsets, radii, color,
                     np.repeat([0, 1, 2], [n // 4, (3 * n) // 8, n - n // 4 - (3 * n) // 8]),
                     rng.integers(0, 2**32, n, dtype=np.uint32), width=size, height=size)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=40_000)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.strokes, args.size, args.runs = 500, 128, 1
    rng = np.random.default_rng(1234)
    strokes = synthetic_strokes(args.strokes, args.size, rng)
    canvas = np.ones((args.size, args.size, 3), np.float32)
    height = np.zeros((args.size, args.size), np.float32)
    kw = dict(bristle=0.6, texture_scale=1.0, brush_height=0.5, stroke_height=0.5)
    t0 = time.perf_counter()
    out, out_h = render_strokes(strokes, canvas=canvas, height=height, **kw)
    apply_lighting(out, out_h, azimuth=135.0)
    warm = time.perf_counter() - t0
    times, cpu, light = [], [], []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        c0 = time.process_time()
        out, out_h = render_strokes(strokes, canvas=canvas, height=height, **kw)
        cpu.append(time.process_time() - c0)
        t1 = time.perf_counter()
        apply_lighting(out, out_h, azimuth=135.0)
        t2 = time.perf_counter()
        times.append(t1 - t0)
        light.append(t2 - t1)
    pts = len(strokes.points)
    print(f"{len(strokes)} strokes ({pts} control points) on {args.size}x{args.size}; "
          f"first run {warm:.2f} s (incl. compile/cache load)")
    print(f"render_strokes median of {args.runs}: {statistics.median(times) * 1000:.1f} ms "
          f"(min {min(times) * 1000:.1f} ms; CPU time of all threads, median "
          f"{statistics.median(cpu) * 1000:.1f} ms, on {numba.get_num_threads()} threads)")
    print(f"apply_lighting median of {args.runs}: {statistics.median(light) * 1000:.1f} ms")


if __name__ == "__main__":
    main()
