"""Decorative tile mosaics after Hausner (2001), as Hertzmann's survey gives them.

1. **Features** (:func:`~painter.painters.mosaic.features.feature_map`):
   Canny edges of the photo, optionally with the borders of its regions.
2. **Orientation** (:func:`~painter.painters.mosaic.features.orientation_field`):
   the gradient direction of the distance transform of the features, so
   tiles line up along them.
3. **Tiling** (:func:`~painter.painters.mosaic.tiles.relax_tiles`): a
   jittered grid of centroids relaxed by Hausner's centroidal Voronoi
   iterations under the Manhattan metric of each tile's rotated frame, with
   feature pixels left out.
4. **Tiles** (:func:`~painter.painters.mosaic.tiles.tile_polygons`): square
   tiles of side ``tile_size`` turned to the field, cut so that no tile
   covers a feature and clipped so that at least ``grout_width`` of grout
   separates neighbours; each takes the mean colour of the photo under it.

Sizes (``tile_size``, ``grout_width``, ``edge_blur``) are given for a
painting of :data:`REFERENCE_SIZE` px on its longer side and scale with the
painting, so that a preview looks like the full painting (tiles are at
least :data:`MIN_TILE` px).  The result is a
:class:`~painter.strokes.shapeset.ShapeSet` of polygons over the grout
colour, rasterised by :func:`painter.render.shapes.render_shapes` and written
as SVG ``<polygon>`` elements.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...errors import StyleError
from ...imageio import check_image
from ...parameters import ParameterSet, param
from ...render.shapes import render_shapes, shape_coverage
from ...rng import check_random_state, check_seed
from ...strokes.shapeset import ShapeSet
from ..result import Painting, Progress
from .features import feature_map, orientation_field
from .tiles import initial_centres, relax_tiles, tile_polygons

__all__ = ["MosaicParams", "MosaicPlan", "mosaic", "plan_mosaic", "REFERENCE_SIZE", "MIN_TILE"]

#: Longer side (px) at which the sizes are given.
REFERENCE_SIZE = 512
#: Tiles are never smaller than this (px), however small the painting.
MIN_TILE = 2.0


@dataclass(frozen=True)
class MosaicParams(ParameterSet):
    """The mosaic painter's parameters (see the module docstring)."""

    kind = "mosaic parameter"

    tile_size: float = param(10.0, 3.0, 64.0, "tiles", "Tile size",
                             "Side of a square tile, in pixels of a 512-pixel painting "
                             "(scaled with the painting's size).", unit="px", scale="log",
                             ga=(6.0, 20.0))
    iterations: int = param(12, 0, 60, "tiles", "Iterations",
                            "Centroidal Voronoi iterations: more make the tiles line up "
                            "more evenly along the edges.", integer=True, ga=(4, 20))
    grout_width: float = param(1.5, 0.0, 8.0, "grout", "Grout width",
                               "Least gap between tiles, in pixels of a 512-pixel painting.",
                               unit="px", ga=(0.5, 3.0))
    grout_red: float = param(0.82, 0.0, 1.0, "grout", "Grout red",
                             "Red of the grout colour.", ga=(0.0, 1.0))
    grout_green: float = param(0.80, 0.0, 1.0, "grout", "Grout green",
                               "Green of the grout colour.", ga=(0.0, 1.0))
    grout_blue: float = param(0.76, 0.0, 1.0, "grout", "Grout blue",
                              "Blue of the grout colour.", ga=(0.0, 1.0))
    edges: float = param(0.5, 0.0, 1.0, "edges", "Edges",
                         "How much of the photo counts as edge that tiles follow and never "
                         "cross (Canny); 0 gives a plain grid of tiles.", ga=(0.1, 0.9))
    edge_blur: float = param(2.0, 0.5, 8.0, "edges", "Edge blur",
                             "Gaussian blur before edge detection, in pixels of a 512-pixel "
                             "painting: more keeps only the larger shapes.", unit="px",
                             ga=(1.0, 4.0))
    region_borders: int = param(0, 0, 1, "edges", "Region borders",
                                "on: the borders between the photo's colour regions "
                                "(Felzenszwalb) are edges too.", integer=True,
                                choices=("off", "on"))

    @property
    def grout_colour(self):
        """(r, g, b) of the grout."""
        return (self.grout_red, self.grout_green, self.grout_blue)


