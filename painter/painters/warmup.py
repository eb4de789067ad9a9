"""Warming up the engine: every painter paints a small synthetic photo once.

The engine's kernels are numba functions, compiled on their first call (about
a minute for all of them on a fresh install, cached next to the sources
afterwards) or loaded from that cache (a second or two per process, most of it
numba initialising its CPU target).  A long-running process (``painterly
serve``, ``painterly worker``) calls :func:`warm_up` when it starts, so that
no visitor's painting waits on either.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["synthetic_photo", "warm_up"]

#: Search budgets cut short: a warm-up needs each kernel called once, not a good painting.
_SHORT = {"iterations": 8}


def synthetic_photo(shape=(61, 83)):
    """A small photo-like test image: smooth gradients, a disc and a bar.

    Parameters
    ----------
    shape : (int, int), optional
        ``(H, W)``, at least 16 x 16.

    Returns
    -------
    (H, W, 3) float32 ndarray in [0, 1]
        Edges, flat areas and colour changes, so every stage of a painter
        (edge fields, stroke tracing, clipping, segmentation) has work.
    """
    h, w = (int(v) for v in shape)
    if h < 16 or w < 16:
        raise ValueError(f"shape must be at least (16, 16), got {shape!r}")
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float32)
    y, x = rows / (h - 1), cols / (w - 1)
    image = np.stack([0.2 + 0.6 * x, 0.3 + 0.4 * y, 0.8 - 0.5 * x * y], axis=-1)
    disc = (x - 0.35) ** 2 + (y - 0.45) ** 2 < 0.05
    image[disc] = (0.85, 0.25, 0.2)
    bar = (np.abs(x - 0.75) < 0.06) & (y > 0.2)
    image[bar] = (0.1, 0.15, 0.35)
    return np.clip(image, 0, 1).astype(np.float32)


def warm_up(*, painters=None, shape=(61, 83), progress=None):
    """Paint :func:`synthetic_photo` once with every painter and each of its presets.

    This compiles (on a fresh install) or loads (from numba's cache) every
    kernel those paintings use, in this process.  The layered painter also
    paints once with region labels and once ordered by salience, the studio's
    other common paths.

    Parameters
    ----------
    painters : iterable of str, optional
        Names of registered painters; every registered painter by default.
    shape : (int, int), optional
        ``(H, W)`` of the synthetic photo (small: the kernels' types do not
        depend on the size).
    progress : callable, optional
        ``progress(done, total, name)`` after each painting.

    Returns
    -------
    dict of str to float
        Seconds spent per painter.

    Raises
    ------
    StyleError
        For an unknown painter name.
    """
    from .registry import available_painters, get_painter

    specs = ([get_painter(name) for name in painters] if painters is not None
             else list(available_painters().values()))
    image = synthetic_photo(shape)
    regions = (np.arange(image.shape[1])[None, :] * 2 // image.shape[1]
               + np.zeros(image.shape[:2], np.int32)).astype(np.int32)
    jobs = []
    for spec in specs:
        presets = list(spec.presets) or [None]
        jobs.extend((spec, preset, {}) for preset in presets)
        if "regions" in spec.options:
            jobs.append((spec, spec.default_preset, {"regions": regions}))
        if "ordering" in spec.options:
            jobs.append((spec, spec.default_preset, {"ordering": "salience"}))
    seconds = {spec.name: 0.0 for spec in specs}
    for done, (spec, preset, options) in enumerate(jobs, 1):
        params = spec.make_params(preset=preset)
        short = {k: v for k, v in _SHORT.items() if k in params.to_dict()}
        t0 = time.perf_counter()
        spec.paint(image, spec.params.from_dict(short, base=params) if short else params,
                   seed=0, **options)
        seconds[spec.name] += time.perf_counter() - t0
        if progress is not None:
            progress(done, len(jobs), spec.name)
    return seconds
