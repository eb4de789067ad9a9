"""The interactive genetic search with a simulated user who judges rendered paintings (issue 6).

For each of ``--targets`` random target genomes of the segmentation space, the photo
(scikit-image's coffee by default) is prepared once at ``--size`` px
(:func:`painter.painters.segmentation.painter.prepare`, as the server's per-image cache does) and the target's
painting is rendered.  Each generation the 9 candidates are rendered
(:func:`painter.painters.segmentation.painter.paint_candidates` with the session seed, as the server's render tasks
do); the simulated user measures each candidate's mean CIE Lab distance (ΔE76 per pixel,
averaged) to the target's painting and rates the one it feels most strongly about (largest
``|score|``) with

    score = 1 - 2 * clip(d / d0, 0, 1)

where ``d0`` is twice the median distance of the first generation's candidates (so a random
painting is rated about neutral, like ``tests/test_evolution.py``'s genome user with
``d0 = 0.8``).  A session stops when :meth:`InteractiveGA.converged` says so (sliding window of
5 generations, threshold 0.02) or after ``--max-ratings``.

Printed: how many targets ran, the median (and quartiles) of ratings to converge, how many
converged within the cap, the distance (ΔE) and per-gene RMS of the GA's best genome to the
target at the stop, and seconds per generation (rendering 9 candidates + judging + breeding),
median and 90th percentile.

Also, unless ``--server-generations 0``: the same through the real API (``create_app`` + the
embedded Celery worker, SQLite + filesystem broker): seconds from a rating's POST until the next
9 previews are done.

Run: ``.venv/bin/python bench/bench_evolve.py [--targets 20] [--size 384] [--max-ratings 40]
[--image coffee] [--seed 0] [--budget 900] [--server-generations 10]``  (``--budget``:
seconds after which no new target is started).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from skimage import color, data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.imageio import to_float
from painter.painters.segmentation import (
    SegmentationParams,
    paint_candidates,
    paint_segmented,
    prepare,
)
from painter.search import InteractiveGA, ParameterSpace


def _lab(painting):
    return color.rgb2lab(np.clip(painting.canvas, 0.0, 1.0).astype(np.float64))


def _distance(lab, target_lab):
    return float(np.sqrt(((lab - target_lab) ** 2).sum(axis=2)).mean())


def run_target(prepared, target, *, seed, max_ratings):
    """One simulated session; returns a dict of its figures."""
    space = ParameterSpace.segmentation()
    target_lab = _lab(paint_segmented(prepared, SegmentationParams.from_genome(target), seed=seed))
    ga = InteractiveGA(space, seed=seed)
    d0 = None
    per_generation = []
    ratings = 0
    while True:
        t0 = time.perf_counter()
        candidates = ga.candidates
        paintings = paint_candidates(prepared, [c.genome for c in candidates], seed=seed)
        distances = np.array([_distance(_lab(p), target_lab) for p in paintings])
        if d0 is None:
            d0 = 2.0 * float(np.median(distances))
        scores = 1.0 - 2.0 * np.clip(distances / d0, 0.0, 1.0)
        pick = int(np.argmax(np.abs(scores)))
        if ga.converged() or ratings >= max_ratings:
            per_generation.append(time.perf_counter() - t0)
            break
        ga.rate(candidates[pick].id, float(scores[pick]))
        ratings += 1
        per_generation.append(time.perf_counter() - t0)
    best = ga.best()
    best_lab = _lab(paint_segmented(prepared, SegmentationParams.from_genome(best), seed=seed))
    return {"ratings": ratings, "converged": ga.converged(),
            "best_delta_e": _distance(best_lab, target_lab),
            "best_rms": float(np.sqrt(np.mean((best - target) ** 2))),
            "random_delta_e": d0 / 2.0, "seconds": per_generation}


def bench_server(image, generations, *, seed):
    """Seconds from a POST (create or rating) to all 9 previews done, through the real API.

    The app is ``server.create_app`` over a temporary instance (SQLite, filesystem broker) with the
    embedded Celery worker of ``painterly serve`` (threads pool, one thread per core); the previews
    are rendered at the default ``EVOLVE_PREVIEW_SIZE`` (384 px).
    """
    import io
    import tempfile

    from PIL import Image

    from server import create_app
    from server.db import database
    from server.embedded import EmbeddedWorker

    def wait_ready(client, evo_id):
        while True:
            body = client.get(f"/api/v1/evolutions/{evo_id}").get_json()
            if body["status"] != "rendering":
                assert body["status"] == "ready", body
                return body
            time.sleep(0.01)

    with tempfile.TemporaryDirectory() as instance:
        app = create_app({"SECRET_KEY": "bench", "BROKER_POLLING_INTERVAL": 0.02},
                         instance_path=instance)
        worker = EmbeddedWorker(app).start()
        try:
            client = app.test_client()
            buffer = io.BytesIO()
            Image.fromarray((np.clip(image, 0, 1) * 255).astype(np.uint8)).save(buffer, "PNG")
            buffer.seek(0)
            image_id = client.post("/api/v1/images", data={"file": (buffer, "photo.png")},
                                   content_type="multipart/form-data").get_json()["id"]
            times = []
            for session in range(2):        # the first session pays the preparation
                t0 = time.perf_counter()
                evo = client.post("/api/v1/evolutions",
                                  json={"image_id": image_id, "seed": seed + session}).get_json()
                evo = wait_ready(client, evo["id"])
                first = time.perf_counter() - t0
                for g in range(generations):
                    t0 = time.perf_counter()
                    cand = evo["candidates"][g % 9]
                    client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                                json={"candidate_id": cand["id"], "score": 0.5})
                    evo = wait_ready(client, evo["id"])
                    times.append(time.perf_counter() - t0)
                print(f"server session {session + 1}: create -> 9 previews ready {first:.3f} s "
                      f"({'with' if session == 0 else 'cached'} preparation)")
            renders = [c["render_seconds"] for c in evo["candidates"]]
            print(f"server: rating -> next 9 previews ready: median "
                  f"{statistics.median(times):.3f} s, "
                  f"p90 {np.percentile(times, 90):.3f} s over {len(times)} generations "
                  f"(one preview renders in {statistics.median(renders):.3f} s median, "
                  f"{worker.concurrency} worker threads)")
        finally:
            worker.stop(timeout=30)
            database(app).dispose()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=20)
    parser.add_argument("--size", type=int, default=384)
    parser.add_argument("--max-ratings", type=int, default=40)
    parser.add_argument("--image", default="coffee")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=float, default=900.0)
    parser.add_argument("--server-generations", type=int, default=10,
                        help="generations timed through the API with the embedded worker (0: skip)")
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.targets, args.size, args.max_ratings, args.server_generations = 1, 64, 3, 1

    image = to_float(getattr(data, args.image)())
    t0 = time.perf_counter()
    prepared = prepare(image, max_size=args.size)
    print(f"prepare {args.image} at {args.size} px: {time.perf_counter() - t0:.2f} s "
          f"(once per image), {prepared!r}")
    paint_candidates(prepared, [SegmentationParams()], seed=1)     # warm-up (numba cache)
    if args.server_generations:
        bench_server(image, args.server_generations, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    targets = rng.random((args.targets, 8))
    started = time.perf_counter()
    results = []
    for i, target in enumerate(targets):
        if time.perf_counter() - started > args.budget:
            print(f"budget of {args.budget:.0f} s used: stopping after {len(results)} targets")
            break
        r = run_target(prepared, target, seed=args.seed + 1000 + i, max_ratings=args.max_ratings)
        results.append(r)
        print(f"target {i + 1:2d}: {r['ratings']:2d} ratings, converged={r['converged']}, "
              f"best ΔE {r['best_delta_e']:.2f} (random {r['random_delta_e']:.2f}), "
              f"best RMS {r['best_rms']:.3f}, {statistics.median(r['seconds']):.3f} s/gen",
              flush=True)
    ratings = [r["ratings"] for r in results]
    seconds = [s for r in results for s in r["seconds"]]
    q = np.percentile(ratings, [25, 50, 75])
    print()
    print(f"targets run: {len(results)} of {args.targets} (size {args.size} px, cap "
          f"{args.max_ratings} ratings)")
    print(f"ratings to converge: median {q[1]:.1f} (quartiles {q[0]:.1f} .. {q[2]:.1f}); "
          f"converged within the cap: {sum(r['converged'] for r in results)} of {len(results)}")
    print(f"best genome at the stop: ΔE to the target median "
          f"{statistics.median(r['best_delta_e'] for r in results):.2f} (a random candidate: "
          f"{statistics.median(r['random_delta_e'] for r in results):.2f}), per-gene RMS median "
          f"{statistics.median(r['best_rms'] for r in results):.3f}")
    print(f"seconds per generation (9 renders + judging + breeding): median "
          f"{statistics.median(seconds):.3f}, p90 {np.percentile(seconds, 90):.3f} "
          f"over {len(seconds)} generations")


if __name__ == "__main__":
    main()
