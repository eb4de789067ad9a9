"""Stippling: dots placed by Lloyd's method or Secord's weighted Voronoi stippling.

The density ``kappa(p)`` is the photo's darkness, ``(1 - Y(p))^gamma`` with
``Y`` the Rec. 601 luminance (Secord's ``kappa = 1 - T/m`` at ``gamma = 1``; a
larger ``gamma`` keeps the mid-tones lighter and the contrast higher), or any
map given as the ``density`` option in its place (e.g. a salience map), shaped by
the same ``gamma``.  The points are placed by
:func:`~painter.painters.stippling.voronoi.stipple_points`:

* ``secord`` (Secord 2002): rejection-sampled start, centroids weighted by
  the density (squared, so that the dots' density is ``kappa``: see
  :mod:`~painter.painters.stippling.voronoi`); the tone comes from the dots'
  spacing.
* ``lloyd`` (Lloyd's method, as Deussen et al. 2000 use it): a uniform
  start and plain centroids, so the dots are evenly spaced; the tone then
  comes from the dots' sizes (``size_variation`` 1; dots too small to see, in
  white parts, are left out).

Each dot is a disc of radius ``dot_radius`` (given for a painting of
:data:`REFERENCE_SIZE` px on its longer side and scaled with the painting, so
that a preview and the full painting look alike), times
``(1 - v) + v sqrt(m_i / max kappa)`` where ``v`` is ``size_variation`` and
``m_i`` the mean density over the dot's Voronoi cell: at ``v = 1`` a dot's
area follows the darkness under it.  Dots smaller than :data:`MIN_DOT_RADIUS`
are left out.  Dots are ink (black) or the photo's colour at the dot, on
white paper.  The result is a :class:`~painter.strokes.shapeset.ShapeSet` of
circles, rasterised by :func:`painter.render.shapes.render_shapes` and written
as SVG ``<circle>`` elements.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...errors import StyleError
from ...fields.gradients import blur, luminance
from ...imageio import check_image
from ...parameters import ParameterSet, param
from ...render.shapes import render_shapes
from ...rng import check_random_state, check_seed
from ...strokes.shapeset import ShapeSet
from ..result import Painting, Progress
from .voronoi import stipple_points

__all__ = ["StipplingParams", "stipple", "stipple_density", "check_density", "METHODS",
           "REFERENCE_SIZE", "MIN_DOT_RADIUS", "PAPER", "INK"]

METHODS = ("secord", "lloyd")
#: Longer side (px) at which ``dot_radius`` is given.
REFERENCE_SIZE = 512
#: Dots with a smaller radius (px) are not drawn.
MIN_DOT_RADIUS = 0.1
PAPER = (1.0, 1.0, 1.0)
INK = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class StipplingParams(ParameterSet):
    """The stippling painter's parameters (see the module docstring)."""

    kind = "stippling parameter"

    method: int = param(0, 0, 1, "placement", "Method",
                        "secord: Secord's weighted Voronoi stippling, dense where the photo "
                        "is dark; lloyd: Lloyd's method, evenly spaced dots whose sizes give "
                        "the tone.", integer=True, choices=METHODS)
    dots: int = param(8000, 10, 100000, "placement", "Dots",
                      "How many stipples (fewer on a very small canvas: at most one per "
                      "4 pixels of the working grid).", integer=True, scale="log",
                      ga=(800, 8000))
    iterations: int = param(25, 0, 200, "placement", "Iterations",
                            "Most Lloyd iterations: more spread the dots more evenly (each "
                            "costs a Voronoi labelling); they stop once the dots barely "
                            "move.", integer=True, ga=(5, 30))
    gamma: float = param(1.0, 0.2, 5.0, "tone", "Gamma",
                         "Density is darkness to this power: above 1 lightens the "
                         "mid-tones and raises the contrast, below 1 darkens them.",
                         scale="log", ga=(0.5, 2.5))
    dot_radius: float = param(1.4, 0.2, 12.0, "dots", "Dot radius",
                              "Radius of a dot in pixels of a 512-pixel painting (scaled "
                              "with the painting's size).", unit="px", scale="log",
                              ga=(0.6, 3.0))
    size_variation: float = param(0.0, 0.0, 1.0, "dots", "Size by density",
                                  "0: every dot the same size; 1: a dot's area follows the "
                                  "density under it.", ga=(0.0, 1.0))
    colour: int = param(0, 0, 1, "dots", "Colour",
                        "ink: black dots; photo: each dot takes the photo's colour.",
                        integer=True, choices=("ink", "photo"))


