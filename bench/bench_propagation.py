"""Benchmark of style propagation (issue 4 target: all parameters of a 1024² canvas in <= 0.3 s).

Three regions carry three different presets (12 parameters differ), one region is left to be
filled by diffusion; prints the median of warm runs per canvas size.
"""

import argparse
import statistics
import time

import numpy as np

from painter.style import PRESETS, propagate_styles


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048])
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.sizes, args.runs = [64], 1
    runs = args.runs
    styles = {0: PRESETS["impressionist"].style, 1: PRESETS["van-gogh"].style,
              2: PRESETS["kagaya-pointillism"].style}
    for size in args.sizes:
        labels = np.zeros((size, size), np.int32)
        s = size / 1024
        labels[:, int(600 * s):] = 1
        labels[int(300 * s):int(500 * s), int(100 * s):int(300 * s)] = 2
        labels[int(700 * s):int(900 * s), int(200 * s):int(500 * s)] = 3   # no style: filled
        propagate_styles(labels, styles)
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            smap = propagate_styles(labels, styles)
            times.append(time.perf_counter() - t0)
        varying = sum(not np.isscalar(v) for v in smap.values.values())
        print(f"propagation {size}²: median {statistics.median(times):.3f} s "
              f"({varying} varying parameters, {runs} runs)")


if __name__ == "__main__":
    main()
