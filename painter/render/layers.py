"""Putting a painted layer on the canvas: Kagaya's ``compositelayers`` with a falloff β.

Kagaya (seed 002, end of §5.4.2): a layer is painted into a buffer ``L`` of
its own, then composited onto the canvas ``C``.  The bottom layer is copied;
an upper layer is alpha-blended, but only where it is opaque enough::

    r = 1                    if α_init < L.a
        L.a / α_init         otherwise
    α = α_init · (r - β) / (1 - β)   if r > β,   else 0
    C.rgb = (1 - α) · C.rgb + α · L.rgb

so pixels of ``L`` whose opacity is below β · α_init (the thin, faded edges
of strokes) leave the canvas alone, and the rest blend in with an opacity
mapped linearly onto [0, α_init].  A low β lets more of the faded edges
through, and at 0 it is plain alpha blending capped at α_init; an extreme β
keeps only stroke cores (Fig. 5.9).  The height field is blended with the
same α, so lighting sees what the colour shows.

Both renderers use it: the implicit one (:mod:`painter.render.implicit`)
always, the explicit one (:mod:`painter.render.raster`) for the upper layers
of a style whose falloff is above 0 (at 0 its strokes are painted straight
onto the canvas, as Hertzmann's are).
"""

from __future__ import annotations

import numpy as np

from ..errors import StyleError

__all__ = ["composite_layer", "falloff_alpha"]


def _as_map(value, shape, name, lo, hi, *, open_hi=False):
    arr = np.asarray(value, dtype=np.float32)
    if arr.ndim not in (0, 2) or (arr.ndim == 2 and arr.shape != shape):
        raise StyleError(f"{name} must be a number or an array of shape {shape}, got shape "
                         f"{arr.shape}", field=name)
    bad = ~np.isfinite(arr) | (arr < lo) | ((arr >= hi) if open_hi else (arr > hi))
    if np.any(bad):
        bound = f"[{lo}, {hi})" if open_hi else f"[{lo}, {hi}]"
        raise StyleError(f"{name} must lie in {bound}, got {float(arr[bad].flat[0])!r}",
                         field=name)
    return arr


def falloff_alpha(alpha, *, opacity, falloff):
    """The blending factor of ``compositelayers``.

    Parameters
    ----------
    alpha : (H, W) float32 ndarray
        The layer's opacity ``L.a`` in [0, 1].
    opacity : float or (H, W) float32 ndarray
        α_init of the style at each pixel, in (0, 1].
    falloff : float or (H, W) float32 ndarray
        β in [0, 1).

    Returns
    -------
    (H, W) float32 ndarray
        α in [0, α_init].

    Examples
    --------
    >>> float(falloff_alpha(np.float32([[0.5]]), opacity=1.0, falloff=0.0)[0, 0])
    0.5
    >>> float(falloff_alpha(np.float32([[0.5]]), opacity=1.0, falloff=0.6)[0, 0])
    0.0
    """
    alpha = np.asarray(alpha, np.float32)
    shape = alpha.shape
    opacity = _as_map(opacity, shape, "opacity", 0.0, 1.0)
    falloff = _as_map(falloff, shape, "falloff", 0.0, 1.0, open_hi=True)
    if np.any(opacity <= 0):
        raise StyleError("opacity must be > 0", field="opacity")
    r = np.minimum(alpha / opacity, 1.0)
    out = np.where(r > falloff, opacity * (r - falloff) / (1.0 - falloff), 0.0)
    return out.astype(np.float32)


def composite_layer(canvas, height, color, alpha, layer_height, *, opacity, falloff,
                    bottom=False, mask=None):
    """Composite a painted layer onto the canvas and its height field.

    Parameters
    ----------
    canvas : (H, W, 3) float32 ndarray
        The painting so far.  Not modified.
    height : (H, W) float32 ndarray
        Its height field.  Not modified.
    color : (H, W, 3) float32 ndarray
        The layer's paint ``L.rgb`` (not premultiplied).
    alpha : (H, W) float32 ndarray
        The layer's opacity ``L.a`` in [0, 1].
    layer_height : (H, W) float32 ndarray
        The layer's own height field.
    opacity : float or (H, W) float32 ndarray
        α_init per pixel, in (0, 1].
    falloff : float or (H, W) float32 ndarray
        β per pixel, in [0, 1).
    bottom : bool, optional
        The bottom layer is copied wherever it has paint (its alpha, not
        α_init, is the blend: the bare canvas shows only in its gaps).
    mask : (H, W) bool or float ndarray, optional
        Pixels the layer may change (e.g. the regions painted by this
        renderer); the others keep the canvas.  A float mask in [0, 1] says
        how much (a feathered border between renderers): the blend is scaled
        by it.

    Returns
    -------
    canvas : (H, W, 3) float32 ndarray
    height : (H, W) float32 ndarray
    """
    canvas = np.asarray(canvas, np.float32)
    alpha = np.clip(np.asarray(alpha, np.float32), 0.0, 1.0)
    if bottom:
        a = alpha
    else:
        a = falloff_alpha(alpha, opacity=opacity, falloff=falloff)
    if mask is not None:
        mask = np.asarray(mask)
        if mask.dtype == bool:
            a = np.where(mask, a, 0.0).astype(np.float32)
        else:
            a = (a * np.clip(mask, 0.0, 1.0)).astype(np.float32)
    out = canvas + a[..., None] * (np.asarray(color, np.float32) - canvas)
    out_h = height + a * (np.asarray(layer_height, np.float32) - height)
    return out.astype(np.float32), out_h.astype(np.float32)