def check_density(density, shape):
    """Validate a density map for an image of ``shape`` (H, W).

    Returns
    -------
    (H, W) float64 ndarray
        A copy, values in [0, 1].

    Raises
    ------
    StyleError
        (field ``density``) for a map of another shape, not of numbers, with
        a non-finite value or one outside [0, 1].
    """
    if not isinstance(density, np.ndarray):
        raise StyleError(f"density must be a numpy array, got {type(density).__name__}",
                         field="density")
    if density.shape != tuple(shape):
        raise StyleError(f"density must have the image's shape {tuple(shape)}, got "
                         f"{density.shape}", field="density")
    if density.dtype.kind not in "fiub":
        raise StyleError(f"density must hold numbers, got dtype {density.dtype}",
                         field="density")
    out = density.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise StyleError("density must be finite everywhere", field="density")
    if out.size and (out.min() < 0 or out.max() > 1):
        raise StyleError(f"density must lie in [0, 1], got values in [{out.min():g}, "
                         f"{out.max():g}]", field="density")
    return out


def stipple_density(image, *, gamma=1.0, density=None):
    """The density ``kappa`` the dots follow: darkness (or ``density``) to ``gamma``.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    gamma : float, keyword-only
    density : (H, W) ndarray, optional, keyword-only
        In [0, 1]; replaces the darkness ``1 - Y``.

    Returns
    -------
    (H, W) float64 ndarray in [0, 1]
    """
    image = check_image(image)
    if density is None:
        base = 1.0 - np.clip(luminance(image).astype(np.float64), 0.0, 1.0)
    else:
        base = check_density(density, image.shape[:2])
    return base ** float(gamma)


def stipple(image, params=None, *, seed, progress=None, density=None):
    """Stipple ``image``.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1]; not modified.
    params : StipplingParams, optional
    seed : int
        The initial sample; the same seed and inputs give the same bytes.
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it cancels.
    density : (H, W) ndarray, optional
        A map in [0, 1] the dots follow instead of the darkness (a salience
        map, say): the registry option ``density``.

    Returns
    -------
    Painting
        ``shapes`` the dots (a :class:`ShapeSet` of circles on white), no
        strokes, no height map.
    """
    t0 = time.perf_counter()
    image = check_image(image)
    params = StipplingParams() if params is None else params
    if not isinstance(params, StipplingParams):
        raise StyleError(f"params must be StipplingParams, got {type(params).__name__}",
                         field="params")
    seed = check_seed(seed)
    h, w = image.shape[:2]
    report = Progress(progress, params.iterations + 3)
    report("density", 0)
    kappa = stipple_density(image, gamma=params.gamma, density=density)
    report("density")
    t1 = time.perf_counter()
    rng = check_random_state(seed)
    layout = stipple_points(kappa, params.dots, weighted=METHODS[params.method] == "secord",
                            iterations=params.iterations, rng=rng,
                            progress=lambda i: report("relaxation"))
    report("relaxation", params.iterations - len(layout.displacement))   # converged early
    t2 = time.perf_counter()
    top = float(kappa.max()) if kappa.size else 0.0
    v = params.size_variation
    tone = np.sqrt(np.clip(layout.cell_density / top, 0.0, 1.0)) if top > 0 else \
        np.zeros(len(layout.points), np.float32)
    radius = params.dot_radius * max(h, w) / REFERENCE_SIZE * ((1.0 - v) + v * tone)
    keep = radius >= MIN_DOT_RADIUS
    points = layout.points[keep]
    if params.colour == 1:
        smooth = blur(image, 0.7)
        c = np.clip(np.rint(points[:, 0]).astype(np.int64), 0, w - 1)
        r = np.clip(np.rint(points[:, 1]).astype(np.int64), 0, h - 1)
        fill = np.column_stack([smooth[r, c], np.ones(len(points), np.float32)])
    else:
        fill = np.array([*INK, 1.0], np.float32)
    shapes = ShapeSet.circles(points, radius[keep], fill, width=w, height=h, background=PAPER)
    report("render")
    canvas = render_shapes(shapes)
    report("render")
    t3 = time.perf_counter()
    return Painting(canvas=canvas, unlit=canvas, height=None, strokes=None, shapes=shapes,
                    timings={"density": t1 - t0, "relaxation": t2 - t1, "render": t3 - t2,
                             "total": t3 - t0},
                    style=params, seed=seed, ordering=None)
