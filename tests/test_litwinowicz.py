"""Litwinowicz's short, edge-clipped strokes (painter.painters.litwinowicz)."""

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id

from painter.errors import PaintingCancelled, StyleError
from painter.painters.litwinowicz import (
    PRESETS,
    LitwinowiczParams,
    clip_strokes,
    edge_magnitude,
    paint_litwinowicz,
    plan_strokes,
)
from painter.painters.registry import get_painter, paint_with
from painter.search import ParameterSpace

P = LitwinowiczParams
H, W = 101, 157


def _step(signed):
    """A sharp step, dark where ``signed < 0`` and light where > 0, anti-aliased
    over one pixel so that a slanted or curved edge sits where ``signed`` is 0."""
    img = 0.15 + 0.7 * np.clip(signed + 0.5, 0.0, 1.0)
    return np.repeat(img[..., None], 3, axis=2).astype(np.float32)


_YY, _XX = np.mgrid[0:H, 0:W].astype(np.float64)
#: Signed distances (in pixels, up to a factor) to sharp edges: a vertical step
#: between two pixel columns, a slanted one and a disk.
EDGES = {
    "vertical": lambda x, y: x - 60.5,
    "slanted": lambda x, y: (x - 0.37 * y - 50.2) / np.hypot(1, 0.37),
    "disk": lambda x, y: np.hypot(x - 78.3, y - 50.6) - 30.4,
}


def _crossing(strokes, signed, band):
    """Strokes with points farther than ``band`` on both sides of the edge."""
    pts = strokes.points.astype(np.float64)
    d = signed(pts[:, 0], pts[:, 1])
    start = strokes.offsets[:-1]
    return (np.maximum.reduceat(d, start) > band) & (np.minimum.reduceat(d, start) < -band)


#: Strokes that all want to cross: long, in every direction, on a dense grid.
CROSSING = dict(stroke_length=30.0, angle_jitter=90.0, spacing=2.0, base_angle=0.0)


# -------------------------------------------------------------- the property
@pytest.mark.parametrize("direction_source", [0, 1], ids=["gradient", "edge-field"])
@pytest.mark.parametrize("edge", list(EDGES))
def test_strokes_never_cross_a_strong_edge(edge, direction_source):
    signed = EDGES[edge]
    image = _step(signed(_XX, _YY))
    # The vertical step lies exactly between two pixel columns: no tolerance.
    # A slanted or curved step on the pixel grid is located only to within a
    # fraction of a pixel, so points within 0.4 px of it belong to neither side.
    band = 0.0 if edge == "vertical" else 0.4
    params = P(direction_source=direction_source, **CROSSING)
    for blur in (0.5, 1.0, 2.0):
        strokes = plan_strokes(image, params.replace(edge_blur=blur), rng=3)
        assert len(strokes) == 51 * 79
        assert not _crossing(strokes, signed, band).any(), blur
    # Without clipping the same strokes do cross (the test can fail).
    free = plan_strokes(image, params.replace(clip_edges=0), rng=3)
    assert _crossing(free, signed, band).sum() > 100
    # Clipping costs length only near the edge: strokes whose centre lies
    # farther from it than their half length (and the blur) are untouched.
    clipped = plan_strokes(image, params, rng=3)
    centre = (free.points[free.offsets[:-1]] + free.points[free.offsets[1:] - 1]) / 2
    half = np.linalg.norm(free.points[free.offsets[1:] - 1] - centre, axis=1)
    far = np.abs(signed(centre[:, 0].astype(float), centre[:, 1].astype(float))) > half + 4
    assert far.sum() > 1000
    assert all(clipped[i] == free[i] for i in np.flatnonzero(far)[::7])


def test_strokes_grow_to_the_edge_from_both_sides():
    """A stroke stops at the crest, not somewhere before it: the ends of the
    strokes clipped by a vertical step lie within about a pixel of it."""
    image = _step(EDGES["vertical"](_XX, _YY))
    magnitude = edge_magnitude(image, sigma=1.0)
    centres = np.array([[50.0, 40.0], [71.0, 40.0]], np.float32)
    ends = clip_strokes(centres, np.array([[1, 0], [1, 0]], np.float32), [20.0, 20.0],
                        magnitude, threshold=0.04)
    left, right = ends[0], ends[1]
    assert left[0, 0] == pytest.approx(30.0) and 59.0 <= left[1, 0] < 60.5
    assert 60.5 < right[0, 0] <= 62.0 and right[1, 0] == pytest.approx(91.0)
    # A weak ridge (below the threshold) does not stop a stroke.
    free = clip_strokes(centres, np.array([[1, 0], [1, 0]], np.float32), [20.0, 20.0],
                        magnitude * 0.1, threshold=0.04)
    assert free[0, 1, 0] == pytest.approx(70.0)


