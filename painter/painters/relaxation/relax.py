"""Trial and error over a painting's strokes (Hertzmann's relaxation; survey, seed 001).

::

    function TRIALANDERROR(I):
        while not done
            C <- SUGGEST()            // one change to one stroke
            if E(C(I)) < E(I): I <- C(I)

A :class:`Relaxation` holds the strokes (in drawing order), the canvas they
make, its paint coverage and the per-pixel appearance energy.  A proposal
changes one stroke: its control points move (a snake step: the whole stroke
shifts, or each point moves a little), its width or colour changes, it is
deleted, or a new stroke is traced along the edge field where the weighted
error is worst.  Only the pixels that can change, the union of the stroke's
bounding boxes before and after, are re-rendered, with every stroke that
touches them, in order (:func:`painter.render.raster.render_strokes` on the
crop), and only they are re-scored, so a proposal costs its own size, not the
canvas's.  It is kept if the energy falls.

The search knows strokes only through this class; the energy is
:mod:`.energy`'s.
"""

from __future__ import annotations

import numpy as np

from ...render.raster import render_strokes
from ...strokes.strokeset import StrokeSet
from ...strokes.tracing import trace_strokes
from .energy import appearance_map, stroke_area, uncovered

__all__ = ["Relaxation", "MOVES", "TRIALS"]

#: Kinds of proposal.
MOVES = ("delete", "recolour", "shift", "jiggle", "resize", "add")
#: The trials of one visit to a stroke, in order.
TRIALS = ("delete", "recolour", "shift", "jiggle", "shift", "resize", "jiggle")
#: How often a step adds a stroke instead of visiting one.
ADD_RATE = 0.1
#: A visit goes to the least visible of this many random strokes.
PICK = 4


