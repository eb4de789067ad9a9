"""Tests of the stroke curve (painter.spline) and the rasteriser (painter.render)."""

import numba
import numpy as np
import pytest

from painter.render import render_strokes
from painter.strokes import (
    Stroke,
    StrokeSet,
    bspline_to_bezier,
    sample_strokes,
    strokes_to_bezier,
)

H, W = 48, 80
WHITE = (1.0, 1.0, 1.0)


def make_set(*strokes, width=W, height=H):
    return StrokeSet.from_strokes(strokes, width=width, height=height)


def blank(h=H, w=W, value=1.0):
    return np.full((h, w, 3), value, np.float32), np.zeros((h, w), np.float32)


def render(strokes, canvas=None, height=None, **kw):
    c0, h0 = blank(strokes.height, strokes.width)
    return render_strokes(strokes, canvas=c0 if canvas is None else canvas,
                          height=h0 if height is None else height, **kw)


def seg_distance(shape, a, b):
    """Distance of every pixel centre (x = col, y = row) to segment a-b."""
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]].astype(np.float64)
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    t = np.clip(((xx - a[0]) * d[0] + (yy - a[1]) * d[1]) / max(d @ d, 1e-12), 0, 1)
    return np.hypot(xx - a[0] - t * d[0], yy - a[1] - t * d[1])


def coverage(out, background=1.0, paint=0.0):
    """Alpha of black paint over a uniform background, from the red channel."""
    return (background - out[..., 0]) / (background - paint)


def bspline_point(ctrl, s):
    """Clamped uniform cubic B-spline from its definition (basis functions)."""
    ctrl = np.asarray(ctrl, float)
    q = np.concatenate([ctrl[:1], ctrl[:1], ctrl, ctrl[-1:], ctrl[-1:]])
    nseg = len(q) - 3
    j = min(int(s * nseg), nseg - 1)
    t = s * nseg - j
    basis = np.array([(1 - t) ** 3, 3 * t ** 3 - 6 * t ** 2 + 4,
                      -3 * t ** 3 + 3 * t ** 2 + 3 * t + 1, t ** 3]) / 6
    return basis @ q[j:j + 4]


def bezier_point(seg, t):
    b = np.asarray(seg, float)
    return ((1 - t) ** 3 * b[0] + 3 * (1 - t) ** 2 * t * b[1] + 3 * (1 - t) * t ** 2 * b[2]
            + t ** 3 * b[3])


# ------------------------------------------------------------------ spline
def test_spline_ends_are_first_and_last_control_points():
    pts = np.array([[3.25, 4.5], [10.0, 7.0], [20.5, 3.0], [31.0, 12.75]], np.float32)
    samples, off, arc = sample_strokes(pts, np.array([0, 4]))
    assert off.tolist() == [0, len(samples)]
    np.testing.assert_array_equal(samples[0], pts[0])
    np.testing.assert_array_equal(samples[-1], pts[-1])
    bez = bspline_to_bezier(pts)
    assert bez.shape == (5, 4, 2)
    np.testing.assert_array_equal(bez[0, 0], pts[0])
    np.testing.assert_array_equal(bez[-1, 3], pts[-1])
    np.testing.assert_array_equal(bez[1:, 0], bez[:-1, 3])       # segments join


def test_bezier_matches_bspline_definition():
    rng = np.random.default_rng(3)
    for k in (2, 3, 5, 9):
        ctrl = rng.uniform(0, 50, (k, 2))
        bez = bspline_to_bezier(ctrl)
        assert len(bez) == k + 1
        for m, seg in enumerate(bez):
            for t in np.linspace(0, 1, 7):
                s = (m + t) / len(bez)
                np.testing.assert_allclose(bezier_point(seg, t), bspline_point(ctrl, s),
                                           atol=1e-4)


def test_samples_lie_on_the_curve():
    ctrl = np.array([[0, 0], [10, 0], [20, 10], [25, 25], [40, 30]], np.float32)
    samples, _, arc = sample_strokes(ctrl, np.array([0, 5]), spacing=1.0)
    dense = np.array([bspline_point(ctrl, s) for s in np.linspace(0, 1, 4001)])
    dist = np.min(np.hypot(*(samples[:, None, :] - dense[None]).transpose(2, 0, 1)), axis=1)
    assert dist.max() < 0.02
    steps = np.hypot(*np.diff(samples, axis=0).T)
    assert steps.mean() <= 1.0 and steps.max() <= 2.0
    assert arc[0] == 0 and np.all(np.diff(arc) >= 0)
    np.testing.assert_allclose(arc[-1], steps.sum(), rtol=1e-5)


