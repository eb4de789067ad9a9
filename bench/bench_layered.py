"""Stage table of the layered painter at the sizes the search, the video
painter and the CLI use, before and after a change, side by side.

Paints astronaut with the Impressionist preset (``--preset``; ``--presets
all`` or several names for a table per preset, e.g. every preset at 384² with
``--sizes 384x384``) at 384², 640 x 360 and 1024² and prints the median time of every stage (reference, field,
strokes, order, render, lighting, total) over warm runs.  With
``--baseline REF`` (a git revision, e.g. ``main``) the same table is measured
for the code of REF in the same run, the two alternating round by round in
separate processes, and the ratio baseline / current is printed per stage:
on a machine shared with other work absolute numbers drift, ratios measured
side by side much less.  ``--env NAME=VALUE`` compares the current code under
an environment variable (e.g. ``OMP_WAIT_POLICY=passive``) instead.  The load
average is printed before and after.

    python bench/bench_layered.py --baseline main
    python bench/bench_layered.py --presets all --sizes 384x384 --baseline main
    python bench/bench_layered.py --quick
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STAGES = ("reference", "field", "strokes", "order", "render", "lighting", "total")

_WORKER = r"""
import json, sys, cv2, numpy as np
from skimage import data
import painter
w, h, runs, preset = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
img = painter.to_float(data.astronaut())
img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA if max(w, h) <= 512
                 else cv2.INTER_CUBIC).clip(0, 1).astype(np.float32)
style = painter.get_preset(preset).style
painter.paint(img, style, seed=0)                      # warm-up (and compile)
out = [painter.paint(img, style, seed=0) for _ in range(runs)]
print(json.dumps({"timings": [p.timings for p in out], "strokes": len(out[0].strokes)}))
"""


def _tree_of(ref, tmp):
    """The files of git revision ``ref`` unpacked into ``tmp`` (no worktree)."""
    archive = os.path.join(tmp, "tree.tar")
    subprocess.run(["git", "-C", ROOT, "archive", "-o", archive, ref, "painter"], check=True)
    dest = os.path.join(tmp, "tree")
    with tarfile.open(archive) as tar:
        tar.extractall(dest, filter="data")
    return dest


def _measure(tree, size, runs, preset, env=()):
    environ = dict(os.environ, PYTHONPATH=tree, **dict(env))
    done = subprocess.run([sys.executable, "-c", _WORKER, str(size[0]), str(size[1]),
                           str(runs), preset], env=environ, check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _median_stages(results):
    timings = [t for r in results for t in r["timings"]]
    return {k: statistics.median(t.get(k, 0.0) for t in timings) for k in STAGES}


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", nargs="+", default=["384x384", "640x360", "1024x1024"],
                    help="WxH sizes")
    ap.add_argument("--runs", type=int, default=3, help="warm runs per process")
    ap.add_argument("--rounds", type=int, default=3,
                    help="alternating rounds (one process per variant each)")
    ap.add_argument("--preset", default="impressionist")
    ap.add_argument("--presets", nargs="+", metavar="NAME",
                    help="several presets, one table each (overrides --preset); 'all' for "
                         "every preset of painter.style")
    ap.add_argument("--baseline", metavar="REF", help="git revision to compare against")
    ap.add_argument("--env", action="append", default=[], metavar="NAME=VALUE",
                    help="compare the current code with this environment variable set")
    ap.add_argument("--quick", action="store_true", help="a smoke run at 64 x 48")
    args = ap.parse_args()
    if args.quick:
        args.sizes, args.runs, args.rounds = ["64x48"], 1, 1
    sizes = [tuple(int(v) for v in s.lower().split("x")) for s in args.sizes]
    env = [tuple(e.split("=", 1)) for e in args.env]
    presets = args.presets or [args.preset]
    if presets == ["all"]:
        sys.path.insert(0, ROOT)
        from painter.style import PRESETS
        presets = list(PRESETS)
    print(f"layered painter, presets {', '.join(presets)}; median over {args.rounds} rounds x "
          f"{args.runs} warm runs; load average {os.getloadavg()[0]:.2f} "
          f"({os.cpu_count()} cores)")
    with tempfile.TemporaryDirectory() as tmp:
        variants = [("current", ROOT, ())]
        if args.baseline:
            variants.insert(0, (f"baseline {args.baseline}", _tree_of(args.baseline, tmp), ()))
        elif env:
            variants = [("current", ROOT, ()), ("current " + " ".join(args.env), ROOT, env)]
        header = f"{'size':>10} {'variant':<24} {'strokes':>7} " + \
            " ".join(f"{k:>9}" for k in STAGES)
        for preset in presets:
            if len(presets) > 1:
                print(f"preset {preset!r}")
            print(header)
            _table(args, sizes, variants, preset)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


def _table(args, sizes, variants, preset):
    """Measure and print the stage table of one preset, size by size."""
    for size in sizes:
        results = {name: [] for name, _, _ in variants}
        for _ in range(args.rounds):
            for name, tree, venv in variants:
                results[name].append(_measure(tree, size, args.runs, preset, venv))
        medians = {}
        for name, _, _ in variants:
            medians[name] = _median_stages(results[name])
            print(f"{size[0]:>4}x{size[1]:<5} {name:<24} {results[name][0]['strokes']:>7} "
                  + " ".join(f"{medians[name][k]:9.4f}" for k in STAGES))
        if len(variants) == 2:
            a, b = (medians[name] for name, _, _ in variants)
            print(f"{'':>10} {'ratio first / second':<24} {'':>7} "
                  + " ".join(f"{a[k] / b[k]:9.2f}" if b[k] > 1e-5 else f"{'-':>9}"
                             for k in STAGES))


if __name__ == "__main__":
    main()
