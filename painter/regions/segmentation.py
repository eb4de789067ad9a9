"""Automatic segmentation into regions of homogeneous colour.

Three methods, each with one ``granularity`` control in [0, 1] (0 = coarse,
few regions; 1 = fine, many regions), all returning a
:class:`~painter.regions.maps.RegionMap`:

``mean_shift``
    EDISON-like (Comaniciu & Meer 2002): ``cv2.pyrMeanShiftFiltering`` of the
    8-bit CIE Lab image, then connected components of the filtered image
    (4-neighbours whose filtered colours differ by less than half the colour
    radius are joined, with a union-find), then every region smaller than a
    minimum area is merged into its adjacent region of most similar mean
    colour, in rounds, until none is left.
``slic``
    scikit-image SLIC superpixels in Lab, then adjacent superpixels whose mean
    colours differ by less than a fusion threshold are joined (so a flat area
    becomes one region instead of a grid of cells).
``felzenszwalb``
    The graph-based segmentation of Felzenszwalb & Huttenlocher (2004),
    OpenCV's implementation, with its minimum component size; the 1-2 px
    seams that its pre-smoothing leaves along sharp edges are merged into
    their most similar neighbour.

Granularity mappings (``g`` in [0, 1]; ``N`` = pixels of the working image):

============  ================================================================
mean_shift    spatial radius ``round(6 - 3 g)`` px (6 .. 3); colour radius
              ``24 (9/24)^g`` in 8-bit Lab units (24 .. 9; L* is scaled by
              2.55); minimum region area ``max(4, N / (100 * 250^g))`` px
              (N/100 .. N/25000)
slic          ``n_segments = round(4 * 500^g)`` (4 .. 2000); compactness 10 in
              Lab units; fusion threshold ``10 (1/6)^g`` Lab units (10 .. 1.7)
felzenszwalb  ``scale = 1600 (1/100)^g`` (the paper's k for 0..255 colours,
              1600 .. 16); ``sigma = 0.8``; ``min_size = max(4, N / (50 *
              300^g))`` px (N/50 .. N/15000)
============  ================================================================

Every mapping is monotone (radii, thresholds, scales and minimum areas
decrease with ``g``, SLIC's segment count increases), so the number of regions
grows with the granularity: on photographs the counts at g = 0, 0.1, ..., 1
are non-decreasing.  It is a property of the mappings, not a theorem about
the algorithms: between two very close granularities (0.025 apart) a count
can occasionally drop by one to three regions.

:func:`segment` runs a method on a copy downscaled so that its longest side is
at most ``max_size`` and scales the labels back to the full size with
nearest-neighbour lookup.  Region ids follow the regions' first appearance in
raster order and regions are named ``"region 1"``, ``"region 2"``, ...
Outputs depend only on the inputs (no randomness).
"""

from __future__ import annotations

import math
import numbers

import cv2
import numba
import numpy as np
from skimage.segmentation import slic as _sk_slic

from ..imageio import check_image, resize_to_max, to_float, to_uint8
from .maps import MAX_REGIONS, RegionError, RegionMap, _default_regions

__all__ = ["segment", "mean_shift", "slic", "felzenszwalb", "METHODS",
           "mean_shift_parameters", "slic_parameters", "felzenszwalb_parameters"]

#: Names accepted by :func:`segment`'s ``method``.
METHODS = ("mean_shift", "slic", "felzenszwalb")

_PYRAMID_PAD = 4  # px of reflected border around the mean-shift pyramid


# -- argument checks ---------------------------------------------------------

def _check_granularity(granularity):
    if (isinstance(granularity, bool) or not isinstance(granularity, numbers.Real)
            or not math.isfinite(granularity) or not 0.0 <= granularity <= 1.0):
        raise RegionError(f"granularity must be a number in [0, 1], got {granularity!r}")
    return float(granularity)


def _lab8(image):
    """8-bit CIE Lab (L scaled to 0..255, a and b offset by 128)."""
    return cv2.cvtColor(to_uint8(image), cv2.COLOR_RGB2Lab)


# -- parameter mappings -------------------------------------------------------

