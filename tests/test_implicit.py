"""Kagaya's implicit renderer (§5.4.2) and the layer composition with falloff."""

import numpy as np
import pytest
from painter_synth import shape_id

import painter
from painter.errors import StyleError
from painter.render.implicit import render_implicit
from painter.render.layers import composite_layer, falloff_alpha
from painter.strokes.strokeset import StrokeSet
from painter.style import PRESETS, Style, propagate_styles


def _tensor(shape, degrees):
    """A constant edge tensor whose major eigenvector is at ``degrees``."""
    theta = np.radians(2 * degrees)
    t = np.zeros(shape + (2,), np.float32)
    t[..., 0], t[..., 1] = np.cos(theta), np.sin(theta)
    return t


def _dots(shape, spacing=9, radius=2.5, seed=0):
    """Discs of random colours on a jittered grid."""
    rng = np.random.default_rng(seed)
    h, w = shape
    yy, xx = np.mgrid[spacing // 2:h:spacing, spacing // 2:w:spacing]
    pts = np.c_[xx.ravel(), yy.ravel()].astype(np.float32)
    pts += rng.uniform(-2, 2, pts.shape).astype(np.float32)
    n = len(pts)
    color = np.c_[rng.random((n, 3)), np.ones(n)]
    return StrokeSet(pts, np.arange(n + 1), np.full(n, radius), color, np.zeros(n),
                     rng.integers(0, 2**32, n), width=w, height=h)


def _correlation_length(image, axis):
    """Lag at which the mean autocorrelation along ``axis`` drops below 1/2."""
    grey = image.mean(axis=2) - image.mean()
    grey = np.moveaxis(grey, axis, -1)
    spec = np.fft.rfft(grey, n=2 * grey.shape[-1], axis=-1)
    ac = np.fft.irfft(spec * np.conj(spec), axis=-1)[..., :grey.shape[-1]].mean(axis=0)
    ac = ac / ac[0]
    below = np.flatnonzero(ac < 0.5)
    return int(below[0]) if len(below) else grey.shape[-1]


@pytest.mark.parametrize("shape", [(96, 128), (101, 77)], ids=shape_id)
def test_no_warp_draws_dots_and_a_long_warp_streaks_along_the_field(shape):
    strokes = _dots(shape)
    tensor = _tensor(shape, 0.0)                      # field along x
    dots = render_implicit(strokes, tensor, warp_length=0.0, steps=8)
    along0, across0 = (_correlation_length(dots.color, 1), _correlation_length(dots.color, 0))
    assert 0.7 <= along0 / across0 <= 1.4           # round dots: isotropic
    # Each disc is where its stroke was put, nothing else is painted.
    assert dots.coverage[dots.coverage > 0].size < 0.6 * dots.coverage.size
    streaks = render_implicit(strokes, tensor, warp_length=1.5, steps=8)
    along, across = (_correlation_length(streaks.color, 1), _correlation_length(streaks.color, 0))
    assert along >= 2.5 * across and along >= 2 * along0
    assert streaks.coverage.mean() > dots.coverage.mean() + 0.2   # paint spread out
    # The field turned by 90 degrees turns the streaks.
    turned = render_implicit(strokes, _tensor(shape, 90.0), warp_length=1.5, steps=8)
    assert _correlation_length(turned.color, 0) >= 2.5 * _correlation_length(turned.color, 1)


def test_streak_length_grows_with_warp_length_and_steps():
    shape = (80, 160)
    strokes = _dots(shape, spacing=20, radius=2.0)
    tensor = _tensor(shape, 0.0)
    widths = []
    for length, steps in [(0.5, 4), (1.0, 4), (1.0, 8)]:
        layer = render_implicit(strokes, tensor, warp_length=length, steps=steps)
        widths.append(layer.coverage.sum())
    assert widths[0] < widths[1] < widths[2]


def test_strokes_keep_their_colours_and_the_ordering_decides_overlaps():
    shape = (40, 60)
    pts = np.float32([[25, 20], [35, 20]])
    color = np.float32([[1, 0, 0, 1], [0, 0, 1, 1]])
    s = StrokeSet(pts, [0, 1, 2], [3, 3], color, [0, 0], [1, 2], width=60, height=40)
    for filter in ("linear", "nearest"):
        layer = render_implicit(s, _tensor(shape, 0.0), warp_length=1.0, steps=12,
                                filter=filter)
        painted = layer.coverage > 0
        rgb = layer.color[painted]
        # Colour selection, not blending: no purple where the two meet
        # (nearest filtering keeps every painted pixel pure).
        pure = (rgb.max(axis=1) - rgb.min(axis=1)) > 0.95
        assert pure.mean() > (0.999 if filter == "nearest" else 0.8)
        # The stroke drawn later (blue) is on top where they overlap.
        assert layer.color[20, 30, 2] == 1.0 and layer.color[20, 30, 0] == 0.0
        assert layer.color[20, 14, 0] == 1.0 and layer.color[20, 46, 2] == 1.0


def test_regions_keep_implicit_strokes_inside():
    shape = (60, 90)
    labels = np.zeros(shape, np.int32)
    labels[:, 45:] = 1
    strokes = _dots(shape, spacing=10, radius=3.0)
    layer = render_implicit(strokes, _tensor(shape, 0.0), warp_length=2.0, steps=10,
                            clip=labels)
    seeds = strokes.points[strokes.offsets[:-1]]
    left_colors = strokes.color[seeds[:, 0] < 44.5, :3]
    right = layer.color[:, 46:][layer.coverage[:, 46:] > 0]
    # No colour of a left stroke shows in the right region.
    d = np.abs(right[:, None, :] - left_colors[None]).sum(-1).min(axis=1)
    assert d.min() > 1e-4


def test_falloff_alpha_follows_compositelayers():
    a = np.linspace(0, 1, 11, dtype=np.float32)[None]
    np.testing.assert_allclose(falloff_alpha(a, opacity=1.0, falloff=0.0), a, atol=1e-6)
    half = falloff_alpha(a, opacity=0.5, falloff=0.0)
    np.testing.assert_allclose(half, np.minimum(a, 0.5), atol=1e-6)     # capped at α_init
    high = falloff_alpha(a, opacity=1.0, falloff=0.6)
    assert np.all(high[a <= 0.6] == 0) and high[0, -1] == pytest.approx(1.0)
    np.testing.assert_allclose(high[a > 0.6], (a[a > 0.6] - 0.6) / 0.4, atol=1e-6)


def test_falloff_zero_blends_everything_and_a_large_one_only_stroke_cores():
    canvas = np.zeros((1, 5, 3), np.float32)
    height = np.zeros((1, 5), np.float32)
    color = np.ones((1, 5, 3), np.float32)
    alpha = np.float32([[0.0, 0.2, 0.5, 0.8, 1.0]])
    low, _ = composite_layer(canvas, height, color, alpha, height, opacity=1.0, falloff=0.0)
    high, _ = composite_layer(canvas, height, color, alpha, height, opacity=1.0, falloff=0.9)
    np.testing.assert_allclose(low[0, :, 0], alpha[0], atol=1e-6)
    assert np.all(high[0, :4, 0] == 0) and high[0, 4, 0] == pytest.approx(1.0)
    bottom, _ = composite_layer(canvas, height, color, alpha, height, opacity=0.5,
                                falloff=0.9, bottom=True)
    np.testing.assert_allclose(bottom[0, :, 0], alpha[0], atol=1e-6)   # copied
    masked, _ = composite_layer(canvas, height, color, alpha, height, opacity=1.0,
                                falloff=0.0, mask=np.array([[True] * 3 + [False] * 2]))
    assert np.all(masked[0, 3:] == 0)


def test_falloff_in_a_painting_keeps_faded_edges_off(chelsea_small):
    base = Style(stroke_size=12, layers=2, threshold=60, opacity=0.6)
    plain = painter.paint(chelsea_small, base, seed=3, lighting=False)
    assert plain.to_png() == painter.paint(chelsea_small, base.replace(falloff=0.0), seed=3,
                                           lighting=False).to_png()
    steep = painter.paint(chelsea_small, base.replace(falloff=0.9), seed=3, lighting=False)
    first = painter.paint(chelsea_small, base.replace(layers=1), seed=3, lighting=False)
    # With a steep falloff the second layer changes less of the first.
    change = lambda p: np.abs(p.unlit - first.unlit).sum(axis=2)        # noqa: E731
    assert change(steep).sum() < 0.8 * change(plain).sum()
    for name in ("impressionist-implicit", "kagaya-impressionism-implicit"):
        style = PRESETS[name].style
        low = painter.paint(chelsea_small, style.replace(falloff=0.0), seed=3, lighting=False)
        hi = painter.paint(chelsea_small, style.replace(falloff=0.9), seed=3, lighting=False)
        assert low.to_png() != hi.to_png()


def test_implicit_painting_same_seed_same_bytes_and_lit(odd_shape, photo_at):
    image = photo_at(odd_shape)
    style = PRESETS["kagaya-impressionism-implicit"].style
    a = painter.paint(image, style, seed=5)
    b = painter.paint(image, style, seed=5)
    c = painter.paint(image, style, seed=6)
    assert a.canvas.shape == image.shape and a.canvas.dtype == np.float32
    assert a.to_png() == b.to_png() and a.to_png() != c.to_png()
    assert 0 <= a.canvas.min() and a.canvas.max() <= 1
    assert np.abs(a.unlit - image).mean() < 0.5 * np.abs(1 - image).mean()
    # Lighting shades the intensity height field.
    assert a.height.std() > 0 and np.abs(a.canvas - a.unlit).mean() > 1e-3
    spline = painter.paint(image, style.replace(renderer="spline"), seed=5)
    assert spline.to_png() != a.to_png()


def test_renderer_choice_per_region_stays_in_its_region(photo_at):
    image = photo_at((90, 140))
    labels = np.zeros((90, 140), np.int32)
    labels[:, 70:] = 1
    base = Style(stroke_size=10, layers=1, threshold=0, min_length=2, max_length=8,
                 bristle=0.0, brush_height=0.0, direction_source="gradient",
                 warp_length=1.0, warp_steps=6)
    kw = dict(seed=2, lighting=False, regions=labels, ordering="rgb-min")
    mixed = painter.paint(image, propagate_styles(
        labels, {0: base, 1: base.replace(renderer="implicit")}), **kw)
    spline = painter.paint(image, base, **kw)
    implicit = painter.paint(image, base.replace(renderer="implicit"), **kw)
    left, right = labels == 0, labels == 1
    np.testing.assert_allclose(mixed.unlit[left], spline.unlit[left], atol=1e-5)
    np.testing.assert_allclose(mixed.unlit[right], implicit.unlit[right], atol=1e-5)
    assert np.abs(spline.unlit[right] - implicit.unlit[right]).mean() > 0.01


def test_an_unassigned_region_takes_one_renderer_whole():
    labels = np.zeros((40, 90), np.int32)
    labels[:, 30:60] = 1
    labels[:, 60:] = 2
    styles = {0: Style(opacity=0.9), 2: Style(renderer="implicit", opacity=0.5)}
    m = propagate_styles(labels, styles)
    renderer = m.field("renderer")
    assert np.all(renderer[labels == 0] == 0) and np.all(renderer[labels == 2] == 1)
    assert len(np.unique(renderer[labels == 1])) == 1          # not split inside
    assert 0.5 < m.field("opacity")[labels == 1].mean() < 0.9  # numbers still diffuse


@pytest.mark.parametrize("field, value", [("renderer", "oil"), ("warp_length", -1),
                                          ("warp_steps", 2.5), ("fg_threshold", 1.0),
                                          ("falloff", 1.0), ("warp_filter", "cubic")])
def test_bad_renderer_parameters_name_the_field(field, value):
    with pytest.raises(StyleError, match=field) as err:
        Style(**{field: value})
    assert err.value.field == field


def test_render_implicit_rejects_bad_arguments():
    s = _dots((20, 20))
    t = _tensor((20, 20), 0.0)
    with pytest.raises(StyleError, match="filter"):
        render_implicit(s, t, warp_length=1.0, steps=2, filter="cubic")
    with pytest.raises(StyleError, match="warp_length"):
        render_implicit(s, t, warp_length=-1.0, steps=2)
    with pytest.raises(StyleError, match="steps"):
        render_implicit(s, t, warp_length=1.0, steps=-1)
    with pytest.raises(ValueError, match="tensor"):
        render_implicit(s, t[..., 0], warp_length=1.0, steps=2)


def test_region_styles_of_the_studio_carry_the_renderer(photo_at):
    from painter import studio
    from painter.regions import RegionMap

    image = photo_at((120, 181))
    labels = np.zeros(image.shape[:2], np.int32)
    labels[:, 90:] = 1
    regions = RegionMap.from_labels(labels)
    base = PRESETS["van-gogh"].style
    styles = {0: base, 1: base.replace(renderer="implicit", warp_length=1.5)}
    kw = dict(seed=1, max_size=90, lighting=False)
    mixed = studio.paint_designed(image, base, regions=regions, region_styles=styles, **kw)
    spline = studio.paint_designed(image, base, regions=regions, region_styles={0: base},
                                   **kw)
    small = regions.resized(mixed.canvas.shape[:2]).labels
    left, right = small == 0, small == 1
    np.testing.assert_allclose(mixed.unlit[left], spline.unlit[left], atol=1e-5)
    assert np.abs(mixed.unlit[right] - spline.unlit[right]).mean() > 0.01
