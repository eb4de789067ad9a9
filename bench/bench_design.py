"""Time the tensor field design preview (target: <= 150 ms for a 512-px preview).

Stages, each the median of ``--runs`` warm runs (after one warm-up run that
also compiles or loads the numba cache), on skimage's astronaut resized to
``--size`` px with six elements (one of each kind) and two regions:

* ``lic``            :func:`painter.fields.lic.line_integral_convolution` at 512 px
* ``field_preview``  :func:`painter.fields.lic.field_preview` of a ready 512-px field
* ``design_field``   :func:`painter.fields.design.design_field` at 512 px
* ``degenerate``     :func:`painter.fields.design.degenerate_points` at 512 px
* ``design_preview`` :func:`painter.fields.design.design_preview` from the full-size
  image: everything a live edit costs (reduce, field, LIC, singularities)
* ``design_preview+base`` the same with the image field cached
  (:func:`painter.fields.design.preview_base`), as a server can do while editing

Prints the median wall time and the CPU time of the process (all threads;
a steadier figure when other work shares the machine).

Run: ``.venv/bin/python bench/bench_design.py [--size 1024] [--runs 7]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import cv2
import numba
import numpy as np
from skimage import data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.fields import field_preview, line_integral_convolution
from painter.fields.design import (
    KINDS,
    DesignElement,
    degenerate_points,
    design_field,
    design_preview,
    preview_base,
)


def _elements(size):
    rng = np.random.default_rng(0)
    return [DesignElement.from_radius(kind, float(rng.uniform(0.1, 0.9) * (size - 1)),
                                      float(rng.uniform(0.1, 0.9) * (size - 1)), size / 8,
                                      rotation=float(rng.uniform(0, 180)))
            for kind in KINDS]


def _median(fn, runs):
    """Median wall and CPU seconds of ``runs`` calls after one warm-up call."""
    fn()
    wall, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024, help="full image side (px)")
    parser.add_argument("--preview", type=int, default=512, help="preview side (px)")
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.preview, args.runs = 128, 64, 1

    full = cv2.resize(data.astronaut(), (args.size, args.size),
                      interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
    small = cv2.resize(full, (args.preview, args.preview), interpolation=cv2.INTER_AREA)
    labels_full = np.zeros((args.size, args.size), np.int32)
    labels_full[:, args.size // 2:] = 1
    labels_small = np.zeros((args.preview, args.preview), np.int32)
    labels_small[:, args.preview // 2:] = 1
    els_full = _elements(args.size)
    els_small = _elements(args.preview)
    field = design_field(small, elements=els_small, regions=labels_small)
    base = preview_base(full, max_size=args.preview)

    results = {
        "lic": _median(lambda: line_integral_convolution(field), args.runs),
        "field_preview": _median(lambda: field_preview(small, field, max_size=args.preview),
                                 args.runs),
        "design_field": _median(lambda: design_field(small, elements=els_small,
                                                     regions=labels_small), args.runs),
        "degenerate": _median(lambda: degenerate_points(field), args.runs),
        "design_preview": _median(lambda: design_preview(full, elements=els_full,
                                                         regions=labels_full,
                                                         max_size=args.preview), args.runs),
        "design_preview+base": _median(lambda: design_preview(full, elements=els_full,
                                                              regions=labels_full, base=base,
                                                              max_size=args.preview), args.runs),
    }
    print(f"threads: {numba.get_num_threads()}, full image {args.size}px, "
          f"preview {args.preview}px, median of {args.runs} warm runs")
    print(f"  {'stage':20s} {'wall':>9s} {'cpu':>9s}")
    for name, (wall, cpu) in results.items():
        print(f"  {name:20s} {wall * 1000:6.1f} ms {cpu * 1000:6.1f} ms")
    target = results["design_preview"][0] <= 0.150
    print(f"design_preview <= 150 ms: {'yes' if target else 'NO'}")


if __name__ == "__main__":
    main()