def mean_shift_parameters(granularity, pixels):
    """Mean-shift parameters for a granularity and a working-image size.

    Parameters
    ----------
    granularity : float in [0, 1]
        0 = coarse, 1 = fine.
    pixels : int
        Pixel count of the image the method runs on.

    Returns
    -------
    params : dict
        ``spatial_radius`` (int, px), ``color_radius`` (float, 8-bit Lab
        units), ``min_area`` (int, px).
    """
    g = _check_granularity(granularity)
    return {"spatial_radius": int(round(6.0 - 3.0 * g)),
            "color_radius": 24.0 * (9.0 / 24.0) ** g,
            "min_area": max(4, int(round(pixels / (100.0 * 250.0 ** g))))}


def slic_parameters(granularity, pixels):
    """SLIC parameters for a granularity and a working-image size.

    Parameters
    ----------
    granularity : float in [0, 1]
        0 = coarse, 1 = fine.
    pixels : int
        Pixel count of the image the method runs on.

    Returns
    -------
    params : dict
        ``n_segments`` (int, at most ``pixels``), ``compactness`` (float, Lab
        units), ``fuse`` (float, Lab units: neighbours closer than this are
        joined).
    """
    g = _check_granularity(granularity)
    return {"n_segments": max(1, min(int(round(4.0 * 500.0 ** g)), int(pixels))),
            "compactness": 10.0,
            "fuse": 10.0 * (1.0 / 6.0) ** g}


def felzenszwalb_parameters(granularity, pixels):
    """Felzenszwalb-Huttenlocher parameters for a granularity and a working-image size.

    Parameters
    ----------
    granularity : float in [0, 1]
        0 = coarse, 1 = fine.
    pixels : int
        Pixel count of the image the method runs on.

    Returns
    -------
    params : dict
        ``scale`` (float, k for colours in 0..255), ``sigma`` (float, px),
        ``min_size`` (int, px).
    """
    g = _check_granularity(granularity)
    return {"scale": 1600.0 * (1.0 / 100.0) ** g,
            "sigma": 0.8,
            "min_size": max(4, int(round(pixels / (50.0 * 300.0 ** g))))}


# -- label helpers (numba) ---------------------------------------------------

@numba.njit(cache=True, nogil=True)
def _find(parent, i):
    root = i
    while parent[root] != root:
        root = parent[root]
    while parent[i] != root:
        nxt = parent[i]
        parent[i] = root
        i = nxt
    return root


@numba.njit(cache=True, nogil=True)
def _union(parent, a, b):
    ra = _find(parent, a)
    rb = _find(parent, b)
    if ra < rb:
        parent[rb] = ra
    elif rb < ra:
        parent[ra] = rb


@numba.njit(cache=True, nogil=True)
def _link_similar(colors, threshold2):
    """Connected components of 4-neighbours closer than sqrt(threshold2).

    Returns int32 labels numbered in order of first appearance (raster order)
    and their count.
    """
    height, width, channels = colors.shape
    parent = np.arange(height * width)
    for y in range(height):
        for x in range(width):
            i = y * width + x
            if x + 1 < width:
                d = 0.0
                for c in range(channels):
                    t = float(colors[y, x, c]) - float(colors[y, x + 1, c])
                    d += t * t
                if d < threshold2:
                    _union(parent, i, i + 1)
            if y + 1 < height:
                d = 0.0
                for c in range(channels):
                    t = float(colors[y, x, c]) - float(colors[y + 1, x, c])
                    d += t * t
                if d < threshold2:
                    _union(parent, i, i + width)
    labels = np.empty((height, width), dtype=np.int32)
    remap = np.full(height * width, -1, dtype=np.int32)
    count = 0
    for y in range(height):
        for x in range(width):
            root = _find(parent, y * width + x)
            if remap[root] < 0:
                remap[root] = count
                count += 1
            labels[y, x] = remap[root]
    return labels, count


@numba.njit(cache=True, nogil=True)
def _relabel_first_appearance(labels, count):
    """Renumber labels ``0 .. count-1`` in order of first appearance."""
    height, width = labels.shape
    remap = np.full(count, -1, dtype=np.int32)
    out = np.empty((height, width), dtype=np.int32)
    n = 0
    for y in range(height):
        for x in range(width):
            v = labels[y, x]
            if remap[v] < 0:
                remap[v] = n
                n += 1
            out[y, x] = remap[v]
    return out, n