def test_strokes_follow_the_edges_of_the_photo(photo_at):
    """With angle jitter off, strokes lie along the gradient's normal."""
    image = photo_at((96, 128), "coffee")
    params = P(angle_jitter=0.0, clip_edges=0, stroke_length=8.0, length_jitter=0.0)
    strokes = plan_strokes(image, params, rng=0)
    from painter.fields.gradients import blur, luminance, sobel_gradients
    gx, gy = sobel_gradients(blur(luminance(image), params.field_blur))
    two = strokes.lengths == 2
    a = strokes.points[strokes.offsets[:-1][two]]
    b = strokes.points[strokes.offsets[:-1][two] + 1]
    centre = np.rint((a + b) / 2).astype(int)
    g = np.stack([gx[centre[:, 1], centre[:, 0]], gy[centre[:, 1], centre[:, 0]]], 1)
    strong = np.hypot(g[:, 0], g[:, 1]) > 0.02
    d = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    cos = np.abs(np.sum(d[strong] * g[strong], 1)) / np.hypot(g[strong, 0], g[strong, 1])
    assert strong.sum() > 100 and np.percentile(cos, 95) < 0.05


def test_colour_and_angle_perturbations():
    flat = np.full((40, 60, 3), 0.5, np.float32)
    plain = plan_strokes(flat, P(jitter_rgb=0, jitter_intensity=0, angle_jitter=0), rng=1)
    assert np.allclose(plain.color[:, :3], 0.5)
    d = plain.points[plain.offsets[:-1] + 1] - plain.points[plain.offsets[:-1]]
    assert np.allclose(np.degrees(np.arctan2(-d[:, 1], d[:, 0])) % 180, 45, atol=1e-3)
    wild = plan_strokes(flat, P(jitter_rgb=0.1, jitter_intensity=0.2, angle_jitter=30), rng=1)
    spread = wild.color[:, :3] - 0.5
    assert np.abs(spread).max() <= 0.5 * 0.2 + 0.1 + 1e-5 and spread.std() > 0.03
    d = wild.points[wild.offsets[:-1] + 1] - wild.points[wild.offsets[:-1]]
    angle = np.degrees(np.arctan2(-d[:, 1], d[:, 0])) % 180
    assert angle.min() >= 15 - 1e-3 and angle.max() <= 75 + 1e-3 and angle.std() > 10


