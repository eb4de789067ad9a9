"""Paint by relaxation on a 512x512 photo: how fast the energy falls.

Starts from the layered painter's strokes (the ``start`` preset), relaxes
for a time budget and prints the energy at several times (from the
painting's energy trace), its drop against the start, the proposals tried
and kept.  Target: at least 20 % below the start within 30 s on two cores,
and still falling with more time.

Run: ``.venv/bin/python bench/bench_relaxation.py [--size S] [--seconds T] [--quick]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from skimage import data, transform  # noqa: E402

from painter.painters.registry import paint_with  # noqa: E402


def energy_at(trace, seconds):
    """The energy the trace had reached by ``seconds``."""
    best = trace[0][2]
    for t, _, e in trace:
        if t > seconds:
            break
        best = e
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--start", default="impressionist")
    parser.add_argument("--quick", action="store_true", help="a small smoke run")
    args = parser.parse_args(argv)
    size, seconds = (128, 2.0) if args.quick else (args.size, args.seconds)
    image = transform.resize(data.coffee(), (size, size), anti_aliasing=True).astype(np.float32)
    # Warm-up: compiles or loads the numba kernels.
    paint_with("relaxation", image[:64, :64], {"iterations": 20}, seed=0)
    t0 = time.perf_counter()
    result = paint_with("relaxation", image, {"iterations": 1_000_000, "time_limit": seconds,
                                              "start": args.start}, seed=1)
    wall = time.perf_counter() - t0
    trace = result.energy
    e0 = trace[0][2]
    print(f"relaxation {size}x{size}, start {args.start}: start painting "
          f"{result.timings['start']:.2f} s, {int(result.timings['proposals'])} proposals, "
          f"{int(result.timings['accepted'])} kept, {wall:.1f} s in all")
    print(f"  energy at start: {e0:.6g}")
    marks = [seconds * f for f in (0.1, 0.25, 0.5, 0.75, 1.0)]
    if not args.quick and seconds >= 30:
        marks = sorted(set(marks + [30.0]))
    for t in marks:
        e = energy_at(trace, t)
        print(f"  after {t:6.1f} s: {e:.6g}  ({100 * (1 - e / e0):5.1f} % below the start)")
    print(f"  final (full render): {result.timings['energy_end']:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