@numba.njit(cache=True, nogil=True)
def _pixel_edges(labels, count):
    """Sorted unique keys ``a * count + b`` (``a < b``) of 4-adjacent labels."""
    height, width = labels.shape
    n = 0
    keys = np.empty(2 * height * width, dtype=np.int64)
    for y in range(height):
        for x in range(width):
            a = np.int64(labels[y, x])
            if x + 1 < width:
                b = np.int64(labels[y, x + 1])
                if a != b:
                    keys[n] = min(a, b) * count + max(a, b)
                    n += 1
            if y + 1 < height:
                b = np.int64(labels[y + 1, x])
                if a != b:
                    keys[n] = min(a, b) * count + max(a, b)
                    n += 1
    return np.unique(keys[:n])


@numba.njit(cache=True, nogil=True)
def _absorb_small_rounds(labels, colors, count, min_area, forced):
    """Merge every region under ``min_area`` pixels into its most similar neighbour.

    Rounds on the region adjacency graph: at the start of a round every
    region still under the limit (or ``forced``) picks the adjacent region
    whose mean colour is nearest (ties: the lower id); then all picks are
    merged (union-find, statistics summed at the roots; a merged region stays
    forced only if both parts were).  Every round removes regions, so this
    ends; it stops when no region is under the limit or only one is left.

    Returns labels numbered ``0 .. n-1`` in raster order of first appearance
    and ``n``.
    """
    channels = colors.shape[2]
    area, sums = _region_sums(labels, colors, count)
    keys = _pixel_edges(labels, np.int64(count))
    edges_a = keys // count
    edges_b = keys % count
    parent = np.arange(count)
    forced = forced.copy()
    best = np.empty(count, dtype=np.int64)
    best_d = np.empty(count, dtype=np.float64)
    alive = count
    while alive > 1:
        best[:] = -1
        best_d[:] = np.inf
        for e in range(edges_a.shape[0]):
            ra = _find(parent, edges_a[e])
            rb = _find(parent, edges_b[e])
            if ra == rb:
                continue
            small_a = area[ra] < min_area or forced[ra]
            small_b = area[rb] < min_area or forced[rb]
            if not (small_a or small_b):
                continue
            d = 0.0
            for c in range(channels):
                t = sums[ra, c] / area[ra] - sums[rb, c] / area[rb]
                d += t * t
            if small_a and (d < best_d[ra] or (d == best_d[ra] and rb < best[ra])):
                best_d[ra] = d
                best[ra] = rb
            if small_b and (d < best_d[rb] or (d == best_d[rb] and ra < best[rb])):
                best_d[rb] = d
                best[rb] = ra
        merged = 0
        for r in range(count):
            if best[r] < 0:
                continue
            ra = _find(parent, r)
            rb = _find(parent, best[r])
            if ra == rb:
                continue
            root, other = min(ra, rb), max(ra, rb)
            parent[other] = root
            forced[root] = forced[root] and forced[other]
            area[root] += area[other]
            for c in range(channels):
                sums[root, c] += sums[other, c]
            merged += 1
        if merged == 0:
            break
        alive -= merged
    return _relabel_roots(labels, parent)


@numba.njit(cache=True, nogil=True)
def _slivers(labels, count):
    """Regions without an interior pixel (one whose 4-neighbours share its label).

    Such regions are at most about 2 px thick everywhere: the seams that
    smoothing leaves along a sharp edge.  Outside the image counts as the
    same label.
    """
    height, width = labels.shape
    interior = np.zeros(count, dtype=np.int64)
    for y in range(height):
        for x in range(width):
            v = labels[y, x]
            if x > 0 and labels[y, x - 1] != v:
                continue
            if x + 1 < width and labels[y, x + 1] != v:
                continue
            if y > 0 and labels[y - 1, x] != v:
                continue
            if y + 1 < height and labels[y + 1, x] != v:
                continue
            interior[v] += 1
    return interior == 0


@numba.njit(cache=True, nogil=True)
def _region_sums(labels, colors, count):
    """Pixel count and colour sums of every label."""
    height, width, channels = colors.shape
    area = np.zeros(count, dtype=np.float64)
    sums = np.zeros((count, channels), dtype=np.float64)
    for y in range(height):
        for x in range(width):
            r = labels[y, x]
            area[r] += 1.0
            for c in range(channels):
                sums[r, c] += colors[y, x, c]
    return area, sums