class Relaxation:
    """Strokes, their canvas and its energy, changed one stroke at a time.

    Parameters
    ----------
    strokes : StrokeSet
        The starting strokes, in drawing order (all drawn with the same
        rendering parameters ``render``).
    target : (H, W, 3) float32 ndarray
        The source image G.
    weights : (H, W) float32 ndarray
        w_app in [0, 1].
    energy : EnergyWeights
    render : dict
        Keyword arguments of :func:`render_strokes` (bristle, texture_scale,
        brush_height, stroke_height) shared by every stroke.
    tensor : (H, W, 2) float32 ndarray
        Edge field that added strokes follow.
    references : dict of float to (H, W, 3) float32 ndarray
        Blurred sources by brush radius: the radii new strokes may have and
        what they take their colour from.
    lengths : (int, int)
        Minimum and maximum control points of new strokes.
    move_size : float
        Standard deviation of control point moves, in brush radii.
    """

    def __init__(self, strokes, target, weights, energy, *, render, tensor, references,
                 lengths, move_size):
        self.target = target
        self.weights = weights
        self.w = energy
        self.render = dict(render)
        self.tensor = tensor
        self.references = references
        self.radii = np.array(sorted(references), np.float32)
        self.lengths = lengths
        self.move_size = float(move_size)
        h, w = target.shape[:2]
        self.shape = (h, w)
        # Control points live in one growing pool; stroke i owns
        # pool[start[i]:start[i] + count[i]].  A changed stroke's new points
        # are appended, so old slices stay valid.
        self.pool = strokes.points.copy()
        self.start = strokes.offsets[:-1].copy()
        self.count = np.diff(strokes.offsets)
        self.radius = strokes.radius.astype(np.float32)
        self.color = strokes.color.astype(np.float32)
        self.layer = strokes.layer.copy()
        self.texture = strokes.texture.copy()
        self.alive = np.ones(len(strokes), bool)
        self.boxes, self.areas = _boxes_and_areas(strokes, (h, w))
        self.canvas, self.height, self.alpha, self.shown = self._draw(
            np.arange(len(self.radius)), None, (0, 0, w, h), shown=True)
        self.app = appearance_map(self.canvas, target, weights)
        self.energy = self.full_energy()
        self.accepted = {k: 0 for k in MOVES}
        self.tried = {k: 0 for k in MOVES}

    # ----------------------------------------------------------- energy
    def points(self, i):
        """Control points of stroke ``i``, (K, 2) float32."""
        return self.pool[self.start[i]:self.start[i] + self.count[i]]

    def n_alive(self):
        """Number of strokes alive."""
        return int(self.alive.sum())

    def full_energy(self):
        """E = E_app + E_area + E_nstr + E_cov of the current state, from scratch."""
        w = self.w
        area = float(self.areas[self.alive].sum())
        return (w.appearance * float(self.app.sum()) + w.area * area
                + w.strokes * self.n_alive() + w.coverage * int(uncovered(self.alpha).sum()))

    # ---------------------------------------------------------- drawing
    def _box(self, points, radius):
        """Pixel box (x0, y0, x1, y1), end exclusive, of what a stroke can paint
        (its spline stays in its control points' convex hull)."""
        h, w = self.shape
        m = radius + 1.5
        x0 = max(0, int(np.floor(points[:, 0].min() - m)))
        y0 = max(0, int(np.floor(points[:, 1].min() - m)))
        x1 = min(w, int(np.ceil(points[:, 0].max() + m)) + 1)
        y1 = min(h, int(np.ceil(points[:, 1].max() + m)) + 1)
        return x0, y0, max(x0, x1), max(y0, y1)

    def _draw(self, index, change, box, *, white=True, shown=False):
        """Render the strokes ``index`` (drawing order) over a white (or black) crop ``box``
        (with ``shown``, also what of each stroke of ``index`` shows).

        ``change`` is ``(i, points, radius, colour)`` to draw stroke ``i``
        (possibly a new one, ``i == len``) so instead, or ``(i, None, ...)``
        to leave it out.
        """
        x0, y0, x1, y1 = box
        canvas = np.full((y1 - y0, x1 - x0, 3), 1.0 if white else 0.0, np.float32)
        height = np.zeros((y1 - y0, x1 - x0), np.float32)
        index = np.asarray(index, np.int64)
        n = len(self.radius)
        pool = self.pool
        start = self.start
        count = self.count
        radius, color, texture = self.radius, self.color, self.texture
        if change is not None:
            i, p_new = change[0], change[1]
            if p_new is None:
                index = index[index != i]
            else:
                # The changed stroke as an extra entry n, drawn in i's place.
                pool = np.concatenate([pool, p_new])
                start = np.append(start, len(self.pool))
                count = np.append(count, len(p_new))
                radius = np.append(radius, np.float32(change[2]))
                color = np.vstack([color, np.asarray(change[3], np.float32)[None]])
                texture = np.append(texture, np.uint32(change[4]))
                index = np.where(index == i, n, index)
        if len(index) == 0:
            return (canvas, height, np.zeros_like(height)) + ((np.zeros(0, np.float32),)
                                                             if shown else ())
        lengths = count[index]
        offsets = np.zeros(len(index) + 1, np.int64)
        np.cumsum(lengths, out=offsets[1:])
        gather = np.arange(offsets[-1], dtype=np.int64) + np.repeat(start[index] - offsets[:-1],
                                                                    lengths)
        crop = StrokeSet(pool[gather] - np.float32([x0, y0]), offsets, radius[index],
                         color[index], np.zeros(len(index), np.int16), texture[index],
                         width=x1 - x0, height=y1 - y0)
        return render_strokes(crop, canvas=canvas, height=height, return_alpha=True,
                              return_shown=shown, **self.render)

    def _touching(self, box):
        x0, y0, x1, y1 = box
        b = self.boxes
        hit = (b[:, 0] < x1) & (b[:, 2] > x0) & (b[:, 1] < y1) & (b[:, 3] > y0)
        hit &= self.alive
        return np.flatnonzero(hit)

    # -------------------------------------------------------- proposals
    def prune(self, threshold=0.5):
        """Delete at once every stroke that shows less than ``threshold`` pixels,
        if the energy (of a full render without them) falls.

        The strokes that later ones hide are most of a layered painting's
        overpaint; trying them one by one would cost a render each.

        Returns
        -------
        int
            Strokes deleted (0 if none qualified or the energy would rise).
        """
        gone = self.alive & (self.shown < threshold)
        if not gone.any():
            return 0
        h, w = self.shape
        keep = np.flatnonzero(self.alive & ~gone)
        canvas, height, alpha, shown = self._draw(keep, None, (0, 0, w, h), shown=True)
        app = appearance_map(canvas, self.target, self.weights)
        wt = self.w
        delta = (wt.appearance * float(app.sum() - self.app.sum())
                 - wt.area * float(self.areas[gone].sum()) - wt.strokes * int(gone.sum())
                 + wt.coverage * int(uncovered(alpha).sum() - uncovered(self.alpha).sum()))
        if not delta < 0:
            return 0
        self.canvas, self.height, self.alpha, self.app = canvas, height, alpha, app
        self.alive[gone] = False
        self.areas[gone] = 0.0
        self.shown[:] = 0.0
        self.shown[keep] = shown
        self.energy += delta
        return int(gone.sum())

    def _pick(self, rng, live):
        """A stroke to visit: the least visible of a few random live ones."""
        some = live[rng.integers(len(live), size=min(len(live), PICK))]
        return int(some[np.argmin(self.shown[some])])

    def propose(self, rng, budget=len(TRIALS)):
        """One step of the search: add a stroke, or relax one stroke (at most
        ``budget`` trials).

        Returns
        -------
        list of (str, bool, float)
            Each trial's kind, whether it was kept and the energy after it.
        """
        live = np.flatnonzero(self.alive)
        if len(live) == 0 or rng.random() < ADD_RATE:
            change = self._new_stroke(rng)
            ok = self._try(len(self.radius), change)
            self._count("add", ok)
            return [("add", ok, self.energy)]
        return self.relax_stroke(self._pick(rng, live), rng, trials=TRIALS[:max(1, budget)])

    def _count(self, kind, ok):
        self.tried[kind] += 1
        self.accepted[kind] += bool(ok)

    def relax_stroke(self, i, rng, trials=TRIALS):
        """Relax stroke ``i`` by trial and error, as a snake.

        The strokes below and above it in its neighbourhood are rendered
        once; every trial then renders stroke ``i`` alone between them, so a
        visit costs about one proposal plus a few single-stroke renders.
        ``trials`` are tried in turn from the stroke as it is by then; the
        first kept ``delete`` ends the visit.  The colour trial is solved in
        closed form: the least-squares colour of the pixels it shows.
        """
        h, w = self.shape
        r = float(self.radius[i])
        margin = int(np.ceil(2.5 * self.move_size * r + 0.6 * r)) + 2
        bx = self.boxes[i]
        box = (max(0, int(bx[0]) - margin), max(0, int(bx[1]) - margin),
               min(w, int(bx[2]) + margin), min(h, int(bx[3]) + margin))
        x0, y0, x1, y1 = box
        index = self._touching(box)
        below_c, below_h, below_a = self._draw(index[index < i], None, box)
        above_c, above_h, above_a = self._draw(index[index > i], None, box, white=False)
        through = 1.0 - above_a
        target = self.target[y0:y1, x0:x1]
        weights = self.weights[y0:y1, x0:x1]
        out = []
        for kind in trials:
            if kind == "recolour":
                change = self._best_colour(i, box, below_c, below_h, above_c, through,
                                           target, weights)
            else:
                change = self._changed(kind, i, rng)
            if change is None:
                self._count(kind, False)
                out.append((kind, False, self.energy))
                continue
            _, p_new, r_new, c_new, t_new = change
            if p_new is None:
                c_i, h_i, a_i = below_c, below_h, np.zeros_like(below_a)
            else:
                nb = self._box(p_new, r_new)
                if nb[0] < x0 or nb[1] < y0 or nb[2] > x1 or nb[3] > y1:
                    self._count(kind, False)            # moved out of the visit's crop
                    out.append((kind, False, self.energy))
                    continue
                c_i, h_i, a_i = self._draw_one(p_new, r_new, c_new, t_new, box, below_c,
                                               below_h)
            canvas = above_c + through[..., None] * c_i
            height = above_h + through * h_i
            alpha = 1.0 - (1.0 - below_a) * (1.0 - a_i) * through
            ok = self._accept(i, change, box, canvas, height, alpha)
            if ok:
                self.shown[i] = float((through * a_i).sum())
            self._count(kind, ok)
            out.append((kind, ok, self.energy))
            if ok and p_new is None:
                break
        return out

    def _draw_one(self, points, radius, color, texture, box, canvas, height):
        x0, y0, x1, y1 = box
        one = StrokeSet(points - np.float32([x0, y0]), [0, len(points)], [radius],
                        np.asarray(color, np.float32)[None], [0], [texture],
                        width=x1 - x0, height=y1 - y0)
        return render_strokes(one, canvas=canvas, height=height, return_alpha=True,
                              **self.render)

    def _best_colour(self, i, box, below_c, below_h, above_c, through, target, weights):
        """Stroke ``i`` in the colour that best matches the source where it shows.

        With the stroke's own opacity ``a`` over the paint below ``B`` and
        under the paint above (``A`` premultiplied, ``T`` let through), a
        pixel shows ``A + T ((1 - a) B + a c)``; the weighted least-squares
        ``c`` is ``Σ w u (G - v) / Σ w u²`` with ``u = T a`` and ``v = A + T (1 - a) B``.
        """
        p, r, c, t = self.points(i), float(self.radius[i]), self.color[i], self.texture[i]
        white = self.color[i].copy()
        white[:3] = 0.0
        # The stroke in black over B shows (1 - a) B: its opacity map is B's loss.
        dark, _, a = self._draw_one(p, r, white, t, box, below_c, below_h)
        u = through * a
        v = above_c + through[..., None] * dark
        den = float((weights * u * u).sum())
        if den <= 1e-9:
            return None
        best = ((weights * u)[..., None] * (target - v)).sum(axis=(0, 1)) / den
        c = c.copy()
        c[:3] = np.clip(best, 0.0, 1.0)
        return (i, p, r, c, t)

    def _changed(self, kind, i, rng):
        p, r, c, t = self.points(i), float(self.radius[i]), self.color[i], self.texture[i]
        h, w = self.shape
        if kind == "delete":
            return (i, None, r, c, t)
        if kind == "shift":
            p = p + rng.normal(0, self.move_size * r, 2).astype(np.float32)
        elif kind == "jiggle":
            p = p + rng.normal(0, 0.5 * self.move_size * r, p.shape).astype(np.float32)
        elif kind == "resize":
            r = float(np.clip(r * np.exp(rng.normal(0, 0.25)), 0.5, 64.0))
        else:
            raise ValueError(f"unknown kind of change {kind!r}")
        p = np.stack([np.clip(p[:, 0], 0, w - 1), np.clip(p[:, 1], 0, h - 1)], -1)
        return (i, p.astype(np.float32), r, c, t)

    def _new_stroke(self, rng):
        """A stroke traced along the field from the worst of a few random pixels."""
        h, w = self.shape
        rows = rng.integers(0, h, 24)
        cols = rng.integers(0, w, 24)
        k = int(np.argmax(self.app[rows, cols]))
        y, x = int(rows[k]), int(cols[k])
        r = float(self.radii[rng.integers(len(self.radii))])
        reference = self.references[r]
        color = reference[y, x].astype(np.float32)
        lo, hi = self.lengths
        points, _ = trace_strokes(
            np.float32([[x, y]]), color[None], np.float32([r]), reference=reference,
            canvas=self.canvas, tensor=self.tensor, min_length=lo, max_length=hi,
            curvature_filter=1.0)
        opacity = float(self.color[0, 3]) if len(self.color) else 1.0
        rgba = np.append(color, np.float32(opacity)).astype(np.float32)
        texture = int(rng.integers(0, 2**32, dtype=np.uint64))
        return (len(self.radius), points.astype(np.float32), r, rgba, texture)

    def _try(self, i, change):
        """Score a change by re-rendering every stroke over its pixels; keep it if better."""
        if change is None:
            return False
        n = len(self.radius)
        p_new, r_new = change[1], change[2]
        old_box = self.boxes[i] if i < n else None
        new_box = self._box(p_new, r_new) if p_new is not None else None
        if old_box is None:
            box = new_box
        elif new_box is None:
            box = tuple(int(v) for v in old_box)
        else:
            box = (min(old_box[0], new_box[0]), min(old_box[1], new_box[1]),
                   max(old_box[2], new_box[2]), max(old_box[3], new_box[3]))
        x0, y0, x1, y1 = (int(v) for v in box)
        if x1 <= x0 or y1 <= y0:
            return False
        index = self._touching(box)
        if i == n:
            index = np.append(index, n)              # a new stroke goes on top
        elif i not in index:
            index = np.sort(np.append(index, i))
        canvas, height, alpha = self._draw(index, change, (x0, y0, x1, y1))
        return self._accept(i, change, (x0, y0, x1, y1), canvas, height, alpha)

    def _accept(self, i, change, box, canvas, height, alpha):
        """Keep ``change`` (giving ``canvas``, ``height``, ``alpha`` on ``box``) if
        the energy falls; returns whether it did."""
        x0, y0, x1, y1 = box
        n = len(self.radius)
        _, p_new, r_new, c_new, t_new = change
        app = appearance_map(canvas, self.target[y0:y1, x0:x1], self.weights[y0:y1, x0:x1])
        w = self.w
        old_area = self.areas[i] if i < n else 0.0
        new_area = stroke_area(p_new, r_new) if p_new is not None else 0.0
        d_count = (p_new is not None) - (i < n)
        delta = (w.appearance * float(app.sum() - self.app[y0:y1, x0:x1].sum())
                 + w.area * (new_area - old_area) + w.strokes * d_count
                 + w.coverage * int(uncovered(alpha).sum()
                                    - uncovered(self.alpha[y0:y1, x0:x1]).sum()))
        if not delta < 0:
            return False
        self.canvas[y0:y1, x0:x1] = canvas
        self.height[y0:y1, x0:x1] = height
        self.alpha[y0:y1, x0:x1] = alpha
        self.app[y0:y1, x0:x1] = app
        self.energy += delta
        new_box = self._box(p_new, r_new) if p_new is not None else None
        if p_new is None:
            self.alive[i] = False
            self.areas[i] = 0.0
            return True
        start = len(self.pool)
        self.pool = np.concatenate([self.pool, p_new])
        if i == n:
            self.start = np.append(self.start, start)
            self.count = np.append(self.count, len(p_new))
            self.radius = np.append(self.radius, np.float32(r_new))
            self.color = np.vstack([self.color, np.asarray(c_new, np.float32)[None]])
            self.layer = np.append(self.layer, self.layer.max(initial=0)).astype(np.int16)
            self.texture = np.append(self.texture, np.uint32(t_new))
            self.alive = np.append(self.alive, True)
            self.areas = np.append(self.areas, new_area)
            self.shown = np.append(self.shown, np.float32(new_area))
            self.boxes = np.vstack([self.boxes, np.int64(new_box)[None]])
        else:
            self.start[i], self.count[i] = start, len(p_new)
            self.radius[i], self.color[i] = r_new, c_new
            self.areas[i] = new_area
            self.boxes[i] = new_box
        return True

    # ----------------------------------------------------------- result
    def strokes(self):
        """The strokes alive, in drawing order, as a StrokeSet."""
        h, w = self.shape
        keep = np.flatnonzero(self.alive)
        lengths = self.count[keep]
        offsets = np.zeros(len(keep) + 1, np.int64)
        np.cumsum(lengths, out=offsets[1:])
        gather = np.arange(offsets[-1], dtype=np.int64) + np.repeat(
            self.start[keep] - offsets[:-1], lengths)
        return StrokeSet(self.pool[gather], offsets, self.radius[keep], self.color[keep],
                         self.layer[keep], self.texture[keep], width=w, height=h)


