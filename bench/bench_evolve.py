"""The interactive search against a family of simulated users, and its speed through the API (issues 6, 15).

1. **Users** (``--targets`` hidden targets per user type, each a random genome of the searched space,
   default the segmentation painter's 8 parameters): every user type of
   :data:`painter.search.simulated.USER_TYPES` (lenient, harsh, noisy, harsh-noisy, extreme, best-only,
   worst-only; see that module) rates one candidate per generation, judging by the per-gene RMS distance of
   a candidate's genome to the target; a session counts the ratings given before a candidate within
   ``--reach`` (0.15) RMS of the target is shown ("0.15 RMS of the hidden look"), capped at
   ``--max-ratings``; the sessions run in ``--jobs`` processes.  Printed per model (``gp``, the default, and ``eq15``, the paper's) and user type:
   median, quartiles and worst of that count, and how many targets were reached within the cap (a target
   not reached counts as cap + 1).  Also a random-display baseline (nine uniform genomes a round, no
   search).  Issue 15's targets: median <= 15 per type, no type worse than 25.
2. **Rendered** (``--rendered`` targets, lenient and harsh, per model): the user judges the candidates'
   *paintings* (segmentation painter on scikit-image's coffee at ``--size`` px): its distance is the mean
   CIE ΔE76 to the target's painting over 8 x 8 px blocks (the look, not each stroke's place), with ``d0``
   twice (lenient) or 1.25 times (harsh) the median distance of the first grid; a target counts as
   reached when a shown candidate is within ``--look`` (40 %) of that median ΔE (several genomes paint
   alike, so genome RMS is no measure here; its closest value is printed too).
3. **Server** (unless ``--server-generations 0``): through the real API (``create_app`` + the embedded
   Celery worker, SQLite + filesystem broker) at the studio's default preview size, for each space of
   ``--spaces``: seconds from a rating's POST until the first candidate of the next grid is done (the
   studio shows candidates as they arrive) and until all nine are.

Run: ``.venv/bin/python bench/bench_evolve.py [--targets 20] [--max-ratings 30] [--space segmentation]
[--rendered 4] [--size 256] [--server-generations 4] [--spaces segmentation,layered:impressionist]``.
The numbers of a shared machine are noisy; the search figures (1, 2) do not depend on its speed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from skimage import color, data

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from painter.imageio import resize_area, to_float
from painter.search import InteractiveGA, ParameterSpace
from painter.search.simulated import (
    USER_TYPES,
    SimulatedUser,
    make_user,
    rms_distance,
    run_session,
)


def _summary(counts, cap):
    q = np.percentile(counts, [25, 50, 75])
    reached = sum(c <= cap for c in counts)
    worst = max(counts)
    return (f"median {q[1]:5.1f}  quartiles {q[0]:4.1f} .. {q[2]:4.1f}  worst "
            f"{worst if worst <= cap else f'>{cap}':>4}  reached {reached:2d}/{len(counts)}")


def _space(name):
    painter, _, preset = name.partition(":")
    from painter.painters.registry import get_painter

    spec = get_painter(painter)
    return ParameterSpace.for_painter(spec, base=spec.make_params(preset=preset or None))


def bench_users(args):
    space = _space(args.space)
    targets = np.random.default_rng(args.seed).random((args.targets, space.dim))
    cap = args.max_ratings
    print(f"simulated users: {args.targets} targets in the {args.space} space ({space.dim} genes), "
          f"reach {args.reach} RMS, cap {cap} ratings")
    rng = np.random.default_rng(args.seed + 1)
    baseline = []
    for target in targets:
        for n in range(cap + 1):
            if rms_distance(rng.random((9, space.dim)), target).min() <= args.reach:
                break
        else:
            n = cap + 1
        baseline.append(n)
    print(f"  {'random display':22s} {_summary(baseline, cap)}")
    for model in args.models.split(","):
        t0 = time.perf_counter()
        rated = 0
        jobs = [(args.space, model, kind, i, target, args.seed, cap, args.reach)
                for kind in USER_TYPES for i, target in enumerate(targets)]
        with ProcessPoolExecutor(max(1, args.jobs)) as pool:
            results = list(pool.map(_session, jobs, chunksize=4))
        for kind in USER_TYPES:
            counts = [n for job, (n, r) in zip(jobs, results) if job[2] == kind]
            rated += sum(r for job, (n, r) in zip(jobs, results) if job[2] == kind)
            print(f"  {model:5s} {kind:16s} {_summary(counts, cap)}", flush=True)
        seconds = time.perf_counter() - t0
        print(f"  ({model}: {seconds:.1f} s for {len(USER_TYPES)} user types in {args.jobs} "
              f"processes, {1000 * seconds * args.jobs / max(rated, 1):.0f} ms per rating and "
              f"process: fit, breed, choose the nine)")


def _session(job):
    """One simulated session (a process pool's task): (ratings to reach or cap + 1, ratings given)."""
    name, model, kind, i, target, seed, cap, reach = job
    space = _space(name)
    ga = InteractiveGA(space, seed=seed + 100 + i, model=model)
    r = run_session(ga, make_user(kind, target), max_ratings=cap, reach=reach, rng=seed + i)
    return (cap + 1 if r["ratings"] is None else r["ratings"]), len(r["closest"]) - 1


def _lab(painting, *, blur=8):
    """CIE Lab of a painting, area-averaged over ``blur`` x ``blur`` px blocks: the look
    (colour, tone, mood) rather than where each stroke fell."""
    canvas = np.clip(painting.canvas, 0.0, 1.0)
    h, w = canvas.shape[:2]
    small = resize_area(canvas, (max(1, w // blur), max(1, h // blur)))
    return color.rgb2lab(small.astype(np.float64))


def bench_rendered(args):
    from painter.painters.segmentation import (
        SegmentationParams,
        paint_candidates,
        paint_segmented,
        prepare,
    )

    image = to_float(data.coffee())
    prepared = prepare(image, max_size=args.size)
    paint_candidates(prepared, [SegmentationParams()], seed=1)          # warm-up (numba cache)
    space = ParameterSpace.segmentation()
    targets = np.random.default_rng(args.seed + 7).random((args.rendered, 8))
    cap = args.max_ratings
    print(f"rendered users: {args.rendered} targets, the segmentation painter on coffee at "
          f"{args.size} px, judged by mean ΔE76 to the target's painting over 8 px blocks; "
          f"reached: a shown candidate within {args.look:.0%} of a first-grid candidate's "
          f"median ΔE")
    for model in args.models.split(","):
        for kind, scale in (("lenient", 2.0), ("harsh", 1.25)):
            counts, seconds, rms = [], [], []
            for i, target in enumerate(targets):
                seed = args.seed + 1000 + i
                target_lab = _lab(paint_segmented(prepared, SegmentationParams.from_genome(target),
                                                  seed=seed))
                seen = {}

                def distance(genomes, target_lab=target_lab, seed=seed, seen=seen):
                    todo = [g for g in genomes if g.tobytes() not in seen]
                    for g, p in zip(todo, paint_candidates(prepared, todo, seed=seed) if todo
                                    else []):
                        seen[g.tobytes()] = np.sqrt(((_lab(p) - target_lab) ** 2).sum(axis=2)).mean()
                    return np.array([seen[g.tobytes()] for g in genomes])

                ga = InteractiveGA(space, seed=seed, model=model)
                random_d = float(np.median(distance([c.genome for c in ga.candidates])))
                user = SimulatedUser(kind=kind, target=target, d0=scale * random_d,
                                     distance=distance)
                t0 = time.perf_counter()
                reached, n = None, 0
                for n in range(cap + 1):
                    grid = np.stack([c.genome for c in ga.candidates])
                    if distance(grid).min() <= args.look * random_d:
                        reached = n
                        break
                    if n < cap:
                        ga.rate(*user.judge(ga.candidates))
                seconds.append((time.perf_counter() - t0) / max(1, n))
                counts.append(cap + 1 if reached is None else reached)
                rms.append(float(rms_distance(grid, target).min()))
            print(f"  {model:5s} {kind:16s} {_summary(counts, cap)}  (closest genome RMS median "
                  f"{statistics.median(rms):.2f}; {statistics.median(seconds):.2f} s per "
                  f"generation: 9 renders + judging + breeding)", flush=True)


def bench_server(args):
    """Seconds from a rating's POST to the first / all 9 previews of the next grid, per space."""
    import io
    import tempfile

    from PIL import Image

    from server import create_app
    from server.db import database
    from server.embedded import EmbeddedWorker

    image = to_float(getattr(data, args.image)())

    def poll(client, evo_id, t0):
        first = None
        while True:
            body = client.get(f"/api/v1/evolutions/{evo_id}").get_json()
            done = sum(c["status"] == "done" for c in body["candidates"])
            if done and first is None:
                first = time.perf_counter() - t0
            if body["status"] != "rendering":
                assert body["status"] == "ready", body
                return body, first, time.perf_counter() - t0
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
            size = app.config["EVOLVE_PREVIEW_SIZE"]
            print(f"server: {args.image} {image.shape[1]} x {image.shape[0]}, previews at {size} px, "
                  f"{worker.concurrency} worker threads")
            for name in args.spaces.split(","):
                painter, _, preset = name.partition(":")
                body = {"image_id": image_id, "painter": painter, "seed": args.seed}
                if preset:
                    body["preset"] = preset
                t0 = time.perf_counter()
                evo = client.post("/api/v1/evolutions", json=body).get_json()
                evo, _, created = poll(client, evo["id"], t0)
                firsts, alls, posts = [], [], []
                for g in range(args.server_generations):
                    t0 = time.perf_counter()
                    cand = evo["candidates"][g % 9]
                    client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                                json={"candidate_id": cand["id"], "score": 0.5})
                    posts.append(time.perf_counter() - t0)
                    evo, first, full = poll(client, evo["id"], t0)
                    firsts.append(first)
                    alls.append(full)
                renders = [c["render_seconds"] for c in evo["candidates"]]
                print(f"  {name:28s} create -> grid {created:6.2f} s; rating -> first candidate "
                      f"{statistics.median(firsts):6.2f} s, full grid median "
                      f"{statistics.median(alls):6.2f} s (max {max(alls):.2f}); the POST itself "
                      f"{statistics.median(posts):.3f} s; one render {statistics.median(renders):.2f} s")
        finally:
            worker.stop(timeout=60)
            database(app).dispose()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=20)
    parser.add_argument("--max-ratings", type=int, default=30)
    parser.add_argument("--reach", type=float, default=0.15)
    parser.add_argument("--space", default="segmentation",
                        help="painter[:preset] whose parameters the users search")
    parser.add_argument("--models", default="gp,eq15")
    parser.add_argument("--rendered", type=int, default=3,
                        help="targets judged on rendered paintings (0: skip)")
    parser.add_argument("--look", type=float, default=0.4,
                        help="rendered: a candidate this fraction of a random one's ΔE looks "
                             "like the target")
    parser.add_argument("--size", type=int, default=192)
    parser.add_argument("--image", default="coffee")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="processes the simulated sessions run in (default: one per core)")
    parser.add_argument("--server-generations", type=int, default=4,
                        help="generations timed through the API per space (0: skip)")
    parser.add_argument("--spaces", default="segmentation,layered:impressionist,layered:van-gogh")
    parser.add_argument("--quick", action="store_true",
                        help="a fast smoke run at small sizes (`make bench BENCH_ARGS=--quick`)")
    args = parser.parse_args(argv)
    if args.quick:
        args.targets, args.max_ratings, args.rendered, args.size = 2, 4, 1, 48
        args.server_generations, args.spaces, args.image = 1, "segmentation", "coffee"
    if args.targets:
        bench_users(args)
    if args.rendered:
        bench_rendered(args)
    if args.server_generations:
        bench_server(args)


if __name__ == "__main__":
    main()
