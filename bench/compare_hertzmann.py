"""Hertzmann's presets side by side with his 1998 code (painterJava).

For every photo and preset this paints the photo with Painterly (unlit, as
the reference has no lighting) and, when a JDK and Xvfb are installed, with
the reference (``../shared/anchors/painterJava/run``) at the same size, then
prints one table: the mean Euclidean RGB distance to the photo (0-255) and
the strokes per layer of both, and writes side-by-side montages (photo |
Painterly | reference) to ``bench/out/``.

    python bench/compare_hertzmann.py [PHOTO ...] [--max-size 512] [--presets imp,col]

Without photos it uses skimage's chelsea, coffee and rocket plus every image
in ``$PAINTERLY_BENCH_PHOTOS`` (a folder), so that photos from outside
``skimage.data`` can be added.  Java is a benchmark dependency, never a CI
one: without it the script says so and prints Painterly's numbers alone.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import painter
from painter.imageio import resize_to_max

HERE = Path(__file__).resolve().parent
REFERENCE = HERE.parent.parent / "shared" / "anchors" / "painterJava" / "run"
OUT = HERE / "out"
PRESETS = {"imp": "impressionist", "exp": "expressionist", "col": "colorist-wash",
           "poi": "pointillist"}


def default_photos():
    from skimage import data
    photos = [(name, getattr(data, name)()) for name in ("chelsea", "coffee", "rocket")]
    folder = os.environ.get("PAINTERLY_BENCH_PHOTOS")
    if folder:
        for path in sorted(Path(folder).iterdir()):
            if path.suffix.lower() in (".jpg", ".jpeg", ".png"):
                photos.append((path.stem, np.asarray(Image.open(path).convert("RGB"))))
    return photos


def reference_available():
    missing = [tool for tool in ("java", "javac", "xvfb-run") if shutil.which(tool) is None]
    if missing or not REFERENCE.exists():
        return f"missing {', '.join(missing) or REFERENCE}"
    return None


def run_reference(photo_u8, style, workdir):
    src = Path(workdir) / "in.png"
    dst = Path(workdir) / f"java-{style}.png"
    Image.fromarray(photo_u8).save(src)
    t0 = time.perf_counter()
    proc = subprocess.run([str(REFERENCE), str(src), str(dst), style], capture_output=True,
                          text=True, timeout=600, check=True)
    wall = time.perf_counter() - t0
    counts = [int(m) for m in re.findall(r"^\s*(\d+) strokes", proc.stdout, re.M)]
    inproc = float(re.search(r"painting_s ([\d.]+)", proc.stderr).group(1))
    out = np.asarray(Image.open(dst).convert("RGB"))
    return out, counts, inproc, wall


def distance(a_u8, b_u8):
    d = a_u8.astype(np.float32) - b_u8.astype(np.float32)
    return float(np.sqrt((d * d).sum(-1)).mean())


def montage(images):
    h = max(im.shape[0] for im in images)
    return np.concatenate([np.pad(im, ((0, h - im.shape[0]), (0, 4), (0, 0)),
                                  constant_values=255) for im in images], axis=1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("photos", nargs="*", type=Path)
    parser.add_argument("--max-size", type=int, default=512)
    parser.add_argument("--presets", default="imp,exp,col,poi")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: one small photo, the impressionist preset")
    args = parser.parse_args(argv)
    photos = ([(p.stem, np.asarray(Image.open(p).convert("RGB"))) for p in args.photos]
              or default_photos())
    if args.quick:
        photos, args.max_size, args.presets = photos[:1], 96, "imp"
    why = reference_available()
    if why:
        print(f"# the reference is not run ({why}); Painterly's numbers only", file=sys.stderr)
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, photo in photos:
            photo = painter.to_uint8(resize_to_max(painter.to_float(photo), args.max_size))
            image = painter.to_float(photo)
            for short in args.presets.split(","):
                preset = painter.get_preset(PRESETS[short])
                t0 = time.perf_counter()
                result = painter.paint(image, preset.style, seed=args.seed, lighting=False)
                ours_s = time.perf_counter() - t0
                ours = painter.to_uint8(result.unlit)
                ours_counts = np.bincount(result.strokes.layer,
                                          minlength=preset.style.layers).tolist()
                row = dict(photo=name, size=f"{photo.shape[1]}x{photo.shape[0]}",
                           preset=short, ours=distance(ours, photo), ours_counts=ours_counts,
                           ours_s=ours_s)
                panels = [photo, ours]
                if not why:
                    java, counts, inproc, _ = run_reference(photo, short, tmp)
                    row.update(java=distance(java, photo), java_counts=counts, java_s=inproc)
                    panels.append(java)
                rows.append(row)
                Image.fromarray(montage(panels)).save(OUT / f"hertzmann-{name}-{short}.png")
    print(f"{'photo':10} {'size':9} {'preset':6} {'ours':>6} {'ref':>6}  "
          f"{'strokes per layer (ours)':26} {'(reference)':26} {'ratio':>5}")
    for r in rows:
        ref = f"{r['java']:6.1f}" if "java" in r else "     -"
        jc = "/".join(map(str, r.get("java_counts", []))) or "-"
        ratio = (f"{max(max(a, b) / max(min(a, b), 1) for a, b in zip(r['ours_counts'], r['java_counts'])):.2f}"
                 if "java_counts" in r else "-")
        print(f"{r['photo']:10} {r['size']:9} {r['preset']:6} {r['ours']:6.1f} {ref}  "
              f"{'/'.join(map(str, r['ours_counts'])):26} {jc:26} {ratio:>5}")
    for short in args.presets.split(","):
        sel = [r for r in rows if r["preset"] == short]
        line = f"mean {short}: ours {np.mean([r['ours'] for r in sel]):.1f}"
        if sel and "java" in sel[0]:
            line += f", reference {np.mean([r['java'] for r in sel]):.1f}"
        print(line)
    print(f"montages in {OUT}")


if __name__ == "__main__":
    main()
