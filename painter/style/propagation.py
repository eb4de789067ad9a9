"""Per-pixel style maps and their propagation by heat diffusion.

Kagaya (seed 002, §4.1): a canvas is a set of disjoint regions; regions that
carry a style are fixed heat sources, and every numeric style parameter of
the other regions is filled in by diffusion, the steady state of the heat
equation (eq 4.4), started from a push-pull guess.  The solve is the bulk
cascadic multigrid of :func:`painter.fields.diffusion.diffuse`, for all parameters at
once.

A :class:`StyleMap` holds every :class:`~painter.style.parameters.Style` field either as
a constant (a style shared by the whole canvas) or as an ``(H, W)`` float32
map; painters read parameters at the seed pixels of their strokes with
:meth:`StyleMap.sample`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import cv2
import numpy as np

from ..errors import StyleError
from ..fields.diffusion import diffuse
from ..regions.feather import check_feather, feather_planes
from .parameters import Style

__all__ = ["StyleMap", "propagate_styles", "NUMERIC_FIELDS", "CHOICE_FIELDS"]

#: Every style field, in declaration order (all are numeric).
NUMERIC_FIELDS = tuple(f.name for f in fields(Style))
_INTEGER = {f.name for f in fields(Style) if f.metadata["integer"]}
_RANGE = {f.name: f.metadata["range"] for f in fields(Style)}
#: Fields that name one of several behaviours (``renderer``, ``direction_source``):
#: not blended between regions but taken whole, one value per region.
CHOICE_FIELDS = tuple(f.name for f in fields(Style) if f.metadata["choices"])


@dataclass(frozen=True)
class StyleMap:
    """Style parameters that may vary per pixel.

    Attributes
    ----------
    shape : (int, int)
        ``(H, W)`` of the canvas.
    values : dict of str to float or (H, W) float32 ndarray
        One entry per :class:`Style` field; a float where the parameter is
        the same everywhere.
    """

    shape: tuple
    values: dict

    @classmethod
    def uniform(cls, style, shape):
        """A map with the same ``style`` at every pixel."""
        return cls(tuple(shape), {k: float(v) for k, v in style.to_dict().items()})

    def is_uniform(self):
        return all(np.isscalar(v) for v in self.values.values())

    def field(self, name):
        """(H, W) float32 map of one parameter (constant maps are expanded)."""
        v = self._get(name)
        if np.isscalar(v):
            return np.full(self.shape, v, np.float32)
        return v

    def _get(self, name):
        try:
            return self.values[name]
        except KeyError:
            raise StyleError(f"unknown style field {name!r}", field=name) from None

    def max(self, name):
        v = self._get(name)
        return float(v) if np.isscalar(v) else float(v.max())

    def min(self, name):
        v = self._get(name)
        return float(v) if np.isscalar(v) else float(v.min())

    def sample(self, rows, cols, *, names=None):
        """Parameters at pixels, one array per field.

        Parameters
        ----------
        rows, cols : (N,) int ndarray
            Pixel indices inside the canvas.
        names : iterable of str, optional
            Only these fields (all by default): sampling every field for
            millions of grid cells to read one would cost 30 arrays each.

        Returns
        -------
        dict of str to (N,) ndarray
            float32 arrays; integer fields are rounded to int64.

        Raises
        ------
        ValueError
            For a name that is not a field of :class:`Style`.
        """
        out = {}
        n = len(rows)
        values = self.values
        if names is not None:
            unknown = [name for name in names if name not in values]
            if unknown:
                raise ValueError(f"unknown style field {unknown[0]!r}")
            values = {name: values[name] for name in names}
        for name, v in values.items():
            if np.isscalar(v):
                arr = np.full(n, v, np.float32)
            else:
                arr = v[rows, cols]
            if name in _INTEGER:
                arr = np.rint(arr).astype(np.int64)
            out[name] = arr
        return out

    def style_at(self, row, col):
        """The :class:`Style` at one pixel (clipped to valid ranges)."""
        vals = {}
        for name, v in self.values.items():
            x = float(v if np.isscalar(v) else v[row, col])
            lo, hi = _RANGE[name]
            x = min(max(x, lo), hi)
            vals[name] = int(round(x)) if name in _INTEGER else x
        vals["min_length"] = min(vals["min_length"], vals["max_length"])
        return Style(**vals)

    def preview(self, name, *, colormap=cv2.COLORMAP_VIRIDIS):
        """Colour-mapped image of one parameter, for display.

        Returns
        -------
        image : (H, W, 3) float32 ndarray
            The parameter's range mapped onto ``colormap`` (constant maps are
            shown at the middle of the map).
        lo, hi : float
            The value range shown.
        """
        m = self.field(name)
        lo, hi = float(m.min()), float(m.max())
        if hi > lo:
            t = (m - lo) / (hi - lo)
        else:
            t = np.full(self.shape, 0.5, np.float32)
        u8 = np.clip(np.rint(t * 255), 0, 255).astype(np.uint8)
        bgr = cv2.applyColorMap(u8, colormap)
        return (bgr[..., ::-1].astype(np.float32) / 255.0), lo, hi


def propagate_styles(labels, styles, *, iterations=30, smooth_size=256, feather=0):
    """Fill a per-pixel style map from the styles of some regions.

    Parameters
    ----------
    labels : (H, W) int ndarray
        Region id of every pixel.
    styles : dict of int to Style
        Styles of the assigned regions (the heat sources).  Regions not in
        the dict receive values by diffusion from their neighbours.
    iterations : int, optional
        Jacobi sweeps per multigrid level (see :func:`painter.fields.diffusion.diffuse`).
    smooth_size : int or None, optional
        Finer pyramid levels than this are interpolated, not iterated: the
        filled values are smooth between sources, so this costs little
        accuracy and makes large canvases fast.  ``None`` iterates every level.
    feather : int, optional
        Width in pixels of the blend band across region borders
        (:func:`painter.regions.feather.feather_planes`): the numeric fields
        change over about ``feather`` pixels instead of at the border; choice
        fields stay whole per region.  0 (the default) keeps the hard borders.

    Returns
    -------
    StyleMap
        Assigned regions keep their styles' values exactly; every filled value
        lies within the range of the sources' values.  A choice field
        (:data:`CHOICE_FIELDS`, e.g. the renderer) is not blended: a region
        without a style takes the choice that most of its pixels would round
        to after diffusion (the nearest sources, by heat), the same on all of
        its pixels.  With a ``feather``, pixels within the band take the
        mean of their window instead (still within the sources' range).

    Raises
    ------
    StyleError
        If no region is assigned or an id does not occur in ``labels``.
    """
    labels = np.asarray(labels)
    if labels.ndim != 2:
        raise StyleError(f"labels must be a 2-D array, got shape {labels.shape}")
    if not styles:
        raise StyleError("style propagation needs at least one region with a style",
                         field="regions")
    present = set(np.unique(labels).tolist())
    for rid, style in styles.items():
        if rid not in present:
            raise StyleError(f"region {rid!r} does not occur in the region map", field="regions")
        if not isinstance(style, Style):
            raise StyleError(f"region {rid!r}: expected a Style, got {type(style).__name__}",
                             field="regions")
    feather = check_feather(feather)
    shape = labels.shape
    dicts = {rid: s.to_dict() for rid, s in styles.items()}
    distinct = {tuple(d.values()) for d in dicts.values()}
    if len(distinct) == 1:
        return StyleMap.uniform(next(iter(styles.values())), shape)
    varying = [n for n in NUMERIC_FIELDS if len({d[n] for d in dicts.values()}) > 1]
    values = {n: float(next(iter(dicts.values()))[n]) for n in NUMERIC_FIELDS
              if n not in varying}
    # One id -> row lookup gives every pixel its source values at once.
    ids = np.array(sorted(dicts), dtype=np.int64)
    table = np.array([[dicts[r][n] for n in varying] for r in ids], np.float32)
    flat = labels.ravel()
    lut_index = np.searchsorted(ids, flat)
    lut_index = np.minimum(lut_index, len(ids) - 1)
    fixed = (ids[lut_index] == flat).reshape(shape)
    sources = table[lut_index].reshape(shape + (len(varying),))
    filled = diffuse(sources, fixed, iterations=iterations, smooth_size=smooth_size)
    lo, hi = table.min(axis=0), table.max(axis=0)
    planes = np.moveaxis(filled, -1, 0).copy()   # one contiguous (H, W) map per field
    region_index = None
    for i, name in enumerate(varying):
        np.clip(planes[i], lo[i], hi[i], out=planes[i])
        if name in CHOICE_FIELDS:
            if region_index is None:
                _, region_index = np.unique(labels, return_inverse=True)
                region_index = region_index.reshape(shape)
            planes[i] = _majority_per_region(planes[i], region_index)
        values[name] = planes[i]
    if feather:
        blended = feather_planes({n: values[n] for n in varying if n not in CHOICE_FIELDS},
                                 labels, feather)
        values.update(blended)
    return StyleMap(shape, values)


def _majority_per_region(plane, region_index):
    """Each region's most common rounded value of ``plane``, on all its pixels
    (ties go to the smaller value)."""
    choice = np.rint(plane).astype(np.int64)
    lo = int(choice.min())
    span = int(choice.max()) - lo + 1
    n_regions = int(region_index.max()) + 1
    votes = np.bincount((region_index * span + (choice - lo)).ravel(),
                        minlength=n_regions * span).reshape(n_regions, span)
    winner = (np.argmax(votes, axis=1) + lo).astype(np.float32)
    return winner[region_index]
