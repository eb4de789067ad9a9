"""Time the salience measure and one generation of the salience GA.

1. :func:`painter.salience.measure_salience` of a photo at ``--size`` x
   ``--size`` (default 512), median of ``--runs`` warm runs (budget 1 s on
   2 cores, issue 11), split into rarity, visibility and classification.
2. One generation of :class:`painter.painters.salience.SalienceGA`: the
   population (``--population``, default 50) rendered and scored once, the
   analysis (salience map, gradients) computed once beforehand and shared,
   median of ``--generations`` bred generations (budget 15 s for 50
   paintings at 512 x 512 on 2 cores).

``--quick`` runs a 128 px photo with a population of 4 (a smoke test).

Run: ``.venv/bin/python bench/bench_salience.py [--size 512] [--runs 5]
[--population 50] [--generations 2] [--image astronaut]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np
from skimage import data, transform

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.painters.salience import SalienceGA, SalienceParams, analyse
from painter.salience import measure_salience

SALIENCE_BUDGET = 1.0
GENERATION_BUDGET = 15.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--generations", type=int, default=2)
    parser.add_argument("--image", default="astronaut")
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.runs, args.population, args.generations = 128, 1, 4, 1
    photo = getattr(data, args.image)()
    if photo.ndim == 2:
        photo = np.repeat(photo[..., None], 3, axis=2)
    img = transform.resize(photo[..., :3], (args.size, args.size),
                           anti_aliasing=True).astype(np.float32)
    print(f"salience bench: {args.image} at {args.size}x{args.size}, "
          f"{numba.get_num_threads()} numba threads")

    measure_salience(img)                              # warm-up (numba cache)
    runs = []
    for _ in range(args.runs):
        t0, c0 = time.perf_counter(), time.process_time()
        res = measure_salience(img)
        runs.append((time.perf_counter() - t0, res.timings, time.process_time() - c0))
    total = statistics.median(r[0] for r in runs)
    cpu = statistics.median(r[2] for r in runs)
    parts = {k: statistics.median(r[1][k] for r in runs)
             for k in ("rarity", "visibility", "classification")}
    print(f"salience map: {total:.3f} s wall, {cpu:.3f} s CPU over all threads (budget "
          f"{SALIENCE_BUDGET:.0f} s wall at 512 on 2 cores): "
          + ", ".join(f"{k} {v:.3f} s" for k, v in parts.items()))

    params = SalienceParams()
    t0 = time.perf_counter()
    analysis = analyse(img, params, salience=res)
    t1 = time.perf_counter()
    ga = SalienceGA(analysis, params, population=args.population,
                    generations=args.generations, window=10 ** 6, seed=0)
    ga.step()                                          # the first population
    t2 = time.perf_counter()
    gens = []
    for _ in range(args.generations):
        t = time.perf_counter()
        stats = ga.step()
        gens.append(time.perf_counter() - t)
    per_gen = statistics.median(gens)
    print(f"analysis (once): {t1 - t0:.3f} s; first population of {args.population}: "
          f"{t2 - t1:.2f} s")
    print(f"one bred generation of {args.population} ({args.population - max(1, round(0.1 * args.population))} "
          f"rendered, elites kept): {per_gen:.2f} s, {per_gen / args.population * 1000:.0f} ms "
          f"per painting (budget {GENERATION_BUDGET:.0f} s for 50 at 512); "
          f"best {stats.best:.5f}, mean {stats.mean:.5f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
