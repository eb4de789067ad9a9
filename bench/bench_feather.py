"""Time feathered region borders against hard ones (painter.regions.feather).

One painting of grace_hopper (tests/data, at most ``--size`` px, its own aspect) with two region
styles (a disc and the rest), by :func:`painter.studio.paint_designed` with
feather 0 (hard borders), 8 and 24 px, interleaved run by run so that load
on the machine hits all three alike; prints the median wall time of each and
its ratio to feather 0, with the load average, and the time of the feather
itself (:func:`~painter.regions.feather.feather_band` and
:func:`~painter.regions.feather.feather_planes` of every style plane).

Run: ``.venv/bin/python bench/bench_feather.py [--size 512] [--runs 5]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from painter import get_preset, load_image
from painter.imageio import resize_to_max
from painter.regions import RegionMap
from painter.regions.feather import feather_band, feather_planes
from painter.studio import paint_designed
from painter.style import propagate_styles

WIDTHS = (0, 8, 24)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512, help="longest side (px)")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="a fast smoke run")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.runs = 96, 1
    image = resize_to_max(load_image(ROOT / "tests" / "data" / "grace_hopper.jpg"), args.size)
    h, w = image.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    labels = (np.hypot(xx - w / 2, yy - h / 2) < min(h, w) / 3).astype(np.int32)
    a, b = get_preset("impressionist").style, get_preset("van-gogh").style
    kwargs = {"seed": 3, "regions": RegionMap.from_labels(labels), "region_styles": {0: a, 1: b}}
    for width in WIDTHS:                          # warm-up: numba caches, first allocations
        paint_designed(image, a, feather=width, **kwargs)
    times = {width: [] for width in WIDTHS}
    for _ in range(args.runs):
        for width in WIDTHS:
            t0 = time.perf_counter()
            paint_designed(image, a, feather=width, **kwargs)
            times[width].append(time.perf_counter() - t0)
    planes = propagate_styles(labels, {0: a, 1: b}).values
    t0 = time.perf_counter()
    for _ in range(max(1, args.runs)):
        feather_band(labels, 24)
        feather_planes(planes, labels, 24)
    own = (time.perf_counter() - t0) / max(1, args.runs)
    base = statistics.median(times[0])
    print(f"grace_hopper {w}x{h}, two region styles, median of {args.runs} interleaved runs, "
          f"load average {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    for width in WIDTHS:
        median = statistics.median(times[width])
        print(f"  feather {width:3d} px: {median * 1000:7.1f} ms  x{median / base:.2f}")
    print(f"  the feather itself (band + every style plane, 24 px): {own * 1000:.1f} ms")


if __name__ == "__main__":
    main()
