"""The oil-style painter of seed 004: maps, strokes, mixing, hole filling.

:func:`paint_oil` runs the whole method on a photo at its own size:

1. the edge image ``B``, the partition and the complexity map ``C`` (§3,
   :mod:`.maps`);
2. the point map: ``round(|B| / k)`` stroke positions spread over the
   rectangles in proportion to ``C`` (§3);
3. the orientation map from the 56 directional templates (§4,
   :mod:`.orientation`);
4. one stroke per point (§5, :func:`plan_strokes`): a *background* stroke
   where the point is off the edges, of width and height
   ``ceil(rand L) + 5`` each with ``L = k max(W, H) (1 - C) / 100``, and an
   *edge* stroke on the edges, of length ``ceil(rand l) + 5`` with
   ``l = k min(W, H) (1 - C) / 200`` and width ``max(2, round(length /
   aspect))`` (5 : 1); the colour is the photo's at the point, the angle the
   orientation map's, the density per kind (0.5 and 0.7);
5. the strokes stamped and mixed, background strokes first, each kind in a
   random order (:mod:`.stamping`): at most ``max_colours`` colours are
   averaged in a pixel, edge strokes overlay the background;
6. hole filling: a pixel no stroke reached takes the photo's colour, blurred
   for an abstraction above 10 (Gaussian sigma ``fill_blur`` percent of the
   long side times ``(k - 10) / 10``), as §3 advises.

The result's strokes (:class:`~painter.strokes.strokeset.StrokeSet`, layer 0
background, 1 edge, in stamping order) are each stroke's rectangle as a
straight brush line: along its longer side, as wide as its shorter side, in
its own colour, its ``texture`` the seed of its mask.  The SVG draws them on
the hole-filling colours averaged over blocks of about 1/75 of the long side
(the result's ``ground``: vector-sized, where the raster fills its holes
pixel by pixel); it shows the strokes' shapes and colours, not their dots,
grooves or shading.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cv2
import numpy as np

from ...errors import StyleError
from ...fields.gradients import blur
from ...imageio import check_image
from ...rng import check_random_state, check_seed
from ...strokes.strokeset import StrokeSet
from ..result import Painting, Progress
from .maps import complexity_map, edge_map, partition, point_map
from .orientation import edge_orientations, orientation_map
from .params import OilParams
from .stamping import compose, stamp_strokes

__all__ = ["OilMaps", "OilStrokes", "analyse", "plan_strokes", "fill_colours", "paint_oil",
           "BACKGROUND", "EDGE"]

#: Stroke kinds (the StrokeSet's layers).
BACKGROUND, EDGE = 0, 1
#: Blocks of the SVG ground per long side.
_GROUND_BLOCKS = 75


@dataclass(frozen=True)
class OilMaps:
    """What §3-4 compute from the photo.

    Attributes
    ----------
    edges : (H, W) bool ndarray
        ``B``, the thickened Canny edges.
    parts : Partition
        The rectangles of the complexity map.
    complexity : (rows, cols) float64 ndarray
        ``C(i, j)``, edge fraction per rectangle.
    points : (N, 2) int64 ndarray
        The point map, ``(x, y)``.
    per_cell : (rows, cols) int64 ndarray
        Points per rectangle.
    orientation : (H, W) float32 ndarray
        Degrees in [0, 180), 0 vertical, clockwise.
    """

    edges: np.ndarray
    parts: object
    complexity: np.ndarray
    points: np.ndarray
    per_cell: np.ndarray
    orientation: np.ndarray


@dataclass(frozen=True)
class OilStrokes:
    """Every stroke of a painting, in stamping order (arrays of length N).

    ``x, y`` (float64 centres), ``angle`` (degrees), ``width`` (across) and
    ``height`` (along; int64), ``colour`` ((N, 3) float32), ``density``,
    ``kind`` (:data:`BACKGROUND` or :data:`EDGE`) and ``seed`` (uint32).
    """

    x: np.ndarray
    y: np.ndarray
    angle: np.ndarray
    width: np.ndarray
    height: np.ndarray
    colour: np.ndarray
    density: np.ndarray
    kind: np.ndarray
    seed: np.ndarray

    def __len__(self):
        return len(self.x)

    def to_strokeset(self, shape):
        """The strokes as straight brush lines (see the module docstring)."""
        h, w = shape
        n = len(self)
        if n == 0:
            return StrokeSet.empty(width=w, height=h)
        t = np.radians(self.angle)
        along = np.stack([np.sin(t), -np.cos(t)], axis=1)
        across = np.stack([np.cos(t), np.sin(t)], axis=1)
        tall = self.height >= self.width
        axis = np.where(tall[:, None], along, across)
        long_side = np.maximum(self.height, self.width).astype(np.float64)
        short_side = np.minimum(self.height, self.width).astype(np.float64)
        half = (0.5 * (long_side - short_side))[:, None] * axis
        centre = np.stack([self.x, self.y], axis=1)
        points = np.stack([centre - half, centre + half], axis=1).reshape(-1, 2)
        colour = np.concatenate([self.colour, np.ones((n, 1), np.float32)], axis=1)
        return StrokeSet(points, np.arange(0, 2 * n + 1, 2), 0.5 * short_side, colour,
                         self.kind, self.seed, width=w, height=h)


def _check_params(params):
    if not isinstance(params, OilParams):
        raise StyleError(f"params must be OilParams, got {type(params).__name__}",
                         field="params")
    return params


def analyse(image, params=None, *, seed=0):
    """Edges, complexity, point and orientation maps of a photo (§3-4).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].  Not modified.
    params : OilParams, optional
    seed : int or numpy.random.Generator
        Places the points inside their rectangles.

    Returns
    -------
    OilMaps

    Raises
    ------
    StyleError
        If the partition asks for more rectangles than the image has pixels
        (naming ``cells``).
    """
    image = check_image(image)
    params = _check_params(OilParams() if params is None else params)
    rng = check_random_state(seed, name="seed")
    edges = edge_map(image, sigma=params.edge_sigma, threshold=params.edge_threshold,
                     thickness=params.edge_thickness)
    parts = partition(edges.shape, params.cells)
    complexity = complexity_map(edges, parts)
    points, per_cell = point_map(edges, complexity, parts, params.k, rng)
    orientation = orientation_map(edges, edge_orientations(edges))
    return OilMaps(edges=edges, parts=parts, complexity=complexity, points=points,
                   per_cell=per_cell, orientation=orientation)


def plan_strokes(image, maps, params, *, seed=0):
    """One stroke per point of the point map (§5.1, §5.2).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    maps : OilMaps
    params : OilParams
    seed : int or numpy.random.Generator

    Returns
    -------
    OilStrokes
        Background strokes first, then edge strokes, each in a random order.
    """
    image = check_image(image)
    rng = check_random_state(seed, name="seed")
    h, w = image.shape[:2]
    px, py = maps.points[:, 0], maps.points[:, 1]
    n = len(px)
    i, j = maps.parts.cell_of(px, py)
    c = maps.complexity[i, j]
    on_edge = maps.edges[py, px]
    k = params.k
    u = rng.random((n, 2))
    big = k * max(w, h) * (1.0 - c) / 100.0
    small = k * min(w, h) * (1.0 - c) / 200.0
    bg_w = np.ceil(u[:, 0] * big).astype(np.int64) + 5
    bg_h = np.ceil(u[:, 1] * big).astype(np.int64) + 5
    edge_h = np.ceil(u[:, 1] * small).astype(np.int64) + 5
    edge_w = np.maximum(2, np.rint(edge_h / params.edge_aspect)).astype(np.int64)
    width = np.where(on_edge, edge_w, bg_w)
    height = np.where(on_edge, edge_h, bg_h)
    density = np.where(on_edge, params.edge_density, params.background_density)
    seeds = rng.integers(0, 2 ** 32, n, dtype=np.uint64).astype(np.uint32)
    order = np.concatenate([rng.permutation(np.flatnonzero(~on_edge)),
                            rng.permutation(np.flatnonzero(on_edge))])
    return OilStrokes(x=px[order].astype(np.float64), y=py[order].astype(np.float64),
                      angle=maps.orientation[py, px][order].astype(np.float64),
                      width=width[order], height=height[order],
                      colour=image[py, px][order].astype(np.float32),
                      density=density[order].astype(np.float64),
                      kind=np.where(on_edge, EDGE, BACKGROUND)[order].astype(np.int64),
                      seed=seeds[order])


def fill_colours(image, params):
    """The hole-filling colours: the photo, blurred for ``k > 10`` (§3).

    Returns
    -------
    (H, W, 3) float32 ndarray
    """
    image = check_image(image)
    sigma = params.fill_blur / 100.0 * max(image.shape[:2]) * max(0.0, params.k - 10.0) / 10.0
    return blur(image, sigma) if sigma > 0 else image.copy()


def _block_ground(fill):
    """``fill`` averaged over square blocks (the SVG's background)."""
    h, w = fill.shape[:2]
    block = max(4, math.ceil(max(h, w) / _GROUND_BLOCKS))
    small = cv2.resize(fill, (max(1, -(-w // block)), max(1, -(-h // block))),
                       interpolation=cv2.INTER_AREA)
    big = np.repeat(np.repeat(small, block, axis=0), block, axis=1)[:h, :w]
    return np.clip(np.rint(big * 255.0) / 255.0, 0.0, 1.0).astype(np.float32)


def paint_oil(image, params=None, *, seed=0, progress=None):
    """Paint ``image`` in the oil style of seed 004.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1], indexed ``[row, col]``.  Not modified.
    params : OilParams, optional
        Default: the paper's (``k = 10``).
    seed : int
        Every random choice; the same seed and inputs give the same bytes.
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it cancels.

    Returns
    -------
    Painting
        ``canvas`` (and ``unlit``, the same: the shading is the strokes'
        own), ``strokes`` (:meth:`OilStrokes.to_strokeset`), ``ground`` (the
        SVG's background), ``timings`` per stage (``maps``, ``strokes``,
        ``render``, ``total``), and ``maps`` (:class:`OilMaps`),
        ``stroke_data`` (:class:`OilStrokes`) and ``colour_counts``
        ((2, H, W) uint8, colours mixed per pixel by background and edge
        strokes).

    Raises
    ------
    StyleError
        For parameters that do not fit the image (a partition of more
        rectangles than pixels, naming ``cells``).
    PaintingCancelled
        If ``progress`` raised.
    """
    t0 = time.perf_counter()
    image = check_image(image)
    params = _check_params(OilParams() if params is None else params)
    seed = check_seed(seed)
    report = Progress(progress, 3)
    report("maps", 0)
    streams = np.random.SeedSequence(seed).spawn(2)
    maps = analyse(image, params, seed=np.random.default_rng(streams[0]))
    t1 = time.perf_counter()
    report("strokes")
    strokes = plan_strokes(image, maps, params, seed=np.random.default_rng(streams[1]))
    t2 = time.perf_counter()
    report("render")
    sums, counts = stamp_strokes(image.shape[:2], strokes.x, strokes.y,
                                 np.radians(strokes.angle), strokes.width, strokes.height,
                                 strokes.colour, strokes.density, strokes.kind,
                                 strokes.seed.astype(np.uint64), int(params.max_colours),
                                 float(params.shading))
    fill = fill_colours(image, params)
    canvas = compose(sums, counts, fill)
    t3 = time.perf_counter()
    report("done")
    stroke_set = strokes.to_strokeset(image.shape[:2])
    result = Painting(canvas=canvas, unlit=canvas, height=None, strokes=stroke_set,
                      timings={"maps": t1 - t0, "strokes": t2 - t1, "render": t3 - t2,
                               "total": time.perf_counter() - t0},
                      style=params, seed=seed, ordering=None, ground=_block_ground(fill))
    result.maps = maps
    result.stroke_data = strokes
    result.colour_counts = counts
    return result