def _boxes_and_areas(strokes, shape):
    """:meth:`Relaxation._box` and :func:`.energy.stroke_area` of every stroke at once."""
    h, w = shape
    n = len(strokes)
    if n == 0:
        return np.zeros((0, 4), np.int64), np.zeros(0, np.float64)
    pts = strokes.points.astype(np.float64)
    starts = strokes.offsets[:-1]
    m = strokes.radius.astype(np.float64) + 1.5
    lo = np.minimum.reduceat(pts, starts, axis=0)
    hi = np.maximum.reduceat(pts, starts, axis=0)
    x0 = np.clip(np.floor(lo[:, 0] - m), 0, w).astype(np.int64)
    y0 = np.clip(np.floor(lo[:, 1] - m), 0, h).astype(np.int64)
    x1 = np.maximum(x0, np.clip(np.ceil(hi[:, 0] + m) + 1, 0, w).astype(np.int64))
    y1 = np.maximum(y0, np.clip(np.ceil(hi[:, 1] + m) + 1, 0, h).astype(np.int64))
    seg = np.hypot(*np.diff(pts, axis=0).T)
    owner = np.repeat(np.arange(n), strokes.lengths)
    inner = owner[1:] == owner[:-1]
    length = np.bincount(owner[1:][inner], weights=seg[inner], minlength=n)
    r = strokes.radius.astype(np.float64)
    return np.stack([x0, y0, x1, y1], 1), np.pi * r * r + 2.0 * r * length