def test_jittered_grid_covers_the_canvas(odd_shape):
    image = np.full(odd_shape + (3,), 0.3, np.float32)
    strokes = plan_strokes(image, P(spacing=4.0), rng=2)
    centres = (strokes.points[strokes.offsets[:-1]] + strokes.points[strokes.offsets[1:] - 1]) / 2
    h, w = odd_shape
    assert len(strokes) == -(-w // 4) * -(-h // 4)
    assert centres[:, 0].min() >= 0 and centres[:, 0].max() <= w - 1
    assert centres[:, 1].min() >= 0 and centres[:, 1].max() <= h - 1
    counts, _, _ = np.histogram2d(centres[:, 0], centres[:, 1], bins=(w // 8, h // 8))
    assert counts.min() > 0


# ---------------------------------------------------------------- painting
@pytest.mark.parametrize("shape", ODD_SHAPES, ids=shape_id)
def test_paints_odd_sizes_and_same_seed_gives_same_bytes(photo_at, shape):
    image = photo_at(shape, "astronaut")
    before = image.copy()
    a = paint_with("litwinowicz", image, seed=7)
    assert np.array_equal(image, before)
    assert a.canvas.shape == image.shape and a.canvas.dtype == np.float32
    assert a.painter == "litwinowicz" and a.params == PRESETS["classic"].params
    assert a.to_png() == paint_with("litwinowicz", image, seed=7).to_png()
    assert a.strokes_json() == paint_with("litwinowicz", image, seed=7).strokes_json()
    assert a.to_png() != paint_with("litwinowicz", image, seed=8).to_png()
    # The painting looks like the photo: most of the canvas is covered.
    assert np.mean(np.abs(a.unlit - image)) < 0.12
    assert np.mean(np.all(a.unlit == 1.0, axis=2)) < 0.02


def test_lighting_and_ordering_options(photo_at):
    image = photo_at((60, 90), "coffee")
    lit = paint_litwinowicz(image, seed=1)
    unlit = paint_litwinowicz(image, seed=1, lighting=False)
    assert np.array_equal(lit.unlit, unlit.canvas) and not np.array_equal(lit.canvas,
                                                                          unlit.canvas)
    flat = paint_litwinowicz(image, P(brush_height=0, stroke_height=0), seed=1)
    assert np.array_equal(flat.canvas, flat.unlit)
    # Random order by default: not the grid's row-by-row order.
    s = lit.strokes
    centre_y = (s.points[s.offsets[:-1], 1] + s.points[s.offsets[1:] - 1, 1]) / 2
    assert 0.4 < np.mean(np.diff(centre_y) >= 0) < 0.6
    dark_last = paint_litwinowicz(image, seed=1, ordering="rgb-min")
    lum = dark_last.strokes.color[:, :3].sum(1)
    assert lum[-len(lum) // 10:].mean() < lum[:len(lum) // 10].mean()


@pytest.mark.parametrize("name", list(PRESETS))
def test_presets_paint_differently(photo_at, name):
    image = photo_at((48, 64), "astronaut")
    spec = get_painter("litwinowicz")
    painting = spec.paint(image, seed=0, preset=name)
    assert painting.params == PRESETS[name].params
    if name != "classic":
        assert painting.to_png() != spec.paint(image, seed=0, preset="classic").to_png()


def test_progress_and_cancel(photo_at):
    image = photo_at((40, 50), "coffee")
    seen = []
    paint_litwinowicz(image, seed=0, progress=lambda f, s: seen.append(f))
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)

    def stop(fraction, stage):
        raise RuntimeError("stop")

    with pytest.raises(PaintingCancelled):
        paint_litwinowicz(image, seed=0, progress=stop)


# -------------------------------------------------------------- parameters
@pytest.mark.parametrize("field, bad", [
    ("brush_radius", 0.0), ("brush_radius", float("nan")), ("spacing", 0.5),
    ("stroke_length", -1.0), ("edge_threshold", 0.0), ("clip_edges", 2),
    ("clip_edges", "sometimes"), ("direction_source", "sideways"), ("angle_jitter", True),
    ("jitter_rgb", "0.1"), ("opacity", 1.5),
])
def test_bad_parameters_name_the_value(field, bad):
    with pytest.raises(StyleError) as err:
        get_painter("litwinowicz").make_params({field: bad})
    assert err.value.field == field and isinstance(err.value, ValueError)
    assert field in str(err.value) and repr(bad) in str(err.value)


def test_bad_params_object_and_option():
    image = np.full((20, 20, 3), 0.5, np.float32)
    with pytest.raises(StyleError, match="LitwinowiczParams"):
        paint_litwinowicz(image, {"spacing": 3}, seed=0)
    with pytest.raises(StyleError, match="field"):
        paint_with("litwinowicz", image, seed=0, field=None)


def test_choices_by_name():
    params = get_painter("litwinowicz").make_params({"direction_source": "edge field",
                                                     "clip_edges": "off"})
    assert params.direction_source == 1 and params.clip_edges == 0


def test_evolution_space_paints(photo_at):
    space = ParameterSpace.for_painter("litwinowicz")
    assert "light_azimuth" not in space.names and "brush_radius" in space.names
    image = photo_at((40, 56), "coffee")
    rng = np.random.default_rng(0)
    pngs = set()
    for genome in rng.random((3, space.dim)):
        params = space.decode(genome)
        assert isinstance(params, P)
        pngs.add(paint_with("litwinowicz", image, params, seed=1).to_png())
    assert len(pngs) == 3
    assert space.encode(space.decode(np.full(space.dim, 0.5))).shape == (space.dim,)
