"""Time Kagaya's implicit renderer (:func:`painter.render.implicit.render_implicit`) at 512x512.

Renders the three layers of the ``kagaya-impressionism-implicit`` preset of
a photo (the strokes and edge fields the layered painter plans, taken once)
and composites them with the falloff, as the layered painter does; prints
the median of 5 runs after a warm-up (which also compiles or loads the
numba cache), per layer and in all, the CPU time per run (a steadier figure
on a busy machine), and the whole painting's time with both
renderers for comparison.  Target: the implicit renderer <= 1 s for the
painting on two cores.

Run: ``.venv/bin/python bench/bench_implicit.py [--size S] [--preset NAME] [--quick]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from skimage import data, transform  # noqa: E402

from painter import paint  # noqa: E402
from painter.fields.gradients import blur  # noqa: E402
from painter.fields.tensor import edge_field  # noqa: E402
from painter.render.implicit import FILTERS, render_implicit  # noqa: E402
from painter.render.layers import composite_layer  # noqa: E402
from painter.style import PRESETS  # noqa: E402


def render_all(layers, shape, style):
    """Every layer through the implicit renderer and the falloff composite."""
    canvas = np.ones(shape + (3,), np.float32)
    height = np.zeros(shape, np.float32)
    per_layer = []
    for i, (strokes, tensor, radius) in enumerate(layers):
        t0 = time.perf_counter()
        drawn = render_implicit(strokes, tensor, warp_length=style.warp_length * radius,
                                steps=style.warp_steps, threshold=style.fg_threshold,
                                filter=FILTERS[style.warp_filter],
                                texture_scale=style.texture_scale)
        alpha = drawn.coverage if i == 0 else drawn.coverage * style.opacity
        canvas, height = composite_layer(
            canvas, height, drawn.color, alpha,
            drawn.heights(brush_height=style.brush_height, stroke_height=style.stroke_height),
            opacity=style.opacity, falloff=style.falloff, bottom=i == 0)
        per_layer.append(time.perf_counter() - t0)
    return per_layer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--preset", default="kagaya-impressionism-implicit")
    parser.add_argument("--quick", action="store_true", help="a small smoke run")
    args = parser.parse_args(argv)
    size = 128 if args.quick else args.size
    runs = 2 if args.quick else 5
    style = PRESETS[args.preset].style
    image = transform.resize(data.coffee(), (size, size), anti_aliasing=True).astype(np.float32)
    painting = paint(image, style, seed=1)            # warm-up, and the strokes to render
    layers = []
    for i, radius in enumerate(style.brush_radii):
        strokes = painting.strokes.take(np.flatnonzero(painting.strokes.layer == i))
        reference = blur(image, style.blur_factor * radius * 2)
        tensor = edge_field(reference, sigma=1.0, scale=min(1.0, 1.0 / radius)).tensor
        layers.append((strokes, tensor, radius))
    render_all(layers, image.shape[:2], style)
    cpu0 = time.process_time()
    times = [render_all(layers, image.shape[:2], style) for _ in range(runs)]
    cpu = (time.process_time() - cpu0) / runs
    totals = [sum(t) for t in times]
    per_layer = [statistics.median(t[i] for t in times) for i in range(len(layers))]
    counts = ", ".join(str(len(s)) for s, _, _ in layers)
    print(f"implicit renderer {size}x{size}, {args.preset} ({counts} strokes per layer): "
          f"median {statistics.median(totals):.3f} s "
          f"(layers {', '.join(f'{t:.3f}' for t in per_layer)} s), "
          f"CPU {cpu:.3f} s per run")
    for renderer in ("implicit", "spline"):
        t0 = time.perf_counter()
        result = paint(image, style.replace(renderer=renderer), seed=1)
        print(f"  whole painting, {renderer:8s}: {time.perf_counter() - t0:.3f} s "
              f"(render {result.timings['render']:.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