@numba.njit(cache=True, nogil=True)
def _relabel_roots(labels, parent):
    """Label every pixel by its union-find root, numbered in raster order."""
    height, width = labels.shape
    out = np.empty((height, width), dtype=np.int32)
    remap = np.full(parent.shape[0], -1, dtype=np.int32)
    n = 0
    for y in range(height):
        for x in range(width):
            root = _find(parent, labels[y, x])
            if remap[root] < 0:
                remap[root] = n
                n += 1
            out[y, x] = remap[root]
    return out, n


@numba.njit(cache=True, nogil=True)
def _fuse_similar(labels, colors, count, threshold):
    """Join adjacent regions whose mean colours differ by less than ``threshold``.

    One pass over the region adjacency graph with the initial means (so the
    joining is transitive); returns labels in raster order and their count.
    """
    channels = colors.shape[2]
    area, sums = _region_sums(labels, colors, count)
    keys = _pixel_edges(labels, np.int64(count))
    parent = np.arange(count)
    limit = threshold * threshold
    for e in range(keys.shape[0]):
        a = keys[e] // count
        b = keys[e] % count
        d = 0.0
        for c in range(channels):
            t = sums[a, c] / area[a] - sums[b, c] / area[b]
            d += t * t
        if d < limit:
            _union(parent, a, b)
    return _relabel_roots(labels, parent)


def _finish(labels, count):
    """Wrap raster-ordered contiguous labels into a RegionMap with default regions."""
    if count > MAX_REGIONS:
        raise RegionError(f"the segmentation has {count} regions, more than the limit of "
                          f"{MAX_REGIONS}; use a lower granularity")
    return RegionMap(labels, _default_regions(count))


# -- methods ------------------------------------------------------------------

def mean_shift(image, *, granularity=0.5):
    """EDISON-like mean-shift segmentation at the image's own size.

    ``cv2.pyrMeanShiftFiltering`` (one pyramid level for images of at least
    32 px, at most 5 iterations) of the 8-bit Lab image, padded by 4 px of
    reflection because OpenCV leaves a pyramid level's outermost pixels
    unrefined; connected components
    of 4-neighbours whose filtered colours differ by less than half the colour
    radius; then regions under the minimum area are merged into their most
    similar neighbour (mean filtered Lab colour) until none is left.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), floating dtype
        RGB in [0, 1]; not modified.
    granularity : float in [0, 1]
        0 = few large regions, 1 = many small ones (see
        :func:`mean_shift_parameters`).

    Returns
    -------
    region_map : RegionMap
        Same ``(H, W)`` as the image; ids in raster order of first appearance.
    """
    image = check_image(image)
    height, width = image.shape[:2]
    p = mean_shift_parameters(granularity, height * width)
    # OpenCV never refines the outermost pixels of a pyramid level (they keep
    # the blurred coarse result), so filter a copy padded by reflection.
    pad = _PYRAMID_PAD if min(height, width) >= 32 else 0
    lab = cv2.copyMakeBorder(_lab8(image), pad, pad, pad, pad, cv2.BORDER_REFLECT_101)
    filtered = cv2.pyrMeanShiftFiltering(
        lab, p["spatial_radius"], p["color_radius"], maxLevel=1 if pad else 0,
        termcrit=(cv2.TERM_CRITERIA_MAX_ITER + cv2.TERM_CRITERIA_EPS, 5, 1))
    filtered = np.ascontiguousarray(filtered[pad:pad + height, pad:pad + width])
    join = 0.5 * p["color_radius"]
    labels, count = _link_similar(filtered, join * join)
    labels, count = _absorb_small_rounds(labels, filtered, count, float(p["min_area"]),
                                         np.zeros(count, dtype=np.bool_))
    return _finish(labels, count)