@dataclass(frozen=True)
class MosaicPlan:
    """A mosaic before colouring: where the tiles are and why.

    Attributes
    ----------
    features : (H, W) bool ndarray
        Edge (and region-border) pixels no tile covers.
    angle : (H, W) float32 ndarray
        The orientation field, radians.
    centres : (N, 2) float64 ndarray
        Relaxed centroids ``x, y`` of the tiles kept.
    angles : (N,) float64 ndarray
        Each tile's orientation, radians in ``[-π/4, π/4)``.
    points, offsets : ndarray
        The tiles' polygons (see :func:`tile_polygons`).
    displacement : (iterations,) float64 ndarray
        Mean move of the centroids at each iteration.
    tile, grout : float
        Tile side and grout width in pixels of this painting.
    """

    features: np.ndarray
    angle: np.ndarray
    centres: np.ndarray
    angles: np.ndarray
    points: np.ndarray
    offsets: np.ndarray
    displacement: np.ndarray
    tile: float
    grout: float


def _check(image, params):
    image = check_image(image)
    params = MosaicParams() if params is None else params
    if not isinstance(params, MosaicParams):
        raise StyleError(f"params must be MosaicParams, got {type(params).__name__}",
                         field="params")
    return image, params


def plan_mosaic(image, params=None, *, seed, progress=None):
    """Features, orientation field, relaxed centroids and tile outlines.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    params : MosaicParams, optional
    seed : int
        The jitter of the starting grid.
    progress : callable, optional
        ``progress(stage)`` after each step (a :class:`Progress`).

    Returns
    -------
    MosaicPlan
    """
    image, params = _check(image, params)
    seed = check_seed(seed)
    report = progress if progress is not None else (lambda stage, advance=1: None)
    h, w = image.shape[:2]
    s = max(h, w) / REFERENCE_SIZE
    tile = max(params.tile_size * s, MIN_TILE)
    grout = params.grout_width * s
    pitch = tile + grout
    features = feature_map(image, sigma=params.edge_blur * s, edges=params.edges,
                           region_borders=bool(params.region_borders))
    angle, _ = orientation_field(features, smoothing=0.5 * pitch)
    report("features")
    rng = check_random_state(seed)
    start = initial_centres((h, w), pitch, features, rng)
    centres, angles, _, moves = relax_tiles(start, angle, features, pitch=pitch,
                                            iterations=params.iterations,
                                            progress=lambda i: report("tiling"))
    points, offsets, kept = tile_polygons(centres, angles, features, tile=tile, grout=grout)
    report("tiles")
    return MosaicPlan(features, angle, centres[kept], angles[kept], points, offsets, moves,
                      tile, grout)


def mosaic(image, params=None, *, seed, progress=None):
    """Paint ``image`` as a mosaic of square tiles.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1]; not modified.
    params : MosaicParams, optional
    seed : int
        The same seed and inputs give the same bytes.
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it cancels.

    Returns
    -------
    Painting
        ``shapes`` the tiles (polygons over the grout colour), no strokes.
    """
    t0 = time.perf_counter()
    image, params = _check(image, params)
    report = Progress(progress, params.iterations + 3)
    report("features", 0)
    plan = plan_mosaic(image, params, seed=seed, progress=report)
    t1 = time.perf_counter()
    h, w = image.shape[:2]
    grout = params.grout_colour
    n = len(plan.offsets) - 1
    outline = ShapeSet.polygons(plan.points, plan.offsets, np.zeros(4), width=w, height=h,
                                background=grout)
    # Each tile's colour: the mean of the photo under it (its centre's pixel
    # for a sliver that covers no pixel centre).
    owner = shape_coverage(outline).ravel()
    under = owner >= 0
    count = np.bincount(owner[under], minlength=n).astype(np.float64)
    flat = image.reshape(-1, 3).astype(np.float64)
    sums = np.column_stack([np.bincount(owner[under], flat[under, k], minlength=n)
                            for k in range(3)])
    cx = np.clip(np.rint(plan.centres[:, 0]).astype(np.int64), 0, w - 1)
    cy = np.clip(np.rint(plan.centres[:, 1]).astype(np.int64), 0, h - 1)
    colour = np.where(count[:, None] > 0, sums / np.maximum(count, 1)[:, None],
                      image[cy, cx].astype(np.float64))
    fill = np.column_stack([np.clip(colour, 0.0, 1.0), np.ones(n)])
    shapes = ShapeSet.polygons(plan.points, plan.offsets, fill, width=w, height=h,
                               background=grout)
    canvas = render_shapes(shapes)
    report("render")
    t2 = time.perf_counter()
    return Painting(canvas=canvas, unlit=canvas, height=None, strokes=None, shapes=shapes,
                    timings={"tiling": t1 - t0, "render": t2 - t1, "total": t2 - t0},
                    style=params, seed=check_seed(seed), ordering=None)
