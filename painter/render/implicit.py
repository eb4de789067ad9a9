"""Kagaya's implicit renderer: a layer's strokes grown at once by warping paint along the field.

Kagaya (seed 002, §5.4.2, eqs 5.8-5.12) borrows image-based flow
visualisation (IBFV, van Wijk; its tensor form, Zhang et al.): instead of
tracing each stroke, one image holding every stroke of a layer as a disc is
warped along the edge field again and again, and each warped image is
composited with the discs, so the discs grow into strokes along the field all
at once::

    I      the initial image: (1, 1, 1, 0) background, one disc per stroke
           at its seed, in the stroke's colour and size (drawn in order)
    V      four unit vector fields from the major eigenvector at angle θ
           (eqs 5.9-5.10):  V_x+ = ±(cos θ, sin θ) with cos ≥ 0,  V_x- = -V_x+,
                            V_y+ = ±(cos θ, sin θ) with sin ≥ 0,  V_y- = -V_y+
    J_i    = I for the four fields; then ``steps`` times, for each field,
           J_i ← compositeimages(warp(J_i, l_disp · V_i), I)       (eq 5.11)
    L      = combineimages(J_x+, J_x-, J_y+, J_y-)
             = composite(composite(J_x+, J_x-), composite(J_y+, J_y-))

``warp`` moves paint by ``l_disp`` pixels along the field
(``J'(p) = J(p - l_disp · V(p))``, a backward map sampled and composited in
one numba pass per step); with ``l_disp = 0``
nothing moves and the strokes stay dots (pointillism), and a stroke grows by
about ``steps · l_disp`` pixels each way (less where, given a reference, it
stops at an edge of the photo; see below).  ``compositeimages(c0, c1)`` is the
thesis's colour selection, not the linear blend of eq 5.12, so that every
stroke keeps its colour: a pixel is foreground when its alpha exceeds
``α_bgfg`` (eq 5.8); where one of the two is background the other is taken,
where both are foreground the one the stroke ordering puts on top.  The
ordering is carried as a per-pixel key, the stroke's position in the drawing
order: for a colour ordering (RGB, HSV) comparing keys is comparing the
colours by that rule (``colorfunc``), and for the random order it is the
depth the thesis could not carry through a filtered warp, because the key is
always sampled with nearest filtering.  The paint itself is sampled with
weighted (bilinear) filtering, which softens stroke edges, or with nearest
filtering, which keeps them hard but makes orientations blocky (Fig. 5.8);
alpha is sampled with the paint, and the bilinear taps are weighted by their
alpha (premultiplied), so a stroke's rim does not pale towards the white
background.  The selection picks a colour, but a pixel's coverage is the
union of the two candidates' coverage: the anti-aliased rim of a disc that
wins a pixel inside the painted area does not leave a hole through which the
canvas shows (which made a lattice of pale dots at the stroke seeds).

Growing blindly, every stroke reaches ``steps · l_disp`` each way whatever
the photo does there, and as the stroke on top wins every overlap, a pixel
takes the colour of a stroke up to that far away: features are dragged along
the field.  Given the layer's ``reference`` (and the ``canvas`` below the
layer), paint is accepted at a pixel only where its colour is no farther from
the reference than ``tolerance`` or than the canvas is (Hertzmann's
termination rule, as :mod:`painter.strokes.tracing` applies it to spline
strokes); elsewhere it is background and the stroke ends there.

Every pixel of the initial image also carries a noise value (hashed value
noise per stroke, spaced by the texture scale) that is warped and selected
with the paint: the thesis's height texture (Figs 5.11-5.12).  The height
field of a layer is the intensity of the paint modulated by that texture,
which is what makes lighting work as it does for the explicit renderer (stroke
boundaries and the streaks inside strokes are lit).

With region labels, a disc paints only its seed's region and warped paint is
dropped where it would cross into another region, so strokes stay inside
their region as the explicit renderer's are clipped (§5.4.1).

The layer is put on the canvas by :func:`painter.render.layers.composite_layer`
(``compositelayers``, with the falloff β).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numba import prange

from ..errors import StyleError
from ..fields.tensor import EdgeField
from .raster import _lattice

__all__ = ["ImplicitLayer", "render_implicit", "FILTERS"]

#: Texture filtering during the warp (Kagaya Fig. 5.8).
FILTERS = ("linear", "nearest")

# Share of fresh noise per warp step where a stroke's paint flows over its own
# disc (van Wijk's IBFV blends about a tenth to a fifth).
_NOISE_BLEND = np.float32(0.2)

# Channels of the working image: paint, alpha (coverage), texture; the key is apart.
_R, _G, _B, _A, _T = range(5)


@dataclass(frozen=True)
class ImplicitLayer:
    """One layer painted by :func:`render_implicit`, before it meets the canvas.

    Attributes
    ----------
    color : (H, W, 3) float32 ndarray
        The paint, in [0, 1] (white where nothing is painted).
    coverage : (H, W) float32 ndarray
        How much of each pixel is stroke, in [0, 1]: the thesis's ``L.a``
        divided by the stroke's opacity α_init.
    texture : (H, W) float32 ndarray
        The warped height texture, in [0, 1].
    """

    color: np.ndarray
    coverage: np.ndarray
    texture: np.ndarray

    def heights(self, *, brush_height, stroke_height):
        """The layer's height field: the intensity of the textured paint.

        Parameters
        ----------
        brush_height, stroke_height : float or (H, W) float32 ndarray
            The style's pp3 and pp4: the texture's share of the relief and the
            relief of the paint's own intensity (which steps at stroke edges).

        Returns
        -------
        (H, W) float32 ndarray
            ``(brush_height + stroke_height) · Y(color · (1 - m + m · texture))``
            with ``m = brush_height / (brush_height + stroke_height)`` and Y the
            Rec. 601 intensity; 0 where both heights are 0.
        """
        bh = np.asarray(brush_height, np.float32)
        sh = np.asarray(stroke_height, np.float32)
        total = bh + sh
        m = np.divide(bh, total, out=np.zeros_like(total), where=total > 0)
        intensity = self.color @ np.array([0.299, 0.587, 0.114], np.float32)
        return (total * intensity * (1 - m + m * self.texture)).astype(np.float32)


# ------------------------------------------------------------------ kernels
@numba.njit(cache=True, nogil=True)
def _draw_discs(img, key, cx, cy, radius, color, seeds, tscale, regions, clip, has_clip):
    """Draw the discs of the initial image in drawing order (later on top).

    A pixel takes a later disc where that disc covers at least half of it or
    more than what is there, so anti-aliased rims do not cut holes in the
    earlier strokes.
    """
    h, w = key.shape
    n = len(radius)
    for i in range(n):
        r = np.float64(radius[i])
        wh = r + 0.5
        x0 = np.float64(cx[i])
        y0 = np.float64(cy[i])
        r0 = max(0, int(np.ceil(y0 - wh)))
        r1 = min(h - 1, int(np.floor(y0 + wh)))
        c0 = max(0, int(np.ceil(x0 - wh)))
        c1 = min(w - 1, int(np.floor(x0 + wh)))
        seed = np.uint64(seeds[i])
        cell = 1.0 / max(0.5, np.float64(tscale[i]) * (1.0 + 0.25 * r))
        rank = np.float32(i + 1)
        for y in range(r0, r1 + 1):
            for x in range(c0, c1 + 1):
                if has_clip and clip[y, x] != regions[i] and clip[y, x] >= 0:
                    continue                # outside the stroke's region (-1: open to all)
                d = np.sqrt((x - x0) ** 2 + (y - y0) ** 2)
                cov = min(max(wh - d, 0.0), 1.0)
                if cov <= 0.0:
                    continue
                old = img[y, x, _A]
                union = np.float32(cov + old * (1.0 - cov))
                if cov < 0.5 and cov <= old:
                    img[y, x, _A] = union        # the rim still covers the pixel
                    continue
                # Value noise: a hashed lattice, bilinearly interpolated.
                u = x * cell
                v = y * cell
                iu = int(np.floor(u))
                iv = int(np.floor(v))
                fu = np.float32(u - iu)
                fv = np.float32(v - iv)
                a = _lattice(seed, iu, iv)
                b = _lattice(seed, iu + 1, iv)
                c = _lattice(seed, iu, iv + 1)
                e = _lattice(seed, iu + 1, iv + 1)
                tex = (a + (b - a) * fu) * (1 - fv) + (c + (e - c) * fu) * fv
                img[y, x, _R] = color[i, 0]
                img[y, x, _G] = color[i, 1]
                img[y, x, _B] = color[i, 2]
                img[y, x, _A] = union
                img[y, x, _T] = tex
                key[y, x] = rank


@numba.njit(cache=True, nogil=True, parallel=True)
def _composite(a, ka, b, kb, thr, out, kout):
    """compositeimages(a, b): the thesis's per-pixel colour selection.

    Background (alpha <= threshold) gives way to foreground; two foreground
    pixels are decided by the key (the later stroke in drawing order wins);
    two background pixels keep ``b``.  Where both are foreground the
    coverage is their union, the colour the selected one's.
    """
    h, w = ka.shape
    for y in prange(h):
        for x in range(w):
            t = thr[y, x]
            fa = a[y, x, _A] > t
            fb = b[y, x, _A] > t
            take_a = fa and (not fb or ka[y, x] > kb[y, x])
            src = a if take_a else b
            for c in range(5):
                out[y, x, c] = src[y, x, c]
            if fa and fb:                # the colour is selected, the coverage is their union
                out[y, x, _A] = 1 - (1 - a[y, x, _A]) * (1 - b[y, x, _A])
            kout[y, x] = ka[y, x] if take_a else kb[y, x]


@numba.njit(cache=True, nogil=True, parallel=True)
def _advect(j, kj, init, key, vx, vy, disp, thr, linear, labels, has_labels, ref, limit,
            palette, has_ref, out, kout):
    """One warp step and its composite for each of the four fields:
    ``out[d] = compositeimages(warp(j[d], v[d]), init)``.

    Pixel p takes the paint at ``p - disp · v(p)``: bilinear (``linear``) or
    nearest for the paint, always nearest for the key; outside the canvas is
    background, and so is paint from another region than p's.  Bilinear
    sampling weights the taps by their alpha (premultiplied), so paint does
    not pale towards the white background at stroke edges.  With a reference
    (``has_ref``), paint whose stroke colour (``palette[key]``, the nearest
    tap's stroke; the sampled colour where that tap is background) is
    farther than ``limit`` from the reference at p is treated as background
    there: the stroke ends (Hertzmann's termination).  Testing the stroke's
    own colour rather than the filtered one keeps the decision the same
    along a stroke, whatever the sub-pixel position of the sample.
    Where both candidates are paint the colour is selected and the coverage
    is their union.
    """
    n_fields, h, w = kj.shape
    one = np.float32(1.0)
    zero = np.float32(0.0)
    for y in prange(h):
        px = np.empty(5, np.float32)
        for d in range(n_fields):
            jd = j[d]
            for x in range(w):
                sx = x - disp[y, x] * vx[d, y, x]
                sy = y - disp[y, x] * vy[d, y, x]
                nx = int(np.floor(sx + 0.5))
                ny = int(np.floor(sy + 0.5))
                inside = 0 <= nx < w and 0 <= ny < h
                # A pixel pulls paint from its own region; one of an open band
                # (label -1, feathered borders) from either side.
                own = labels[y, x] if has_labels else 0
                inside = inside and (not has_labels or own < 0 or labels[ny, nx] == own)
                kw = kj[d, ny, nx] if inside else zero
                if linear:
                    x0 = int(np.floor(sx))
                    y0 = int(np.floor(sy))
                    fx = np.float32(sx - x0)
                    fy = np.float32(sy - y0)
                    for c in range(5):
                        px[c] = zero
                    for k in range(4):
                        ty = y0 + k // 2
                        tx = x0 + k % 2
                        wt = (fx if k % 2 else one - fx) * (fy if k // 2 else one - fy)
                        if (0 <= ty < h and 0 <= tx < w
                                and (not has_labels or own < 0 or labels[ty, tx] == own)):
                            wa = wt * jd[ty, tx, _A]
                            px[_A] += wa
                            for c in range(_A):
                                px[c] += wa * jd[ty, tx, c]
                            px[_T] += wa * jd[ty, tx, _T]
                    if px[_A] > 1e-6:
                        inv = one / px[_A]
                        for c in range(_A):
                            px[c] *= inv
                        px[_T] *= inv
                    else:
                        for c in range(_A):
                            px[c] = one           # background paint is (1, 1, 1), alpha 0
                elif inside:
                    for c in range(5):
                        px[c] = jd[ny, nx, c]
                else:
                    for c in range(5):
                        px[c] = one if c < _A else zero
                t = thr[y, x]
                fa = px[_A] > t
                if fa and has_ref:
                    e = zero
                    k = int(kw)
                    for c in range(_A):
                        e += ((palette[k, c] if k > 0 else px[c]) - ref[y, x, c]) ** 2
                    fa = np.sqrt(e) <= limit[y, x]
                fb = init[y, x, _A] > t
                if fa and (not fb or kw > key[y, x]):
                    for c in range(5):
                        out[d, y, x, c] = px[c]
                    kout[d, y, x] = kw
                else:
                    for c in range(5):
                        out[d, y, x, c] = init[y, x, c]
                    kout[d, y, x] = key[y, x]
                if fa and fb:
                    out[d, y, x, _A] = one - (one - px[_A]) * (one - init[y, x, _A])
                    if kw == key[y, x]:
                        # A stroke over its own disc: IBFV's blend of the
                        # advected noise with the fresh one (eq 5.12) streaks
                        # the texture along the field inside the disc too.
                        out[d, y, x, _T] = (one - _NOISE_BLEND) * px[_T] \
                            + _NOISE_BLEND * init[y, x, _T]


@numba.njit(cache=True, nogil=True)
def _grow(init, key, vx, vy, disp, thr, linear, labels, has_labels, ref, limit, palette,
          has_ref, steps):
    """``steps`` warp steps of the four images, all started from ``init``."""
    n_fields = vx.shape[0]
    h, w = key.shape
    j = np.empty((n_fields, h, w, 5), np.float32)
    kj = np.empty((n_fields, h, w), np.float32)
    for d in range(n_fields):
        j[d] = init
        kj[d] = key
    nxt = np.empty_like(j)
    knxt = np.empty_like(kj)
    for _ in range(steps):
        _advect(j, kj, init, key, vx, vy, disp, thr, linear, labels, has_labels, ref, limit,
                palette, has_ref, nxt, knxt)
        j, nxt = nxt, j
        kj, knxt = knxt, kj
    return j, kj


def _composite_images(a, ka, b, kb, thr):
    out = np.empty_like(a)
    kout = np.empty_like(ka)
    _composite(a, ka, b, kb, thr, out, kout)
    return out, kout


# --------------------------------------------------------------------- API
def _warp_fields(directions):
    """The four unit fields V_x+, V_x-, V_y+, V_y- of eqs 5.9-5.10."""
    dx, dy = directions[..., 0], directions[..., 1]
    sx = np.where(dx >= 0, 1.0, -1.0).astype(np.float32)
    sy = np.where(dy >= 0, 1.0, -1.0).astype(np.float32)
    vx = np.stack([dx * sx, dy * sx], -1)
    vy = np.stack([dx * sy, dy * sy], -1)
    return vx, -vx, vy, -vy


def _per_pixel(value, shape, name, lo, hi):
    arr = np.asarray(value, dtype=np.float32)
    if arr.ndim not in (0, 2) or (arr.ndim == 2 and arr.shape != shape):
        raise StyleError(f"{name} must be a number or an array of shape {shape}, got shape "
                         f"{arr.shape}", field=name)
    if not np.all(np.isfinite(arr)) or arr.min() < lo or arr.max() > hi:
        raise StyleError(f"{name} must lie in [{lo}, {hi}], got {value!r:.80}", field=name)
    return np.ascontiguousarray(np.broadcast_to(arr, shape), dtype=np.float32)


def _image_like(image, shape, name):
    image = np.asarray(image, np.float32)
    if image.shape != shape + (3,):
        raise ValueError(f"{name} must have shape {shape + (3,)}, got {image.shape}")
    return np.ascontiguousarray(image)


def render_implicit(strokes, tensor, *, warp_length, steps, threshold=0.3, filter="linear",
                    texture_scale=1.0, clip=None, reference=None, canvas=None,
                    tolerance=0.1, clip_open=None):
    """Paint one layer's strokes at once by warping them along the field.

    Parameters
    ----------
    strokes : StrokeSet
        The layer's strokes in drawing order (first drawn first).  Each gives
        a disc at its first control point (its seed) with its radius and
        colour; the rest of its geometry is not used.
    tensor : (H, W, 2) float32 ndarray
        Edge tensor field (:attr:`painter.fields.tensor.EdgeField.tensor`);
        paint moves along its major eigenvectors and stays where it vanishes.
    warp_length : float or (H, W) float32 ndarray
        l_disp: pixels the paint moves per warp step (>= 0; 0 paints dots).
    steps : int
        Warp iterations n (>= 0).
    threshold : float or (H, W) float32 ndarray, optional
        α_bgfg of eq 5.8 in [0, 1): coverage above it is foreground.
    filter : {'linear', 'nearest'}, optional
        How the paint is sampled during the warp (the key is always nearest).
    texture_scale : float or (N,) array_like, optional
        Spacing of each stroke's height texture (pp2), > 0.
    clip : (H, W) int ndarray, optional
        Region labels: a stroke paints only its seed's region.
    clip_open : (H, W) bool ndarray, optional
        With ``clip``: pixels any stroke may paint, and whose paint may come
        from either side, the blend band of feathered borders
        (:func:`painter.regions.feather.feather_band`).
    reference : (H, W, 3) float32 ndarray, optional
        The layer's reference image.  With it a stroke stops growing where
        its colour is farther from the reference (Euclidean RGB distance)
        than ``tolerance`` and than the ``canvas`` is, Hertzmann's
        termination rule as the spline tracer applies it, so paint does not
        travel across edges of the photo.  Without it paint grows the full
        ``steps · warp_length`` everywhere (the thesis's renderer).
    canvas : (H, W, 3) float32 ndarray, optional
        The painting below this layer (with ``reference``): paint may go
        where it is no farther from the reference than the canvas.  Leave it
        out on the bottom layer, whose canvas is blank.
    tolerance : float, optional
        The distance from the reference that paint may always have (>= 0).

    Returns
    -------
    ImplicitLayer

    Raises
    ------
    StyleError
        Naming a bad ``warp_length``, ``steps``, ``threshold``, ``filter``,
        ``texture_scale`` or ``tolerance``.
    ValueError
        For a tensor, clip map, reference or canvas of the wrong shape.
    """
    tensor = np.asarray(tensor, dtype=np.float32)
    if tensor.ndim != 3 or tensor.shape[2] != 2:
        raise ValueError(f"tensor must have shape (H, W, 2), got {tensor.shape}")
    shape = tensor.shape[:2]
    h, w = shape
    if filter not in FILTERS:
        raise StyleError(f"filter must be one of {', '.join(FILTERS)}, got {filter!r}",
                         field="warp_filter")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise StyleError(f"steps must be a non-negative integer, got {steps!r}",
                         field="warp_steps")
    disp = _per_pixel(warp_length, shape, "warp_length", 0.0, np.inf)
    thr = _per_pixel(threshold, shape, "threshold", 0.0, 1.0)
    n = len(strokes)
    tscale = np.asarray(texture_scale, np.float64)
    if tscale.ndim > 1 or (tscale.ndim == 1 and tscale.shape != (n,)) \
            or not np.all(np.isfinite(tscale)) or np.any(tscale <= 0):
        raise StyleError(f"texture_scale must be > 0, a number or one per stroke, got "
                         f"{texture_scale!r:.80}", field="texture_scale")
    tscale = np.ascontiguousarray(np.broadcast_to(tscale, (n,)), np.float32)
    labels = None
    if clip is not None:
        labels = np.asarray(clip)
        if labels.shape != shape:
            raise ValueError(f"clip must have shape {shape}, got {labels.shape}")
        labels = np.ascontiguousarray(labels, np.int32)

    has_ref = reference is not None
    if has_ref:
        ref = _image_like(reference, shape, "reference")
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise StyleError(f"tolerance must be a number >= 0, got {tolerance!r}",
                             field="tolerance")
        limit = np.full(shape, tolerance, np.float32)
        if canvas is not None:
            below = np.sqrt(((_image_like(canvas, shape, "canvas") - ref) ** 2).sum(-1))
            limit = np.maximum(limit, below).astype(np.float32)
    else:
        ref = np.zeros((1, 1, 3), np.float32)
        limit = np.zeros((1, 1), np.float32)

    init = np.zeros((h, w, 5), np.float32)
    init[..., :3] = 1.0                      # (r, g, b, a) = (1, 1, 1, 0)
    key = np.zeros((h, w), np.float32)
    seeds = strokes.points[strokes.offsets[:-1]] if n else np.zeros((0, 2), np.float32)
    if n:
        cols = np.clip(np.rint(seeds[:, 0]), 0, w - 1).astype(np.int64)
        rows = np.clip(np.rint(seeds[:, 1]), 0, h - 1).astype(np.int64)
        regions = (labels[rows, cols] if labels is not None
                   else np.zeros(n, np.int32)).astype(np.int32)
    if labels is not None and clip_open is not None:
        clip_open = np.asarray(clip_open, bool)
        if clip_open.shape != shape:
            raise ValueError(f"clip_open must have shape {shape}, got {clip_open.shape}")
        if clip_open.any():
            labels = np.where(clip_open, np.int32(-1), labels).astype(np.int32)
    if n:
        color = np.clip(strokes.color[:, :3], 0, 1).astype(np.float32)
        _draw_discs(init, key, np.ascontiguousarray(seeds[:, 0]),
                    np.ascontiguousarray(seeds[:, 1]), strokes.radius, color,
                    strokes.texture, tscale, regions,
                    labels if labels is not None else np.zeros((1, 1), np.int32),
                    labels is not None)

    if steps and np.any(disp > 0):
        directions = EdgeField(tensor=tensor, strong=np.zeros(shape, bool)).directions()
        linear = filter == "linear"
        lab = labels if labels is not None else np.zeros((1, 1), np.int32)
        fields = _warp_fields(directions)
        vx = np.ascontiguousarray(np.stack([v[..., 0] for v in fields]))
        vy = np.ascontiguousarray(np.stack([v[..., 1] for v in fields]))
        palette = np.ones((n + 1, 3), np.float32)          # key 0 is the background
        if n:
            palette[1:] = color
        j, kj = _grow(init, key, vx, vy, disp, thr, linear, lab, labels is not None, ref, limit,
                      palette, has_ref, steps)
        images = [(j[d], kj[d]) for d in range(4)]
        (xp, kxp), (xm, kxm), (yp, kyp), (ym, kym) = images
        jx, kx = _composite_images(xp, kxp, xm, kxm, thr)
        jy, ky = _composite_images(yp, kyp, ym, kym, thr)
        out, _ = _composite_images(jx, kx, jy, ky, thr)
    else:
        out = init
    coverage = np.clip(out[..., _A], 0.0, 1.0)
    coverage = np.where(coverage > thr, coverage, 0.0).astype(np.float32)
    return ImplicitLayer(color=np.ascontiguousarray(np.clip(out[..., :3], 0, 1)),
                         coverage=coverage,
                         texture=np.ascontiguousarray(np.clip(out[..., _T], 0, 1)))
