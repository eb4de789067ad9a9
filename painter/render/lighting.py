"""Lighting post-process: Phong shading of the paint's height field.

Kagaya's thesis §5.5 ("Post Processing", after Hertzmann's "Fast paint
texture", NPAR 2002): the strokes are rendered twice, once with their colours
and once as a height field (:func:`painter.render.raster.render_strokes` does both at
once); each pixel of the colour image is then lit by a directional light with
the Phong model, using the normals of the height field.  The style parameters
are pp1 = light azimuth (the light stands 45° above the canvas), pp2 = texture
scale, pp3 = brush height and pp4 = stroke height; the last three shape the
height field.  Setting brush_height and stroke_height to zero gives a flat
height field, and a flat height field means no shading: this module shades
*relative to a flat surface*, so wherever the height field has no slope the
colour is returned unchanged, bit for bit.

Model, with ``N`` the unit normal of ``z = height(x, y)`` (x = column,
y = row, z towards the viewer), ``L`` the unit direction towards the light,
``V = (0, 0, 1)`` and ``R = 2 (N.L) N - L``::

    diffuse  = (ka + kd * max(N.L, 0)) / (ka + kd * L_z)       (1 on flat paint)
    specular = ks * (max(R.V, 0)^n - L_z^n)                    (0 on flat paint)
    out      = clip(canvas * diffuse + specular, 0, 1)
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["apply_lighting", "light_direction"]


def light_direction(azimuth, *, elevation=45.0):
    """Unit vector towards a directional light, in image axes.

    Parameters
    ----------
    azimuth : float
        Degrees counter-clockwise as seen on screen: 0 = light from the right
        (+x, increasing column), 90 = from the top of the image (towards
        row 0), 180 = from the left, 270 = from the bottom.
    elevation : float, optional
        Degrees above the canvas plane (45 in Kagaya's system).

    Returns
    -------
    (3,) float64 ndarray
        ``(x, y, z)`` with y pointing down the rows and z towards the viewer.
    """
    az = math.radians(float(azimuth))
    el = math.radians(float(elevation))
    return np.array([math.cos(az) * math.cos(el), -math.sin(az) * math.cos(el), math.sin(el)])


def apply_lighting(canvas, height, *, azimuth, elevation=45.0, ambient=0.3, diffuse=0.7,
                   specular=0.15, shininess=20.0):
    """Shade a painted canvas with the relief of its height field.

    Parameters
    ----------
    canvas : (H, W, 3) float32 ndarray
        Unlit colours in [0, 1].  Not modified.
    height : (H, W) float32 ndarray
        Paint height in pixel units (from :func:`painter.render.raster.render_strokes`).
        A constant field (e.g. brush_height = stroke_height = 0) means no
        shading: the output then equals ``canvas``.
    azimuth : float or (H, W) float ndarray
        Light direction in degrees: 0 = from the right, 90 = from the top; an
        array gives every pixel its own light (multi-style paintings).
    elevation : float, optional
        Light angle above the canvas in degrees (pp1 stands at 45°).
    ambient, diffuse, specular : float, optional
        Phong coefficients ``ka``, ``kd``, ``ks`` (``ka + kd > 0``).
    shininess : float, optional
        Phong exponent ``n`` of the specular highlight.

    Returns
    -------
    (H, W, 3) float32 ndarray
        New lit image, clipped to [0, 1]; pixels where the height field has
        zero slope are exactly the input's.

    Raises
    ------
    ValueError
        If the shapes disagree or a parameter is not finite / out of range.
    """
    canvas = np.asarray(canvas)
    height = np.asarray(height)
    if canvas.ndim != 3 or canvas.shape[2] != 3:
        raise ValueError(f"canvas must have shape (H, W, 3), got {canvas.shape}")
    if height.shape != canvas.shape[:2]:
        raise ValueError(f"height must have shape {canvas.shape[:2]}, got {height.shape}")
    per_pixel = isinstance(azimuth, np.ndarray) and azimuth.ndim > 0
    if per_pixel:
        if azimuth.shape != canvas.shape[:2] or not np.all(np.isfinite(azimuth)):
            raise ValueError(f"a per-pixel azimuth must be a finite array of shape "
                             f"{canvas.shape[:2]}, got shape {azimuth.shape}")
    scalars = (("elevation", elevation), ("ambient", ambient), ("diffuse", diffuse),
               ("specular", specular), ("shininess", shininess))
    for name, value in scalars if per_pixel else (("azimuth", azimuth),) + scalars:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
                or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not 0.0 < elevation <= 90.0:
        raise ValueError(f"elevation must lie in (0, 90] degrees, got {elevation!r}")
    if ambient < 0 or diffuse < 0 or specular < 0 or ambient + diffuse <= 0 or shininess <= 0:
        raise ValueError(f"Phong coefficients must be >= 0 with ambient + diffuse > 0 and "
                         f"shininess > 0, got ka={ambient}, kd={diffuse}, ks={specular}, "
                         f"n={shininess}")
    src = np.ascontiguousarray(canvas, dtype=np.float32)
    out = np.empty_like(src)
    if src.size == 0:
        return out
    hgt = np.ascontiguousarray(height, dtype=np.float32)
    el = math.radians(float(elevation))
    if per_pixel:
        az = np.radians(azimuth.astype(np.float64))
        lx = np.ascontiguousarray(np.cos(az) * math.cos(el), dtype=np.float32)
        ly = np.ascontiguousarray(-np.sin(az) * math.cos(el), dtype=np.float32)
    else:
        x, y, _ = light_direction(azimuth, elevation=elevation)
        lx = np.full((1, 1), x, np.float32)
        ly = np.full((1, 1), y, np.float32)
    _shade(src, hgt, lx, ly, np.float32(math.sin(el)), np.float32(ambient),
           np.float32(diffuse), np.float32(specular), np.float32(shininess), out)
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def _shade(src, hgt, lx_map, ly_map, lz, ka, kd, ks, shininess, out):
    """Relative Phong shading per pixel; central differences with replicated borders."""
    h, w = hgt.shape
    per_pixel = lx_map.shape[0] > 1 or lx_map.shape[1] > 1
    flat = ka + kd * lz
    spec_flat = lz ** shininess
    for r in numba.prange(h):
        r0 = max(r - 1, 0)
        r1 = min(r + 1, h - 1)
        for c in range(w):
            gx = np.float32(0.5) * (hgt[r, min(c + 1, w - 1)] - hgt[r, max(c - 1, 0)])
            gy = np.float32(0.5) * (hgt[r1, c] - hgt[r0, c])
            if gx == 0.0 and gy == 0.0:
                for k in range(3):
                    out[r, c, k] = src[r, c, k]
                continue
            if per_pixel:
                lx = lx_map[r, c]
                ly = ly_map[r, c]
            else:
                lx = lx_map[0, 0]
                ly = ly_map[0, 0]
            inv = np.float32(1.0) / np.sqrt(gx * gx + gy * gy + np.float32(1.0))
            ndl = (-gx * lx - gy * ly + lz) * inv
            rdv = np.float32(2.0) * ndl * inv - lz
            factor = np.float32(1.0) + kd * (max(ndl, np.float32(0.0)) - lz) / flat
            spec = ks * (max(rdv, np.float32(0.0)) ** shininess - spec_flat)
            for k in range(3):
                v = src[r, c, k] * factor + spec
                out[r, c, k] = min(max(v, np.float32(0.0)), np.float32(1.0))