def test_dab_and_straight_strokes():
    pts = np.array([[5, 5], [0, 0], [12, 9]], np.float32)
    samples, off, arc = sample_strokes(pts, np.array([0, 1, 3]))
    assert off[1] - off[0] == 1                      # a dab is one sample
    np.testing.assert_array_equal(samples[0], [5, 5])
    line = samples[off[1]:off[2]]
    cross = line[:, 0] * 9 - line[:, 1] * 12         # collinear with (0,0)-(12,9)
    np.testing.assert_allclose(cross, 0, atol=1e-4)
    np.testing.assert_allclose(arc[off[2] - 1], 15.0, rtol=1e-5)
    assert np.all(np.diff(line[:, 0]) > 0)           # monotone along the segment
    bez = bspline_to_bezier([[5, 5]])
    assert bez.shape == (1, 4, 2) and np.all(bez == 5)


def test_sampling_is_vectorised_consistently():
    rng = np.random.default_rng(0)
    lengths = [1, 2, 5, 3, 16]
    pts = rng.uniform(0, 60, (sum(lengths), 2)).astype(np.float32)
    off = np.concatenate([[0], np.cumsum(lengths)])
    samples, s_off, arc = sample_strokes(pts, off, spacing=[1.0, 2.0, 1.5, 1.0, 3.0])
    for i, sp in enumerate([1.0, 2.0, 1.5, 1.0, 3.0]):
        one, o1, a1 = sample_strokes(pts[off[i]:off[i + 1]], [0, lengths[i]], spacing=sp)
        np.testing.assert_array_equal(samples[s_off[i]:s_off[i + 1]], one)
        np.testing.assert_array_equal(arc[s_off[i]:s_off[i + 1]], a1)
    bez, seg_off = strokes_to_bezier(pts, off)
    for i in range(len(lengths)):
        np.testing.assert_array_equal(bez[seg_off[i]:seg_off[i + 1]],
                                      bspline_to_bezier(pts[off[i]:off[i + 1]]))


def test_sample_strokes_rejects_bad_input():
    with pytest.raises(ValueError, match="offsets"):
        sample_strokes(np.zeros((3, 2), np.float32), np.array([0, 2]))
    with pytest.raises(ValueError, match="spacing"):
        sample_strokes(np.zeros((2, 2), np.float32), np.array([0, 2]), spacing=0)
    with pytest.raises(ValueError, match="finite"):
        sample_strokes(np.array([[0, np.nan]], np.float32), np.array([0, 1]))


# ------------------------------------------------------------------ render
def test_horizontal_stroke_covers_its_band_and_nothing_else():
    r = 5.0
    s = make_set(Stroke(points=((15.0, 20.0), (40.0, 20.0), (65.0, 20.0)), radius=r,
                        color=(0.0, 0.0, 0.0, 1.0)))
    canvas, height = blank()
    canvas[..., 1] = 0.5                                 # something to leave alone
    out, out_h = render_strokes(s, canvas=canvas, height=height, bristle=0.0)
    d = seg_distance((H, W), (15, 20), (65, 20))
    alpha = coverage(out)
    assert alpha[d <= r - 1].min() > 0.99
    far = d >= r + 1
    np.testing.assert_array_equal(out[far], canvas[far])
    np.testing.assert_array_equal(out_h[far], 0.0)
    # The anti-aliased edge is a ramp of about one pixel.
    ring = (d > r - 0.4) & (d < r + 0.4)
    np.testing.assert_allclose(alpha[ring], np.clip(r + 0.5 - d[ring], 0, 1), atol=0.02)


def test_dab_is_a_round_disc():
    r = 6.0
    cx, cy = 30.3, 22.6
    out, _ = render(make_set(Stroke(points=((cx, cy),), radius=r, color=(0, 0, 0, 1))),
                    bristle=0.0)
    yy, xx = np.mgrid[0:H, 0:W]
    d = np.hypot(xx - cx, yy - cy)
    np.testing.assert_allclose(coverage(out), np.clip(r + 0.5 - d, 0, 1), atol=1e-5)


