"""Benchmark of re-rendered exports, side by side in one run: for a painting of
grace_hopper at ``--size`` px (layered painter, Impressionist), the painting
itself, its 1x / 2x / 4x re-render (``render_scaled``) and its time-lapse
(``replay_frames`` at 96 checkpoints, frames reduced to 720 px, encoded as an
animated WebP and as an MP4), as the export task does them.

Usage::

    python bench/bench_rerender.py [--size 768] [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=768)
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: a 96 px painting, 12 time-lapse frames")
    args = parser.parse_args(argv)
    frames_max = 96
    if args.quick:
        args.size, frames_max = 96, 12
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from painter.imageio import (
        encode_animated_webp,
        encode_png,
        load_image,
        resize_to_max,
        to_uint8,
    )
    from painter.painters import CANVAS_COLOR
    from painter.painters.registry import get_painter, paint_with
    from painter.render.replay import checkpoints_for, render_scaled, replay_frames, replay_options
    from painter.video.io import write_video

    print(f"load average: {os.getloadavg()}")
    import cv2

    source = load_image(REPO / "tests" / "data" / "grace_hopper.jpg")
    h, w = source.shape[:2]
    k = args.size / max(h, w)
    photo = cv2.resize(source, (round(w * k), round(h * k)), interpolation=cv2.INTER_LINEAR)
    spec = get_painter("layered")
    params = spec.make_params(preset="impressionist")
    paint_with(spec, resize_to_max(photo, 64), params, seed=1)          # compile
    t0 = time.perf_counter()
    painting = paint_with(spec, photo, params, seed=1)
    print(f"painting {photo.shape[1]} x {photo.shape[0]}, {len(painting.strokes):,} strokes: "
          f"{time.perf_counter() - t0:.2f} s")
    options = replay_options(params.to_dict())
    for scale in (1, 2, 4):
        t0 = time.perf_counter()
        image = render_scaled(painting.strokes, scale=scale, background=CANVAS_COLOR, **options)
        rendered = time.perf_counter() - t0
        png = encode_png(image, compress_level=6)
        print(f"re-render {scale}x ({image.shape[1]} x {image.shape[0]}): {rendered:.2f} s, "
              f"PNG {time.perf_counter() - t0 - rendered:.2f} s, {len(png) / 1e6:.1f} MB")
    t0 = time.perf_counter()
    counts = checkpoints_for(len(painting.strokes), frames_max)
    frames = [to_uint8(resize_to_max(f, 720)) for f in
              replay_frames(painting.strokes, checkpoints=counts, background=CANVAS_COLOR,
                            **options)]
    replayed = time.perf_counter() - t0
    webp = encode_animated_webp(frames, durations=[83] * (len(frames) - 1) + [1500], method=1)
    encoded = time.perf_counter() - t0 - replayed
    with tempfile.TemporaryDirectory() as folder:
        t1 = time.perf_counter()
        codec = write_video(frames + [frames[-1]] * 18, os.path.join(folder, "t.mp4"), fps=12)
        mp4 = time.perf_counter() - t1
        size = os.path.getsize(os.path.join(folder, "t.mp4"))
    print(f"time-lapse {len(frames)} frames: replay {replayed:.2f} s, WebP {encoded:.2f} s "
          f"({len(webp) / 1e6:.1f} MB), MP4 {mp4:.2f} s ({codec}, {size / 1e6:.1f} MB)")
    print(f"load average: {os.getloadavg()}")


if __name__ == "__main__":
    main()
