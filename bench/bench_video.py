"""Benchmark of video painting (``painter.video``).

Two synthetic clips made from a photo: a camera pan (cv2.warpAffine, 3 px
right and 1 px down per frame) and a static camera with sensor noise.  Prints

* the painting rate of the pan in frames per second with the Impressionist
  preset, optical flow included (target: >= 4 frames/s at 640 x 360 on two
  cores), and the time per frame of flow and painting;
* temporal coherence on the static clip: the mean absolute change between
  consecutive painted frames, against the source's own change (target: at
  most 1.5 times) and against painting every frame afresh.

``--quick`` runs both at 160 x 90 on a few frames (a smoke run).
"""

import argparse
import time

import cv2
import numpy as np
from skimage import data

import painter
from painter.video import Clip, compute_flow, paint_video


def _photo(w, h):
    return cv2.resize(data.astronaut(), (w, h), interpolation=cv2.INTER_AREA)


def pan_clip(w, h, n, dx=3.0, dy=1.0):
    src = _photo(int(w + dx * n + 40), int(h + dy * n + 40))
    frames = [cv2.warpAffine(src, np.float32([[1, 0, -dx * k - 20], [0, 1, -dy * k - 20]]),
                             (w, h), flags=cv2.INTER_LINEAR) for k in range(n)]
    return Clip(np.stack(frames), fps=24)


def static_clip(w, h, n, sigma=4.0):
    rng = np.random.default_rng(0)
    base = _photo(w, h).astype(np.float32)
    return Clip(np.stack([np.clip(base + rng.normal(0, sigma, base.shape), 0, 255)
                          .astype(np.uint8) for _ in range(n)]), fps=24)


def change(frames):
    f = np.asarray(frames, np.float32) / 255
    return float(np.abs(np.diff(f, axis=0)).mean())


def bench_speed(w, h, n, style):
    clip = pan_clip(w, h, n)
    warm = Clip(clip.frames[:3], fps=24)
    paint_video(warm, style, seed=0)                       # compile the kernels
    t0 = time.perf_counter()
    flow = compute_flow(clip)
    t_flow = time.perf_counter() - t0
    video = paint_video(clip, style, seed=0, flow=flow)
    total = time.perf_counter() - t0
    later = [s["seconds"] for s in video.stats[1:]]
    strokes = [s["strokes"] for s in video.stats]
    image = []
    for k in range(3):          # the image painter on the same frames, for the ratio
        t1 = time.perf_counter()
        painter.paint(clip.frame(k), style, seed=0)
        image.append(time.perf_counter() - t1)
    print(f"pan {w}x{h}, {n} frames, impressionist: {n / total:.2f} frames/s with flow "
          f"(flow {1000 * t_flow / max(n - 1, 1):.1f} ms/frame, painting "
          f"{1000 * np.median(later):.0f} ms/frame median after the first; "
          f"strokes {strokes[0]} -> {strokes[-1]}); an image painting of one frame "
          f"{1000 * np.median(image):.0f} ms")
    return n / total


def bench_coherence(w, h, n, style):
    clip = static_clip(w, h, n)
    video = paint_video(clip, style, seed=0)
    repaint = np.stack([painter.to_uint8(painter.paint(clip.frame(k), style, seed=k).canvas)
                        for k in range(n)])
    src, ours, fresh = change(clip.frames), change(video.frames), change(repaint)
    print(f"static {w}x{h}, {n} frames: mean |frame change| source {src:.4f}, "
          f"living strokes {ours:.4f} ({ours / src:.2f}x the source), "
          f"per-frame repaint {fresh:.4f} ({fresh / src:.2f}x)")
    return ours / src


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a few seconds, small clips")
    parser.add_argument("--frames", type=int, default=None)
    args = parser.parse_args()
    style = painter.get_preset("impressionist").style
    if args.quick:
        w, h, n = 160, 90, args.frames or 5
    else:
        w, h, n = 640, 360, args.frames or 48
    fps = bench_speed(w, h, n, style)
    ratio = bench_coherence(w, h, min(n, 24), style)
    if not args.quick:
        print(f"targets: >= 4 frames/s: {'met' if fps >= 4 else 'NOT met'}; "
              f"coherence <= 1.5x source: {'met' if ratio <= 1.5 else 'NOT met'}")


if __name__ == "__main__":
    main()