def slic(image, *, granularity=0.5):
    """SLIC superpixels, with near-identical neighbours fused.

    scikit-image's SLIC on the CIE Lab image (connectivity enforced, 6
    iterations), then adjacent superpixels whose mean Lab colours differ by
    less than the fusion threshold are joined (transitively), so that a flat
    area is one region rather than a grid of cells.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), floating dtype
        RGB in [0, 1]; not modified.
    granularity : float in [0, 1]
        See :func:`slic_parameters`.

    Returns
    -------
    region_map : RegionMap
    """
    image = check_image(image)
    height, width = image.shape[:2]
    p = slic_parameters(granularity, height * width)
    lab = cv2.cvtColor(np.clip(to_float(image), 0.0, 1.0), cv2.COLOR_RGB2Lab)
    # skimage rescales its input to [0, 1]; scaling the compactness by the
    # same span keeps it in Lab units (the usual m = 10 of SLIC).
    span = float(lab.max() - lab.min())
    compactness = p["compactness"] / span if span > 0 else p["compactness"]
    labels = _sk_slic(lab, n_segments=p["n_segments"], compactness=compactness,
                      max_num_iter=6, convert2lab=False, enforce_connectivity=True,
                      start_label=0, channel_axis=-1)
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    labels, count = _fuse_similar(labels, lab, int(labels.max()) + 1, p["fuse"])
    return _finish(labels, count)


def felzenszwalb(image, *, granularity=0.5):
    """Felzenszwalb-Huttenlocher graph segmentation.

    OpenCV's implementation (``cv2.ximgproc.segmentation``, the algorithm of
    ``skimage.segmentation.felzenszwalb`` at about twice the speed) on the
    8-bit RGB image; ``scale`` is the paper's ``k`` for colours in 0..255.
    The Gaussian pre-smoothing leaves 1-2 px seams of in-between colour along
    sharp edges as regions of their own; every region without an interior
    pixel is merged into its most similar neighbour (mean RGB).

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), floating dtype
        RGB in [0, 1]; not modified.
    granularity : float in [0, 1]
        See :func:`felzenszwalb_parameters`.

    Returns
    -------
    region_map : RegionMap
    """
    image = check_image(image)
    height, width = image.shape[:2]
    p = felzenszwalb_parameters(granularity, height * width)
    graph = cv2.ximgproc.segmentation.createGraphSegmentation(
        sigma=p["sigma"], k=p["scale"], min_size=p["min_size"])
    rgb = to_uint8(image)
    labels = np.ascontiguousarray(graph.processImage(rgb), dtype=np.int32)
    count = int(labels.max()) + 1
    labels, count = _absorb_small_rounds(labels, rgb, count, 0.0, _slivers(labels, count))
    return _finish(labels, count)


_DISPATCH = {"mean_shift": mean_shift, "slic": slic, "felzenszwalb": felzenszwalb}


def segment(image, *, method="mean_shift", granularity=0.5, max_size=512):
    """Segment an image into regions of homogeneous colour.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), floating dtype
        RGB in [0, 1]; not modified.
    method : {"mean_shift", "slic", "felzenszwalb"}
    granularity : float in [0, 1]
        0 = coarse (few regions), 1 = fine (many regions).
    max_size : int
        The method runs on a copy whose longest side is at most this many
        pixels (area-averaged, never upscaled); the labels are scaled back to
        ``(H, W)`` with nearest-neighbour lookup, which keeps every region.

    Returns
    -------
    region_map : RegionMap
        Shape ``(H, W)``; ids in raster order of first appearance, regions
        named ``"region 1"``, ``"region 2"``, ...

    Raises
    ------
    RegionError
        (a ValueError) for an unknown method, a granularity outside [0, 1] or
        a bad ``max_size``.
    ImageError
        (a ValueError) for an image that :func:`painter.imageio.check_image`
        refuses, as every engine function taking a photo does.
    """
    if not isinstance(method, str) or method not in _DISPATCH:
        raise RegionError(f"unknown segmentation method {method!r}; expected one of "
                          f"{', '.join(METHODS)}")
    granularity = _check_granularity(granularity)
    if isinstance(max_size, bool) or not isinstance(max_size, numbers.Integral) or max_size < 1:
        raise RegionError(f"max_size must be a positive integer, got {max_size!r}")
    image = check_image(image)
    height, width = image.shape[:2]
    region_map = _DISPATCH[method](resize_to_max(image, int(max_size)), granularity=granularity)
    if region_map.shape == (height, width):
        return region_map
    labels = region_map.resized((height, width)).labels
    labels, count = _relabel_first_appearance(np.array(labels), region_map.count)
    return _finish(labels, count)