def polyline_distance(shape, pts):
    d = np.full(shape, np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        d = np.minimum(d, seg_distance(shape, a, b))
    return d


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sharp_bends_are_covered_exactly(seed):
    # Strokes that turn by up to ~90 degrees per control point, with brushes
    # wider than their bends: coverage must still follow the distance to the
    # spline (to within the polyline tolerance, about 0.2 px; a hole would
    # show as an error near 1).
    rng = np.random.default_rng(seed)
    h = w = 64
    for _ in range(8):
        r = float(rng.choice([1.5, 4.0, 9.0]))
        ang = np.cumsum(rng.normal(0, 1.0, int(rng.integers(3, 9))))
        pts = 32 + np.cumsum(np.stack([np.cos(ang), np.sin(ang)], 1) * r, axis=0)
        pts -= pts.mean(axis=0) - 32
        s = make_set(Stroke(points=tuple(map(tuple, pts)), radius=r, color=(0, 0, 0, 1)),
                     width=w, height=h)
        out, _ = render(s, bristle=0.0)
        dense, _, _ = sample_strokes(s.points, s.offsets, spacing=0.05, tolerance=0.005)
        want = np.clip(r + 0.5 - polyline_distance((h, w), dense.astype(float)), 0, 1)
        np.testing.assert_allclose(coverage(out), want, atol=0.3)


def test_later_strokes_paint_over_earlier_ones():
    red = Stroke(points=((10.0, 24.0), (70.0, 24.0)), radius=6, color=(1, 0, 0, 1))
    blue = Stroke(points=((40.0, 5.0), (40.0, 43.0)), radius=6, color=(0, 0, 1, 1))
    s = make_set(red, blue)
    out, _ = render(s, bristle=0.0)
    np.testing.assert_allclose(out[24, 40], [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(out[24, 15], [1, 0, 0], atol=1e-6)
    flipped, _ = render(s.take([1, 0]), bristle=0.0)
    np.testing.assert_allclose(flipped[24, 40], [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(flipped[10, 40], [0, 0, 1], atol=1e-6)


def test_half_opacity_blends_half_way():
    s = make_set(Stroke(points=((10.0, 24.0), (70.0, 24.0)), radius=6,
                        color=(0.2, 0.4, 0.6, 0.5)))
    canvas, height = blank(value=0.8)
    out, _ = render_strokes(s, canvas=canvas, height=height, bristle=0.0)
    np.testing.assert_allclose(out[24, 40], [0.5, 0.6, 0.7], atol=1e-6)
    np.testing.assert_allclose(out[24, 40], 0.5 * np.array([0.2, 0.4, 0.6]) + 0.5 * 0.8,
                               atol=1e-6)


def test_self_overlapping_stroke_composites_once():
    # A stroke that doubles back over itself.
    s = make_set(Stroke(points=((10.0, 24.0), (40.0, 24.0), (70.0, 24.0), (40.0, 24.0),
                                (10.0, 24.0)), radius=5, color=(0, 0, 0, 0.5)))
    out, _ = render(s, bristle=0.0)
    np.testing.assert_allclose(out[24, 30], 0.5, atol=1e-6)


def test_bristles_streak_along_the_stroke():
    r = 10.0
    s = make_set(Stroke(points=tuple((x, 40.0) for x in np.arange(10, 191, r)), radius=r,
                        color=(0, 0, 0, 1), texture=7), width=200, height=80)
    out, _ = render(s, bristle=1.0)
    body = coverage(out)[40 - 8:40 + 9, 40:160]          # well inside the stroke
    across = body.std(axis=0).mean()                     # variation over v
    along = np.abs(np.diff(body, axis=1)).mean()         # change per pixel along u
    assert across > 0.1
    assert along < 0.5 * np.abs(np.diff(body, axis=0)).mean()
    assert body.mean() > 0.5                             # mostly paint, some gaps
    solid, _ = render(s, bristle=0.0)
    assert coverage(solid)[40 - 8:40 + 9, 40:160].min() > 0.999
    # Different seeds, different bristles.
    other, _ = render(make_set(Stroke(points=s[0].points, radius=r, color=(0, 0, 0, 1),
                                      texture=8), width=200, height=80), bristle=1.0)
    assert not np.array_equal(other, out)


def test_texture_scale_makes_coarser_streaks():
    r = 12.0
    pts = tuple((x, 40.0) for x in np.arange(10, 191, r))
    s = make_set(Stroke(points=pts, radius=r, color=(0, 0, 0, 1), texture=3), width=200,
                 height=80)
    changes = []
    for scale in (0.5, 3.0):
        out, _ = render(s, bristle=1.0, texture_scale=scale)
        prof = coverage(out)[40 - 10:40 + 11, 40:160]
        changes.append(np.abs(np.diff(prof, axis=0)).mean())
    assert changes[0] > 1.5 * changes[1]


def test_height_field_is_raised_inside_strokes():
    s = make_set(Stroke(points=((10.0, 24.0), (70.0, 24.0)), radius=8, color=(0, 0, 0, 1)))
    _, h = render(s, bristle=0.0, brush_height=0.0, stroke_height=1.0)
    assert h[24, 40] == pytest.approx(1.0, abs=1e-6)     # body profile sqrt(1 - v^2)
    assert h[24 - 4, 40] == pytest.approx(np.sqrt(1 - 0.25), abs=1e-5)
    assert h[24, 40] > h[24 - 7, 40] > 0
    assert np.all(h[:10] == 0) and np.all(h[40:] == 0)
    _, textured = render(s, bristle=0.6, brush_height=0.8, stroke_height=0.5)
    inside = textured[24 - 6:24 + 7, 20:60]
    assert inside.min() > 0 and inside.std() > 0.02        # bristle relief
    assert np.all(textured[:10] == 0)
    _, flat = render(s, bristle=0.6, brush_height=0.0, stroke_height=0.0)
    assert np.all(flat == 0)                                # no relief, no shading


def test_new_stroke_edges_cut_into_old_paint():
    first = Stroke(points=((5.0, 24.0), (75.0, 24.0)), radius=16, color=(0, 0, 0, 1))
    second = Stroke(points=((40.0, 24.0),), radius=6, color=(1, 1, 1, 1))
    _, h = render(make_set(first, second), bristle=0.0, brush_height=0.0, stroke_height=1.0)
    assert h[24, 40] == pytest.approx(1.0, abs=1e-6)       # top of the dab
    assert h[24, 46] < h[24, 49] - 0.3                     # a step at the dab's edge


def test_rendering_is_deterministic_and_thread_independent():
    rng = np.random.default_rng(5)
    n = 60
    lengths = rng.integers(1, 8, n)
    pts = rng.uniform(-10, 90, (lengths.sum(), 2))
    s = StrokeSet(pts, np.concatenate([[0], np.cumsum(lengths)]), rng.uniform(1, 7, n),
                  rng.uniform(0, 1, (n, 4)), np.zeros(n), rng.integers(0, 2**32, n),
                  width=W, height=H)
    a = render(s)
    b = render(s)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        c = render(s)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(a[0], c[0])
    np.testing.assert_array_equal(a[1], c[1])


def test_inputs_are_not_mutated():
    s = make_set(Stroke(points=((10.0, 24.0), (70.0, 24.0)), radius=6, color=(1, 0, 0, 1)))
    canvas, height = blank()
    c0, h0, pts0 = canvas.copy(), height.copy(), s.points.copy()
    out, out_h = render_strokes(s, canvas=canvas, height=height)
    np.testing.assert_array_equal(canvas, c0)
    np.testing.assert_array_equal(height, h0)
    np.testing.assert_array_equal(s.points, pts0)
    assert out is not canvas and out_h is not height
    assert out.dtype == np.float32 and out_h.dtype == np.float32
    assert out.shape == canvas.shape and out_h.shape == height.shape


def test_per_stroke_parameters():
    a = Stroke(points=((10.0, 12.0), (70.0, 12.0)), radius=6, color=(0, 0, 0, 1), texture=1)
    b = Stroke(points=((10.0, 34.0), (70.0, 34.0)), radius=6, color=(0, 0, 0, 1), texture=1)
    s = make_set(a, b)
    out, h = render(s, bristle=[0.0, 1.0], texture_scale=[1.0, 2.0],
                    brush_height=np.array([0.0, 1.0]), stroke_height=[0.5, 0.0])
    assert coverage(out)[12 - 4:12 + 5, 20:60].min() > 0.999   # stroke 0: solid
    assert coverage(out)[34 - 4:34 + 5, 20:60].std() > 0.05    # stroke 1: bristles
    assert h[12, 40] == pytest.approx(0.5, abs=1e-6)
    with pytest.raises(ValueError, match="bristle"):
        render(s, bristle=[0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="texture_scale"):
        render(s, texture_scale=0.0)
    with pytest.raises(ValueError, match="brush_height"):
        render(s, brush_height=-1.0)


def test_strokes_outside_or_across_the_border():
    s = make_set(Stroke(points=((-30.0, -30.0),), radius=5, color=(0, 0, 0, 1)),
                 Stroke(points=((-20.0, 24.0), (100.0, 24.0)), radius=4, color=(0, 0, 0, 1)),
                 Stroke(points=((40.0, 60.0), (40.0, 44.0)), radius=3, color=(0, 0, 0, 1)))
    out, _ = render(s, bristle=0.0)
    assert coverage(out)[24, 0] > 0.99 and coverage(out)[24, W - 1] > 0.99
    assert coverage(out)[47, 40] > 0.99
    assert coverage(out)[0, 0] == 0


def test_empty_set_and_bad_arguments():
    canvas, height = blank()
    out, out_h = render_strokes(StrokeSet.empty(width=W, height=H), canvas=canvas,
                                height=height)
    np.testing.assert_array_equal(out, canvas)
    assert out is not canvas
    s = make_set(Stroke(points=((10.0, 10.0),), radius=3, color=(0, 0, 0, 1)))
    with pytest.raises(ValueError, match="canvas"):
        render_strokes(s, canvas=canvas[..., 0], height=height)
    with pytest.raises(ValueError, match="height"):
        render_strokes(s, canvas=canvas, height=height[:5])
    bad = make_set(Stroke(points=((10.0, 10.0),), radius=-3, color=(0, 0, 0, 1)))
    with pytest.raises(ValueError, match="radi"):
        render_strokes(bad, canvas=canvas, height=height)
