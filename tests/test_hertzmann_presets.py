"""Hertzmann's presets mean what his 1998 paper and code mean.

Properties checked on a public-domain photo from outside ``skimage.data``
(tests/data/grace_hopper.jpg: Grace Hopper, U.S. Navy, 1984, via
matplotlib's sample data), on synthetic images with known edges and on odd,
non-square sizes.
"""

from pathlib import Path

import numpy as np
import pytest

import painter
from painter.fields import edge_tensor, luminance, sobel_gradients
from painter.strokes import plan_layer
from painter.style import PRESETS, Style, StyleMap

DATA = Path(__file__).parent / "data"
HERTZMANN = ["impressionist", "expressionist", "colorist-wash", "pointillist"]


@pytest.fixture(scope="module")
def hopper():
    """Grace Hopper at 171 x 200 (W x H), float32 RGB."""
    return painter.load_image(DATA / "grace_hopper.jpg")


def _distance(a, b):
    return float(np.sqrt(((a - b) ** 2).sum(-1)).mean() * 255)


@pytest.mark.parametrize("name", HERTZMANN)
def test_more_layers_lower_the_error_on_a_photo(hopper, name):
    style = PRESETS[name].style
    errors = [_distance(painter.paint(hopper, style.replace(layers=n), seed=3,
                                      lighting=False).unlit, hopper)
              for n in range(1, style.layers + 1)]
    assert all(b < a for a, b in zip(errors, errors[1:])), errors


def test_refinement_layers_do_not_vanish(hopper):
    # The reference paints 3128 / 2933 / 9632 strokes per layer on a photo:
    # refinement layers are a large share of the painting, not a sprinkle.
    result = painter.paint(hopper, PRESETS["impressionist"].style, seed=1, lighting=False)
    counts = np.bincount(result.strokes.layer, minlength=3)
    assert counts[1] > 0.3 * counts[0] and counts[2] > counts[0], counts


def _stripes(h, w, angle_deg, period=24):
    """Light and dark bands whose edges run along ``angle_deg`` (x right, y down)."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    a = np.deg2rad(angle_deg)
    across = -np.sin(a) * xx + np.cos(a) * yy
    band = (np.floor(across / period) % 2).astype(np.float32)
    img = np.empty((h, w, 3), np.float32)
    img[..., 0] = 0.15 + 0.7 * band
    img[..., 1] = 0.25 + 0.5 * band
    img[..., 2] = 0.8 - 0.6 * band
    return img


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0, 135.0])
def test_gradient_strokes_run_along_known_edges(angle):
    # Odd, non-square on purpose.
    img = _stripes(151, 203, angle)
    style = PRESETS["impressionist"].style.replace(min_length=3)
    s = painter.paint(img, style, seed=0, lighting=False).strokes
    owner = np.repeat(np.arange(len(s)), s.lengths)
    seg = np.diff(s.points, axis=0)[owner[1:] == owner[:-1]]
    seg = seg[np.hypot(*seg.T) > 0]
    assert len(seg) > 50
    d = np.deg2rad(angle)
    along = np.abs(seg @ np.array([np.cos(d), np.sin(d)], np.float32)) / np.hypot(*seg.T)
    # Strokes follow the bands' edges: nearly every step within ~25 degrees.
    assert np.median(along) > 0.95 and np.mean(along > 0.9) > 0.8


def test_gradient_strokes_end_where_the_image_is_flat():
    # A flat image has no gradient: Hertzmann's strokes are single dabs there,
    # while the tensor field (all degenerate too) also gives dabs.
    img = np.full((41, 57, 3), 0.4, np.float32)
    s = painter.paint(img, PRESETS["impressionist"].style, seed=0, lighting=False).strokes
    assert np.all(s.lengths == 1)


def _plan(reference, canvas, style, layer, rng=0):
    h, w = reference.shape[:2]
    gradient = edge_tensor(*sobel_gradients(luminance(reference)))
    return plan_layer(reference, canvas, np.zeros((h, w, 2), np.float32), layer=layer,
                      style_map=StyleMap.uniform(style, (h, w)),
                      rng=np.random.default_rng(rng), gradient=gradient)


def test_strokes_start_at_the_largest_error_pixel():
    h, w = 67, 45                              # odd, non-square
    reference = np.full((h, w, 3), 0.5, np.float32)
    canvas = reference.copy()
    hot = [(13, 9), (40, 30), (65, 43)]        # (row, col); the last in a border cell
    for r, c in hot:
        canvas[r, c] = (1.0, 0.0, 1.0)
        canvas[r, c + 1] = (0.6, 0.4, 0.6)     # a smaller error next to it
    style = Style(stroke_size=16, layers=2, threshold=10, max_length=0, min_length=0,
                  direction_source=1)
    strokes, _ = _plan(reference, canvas, style, layer=1)
    starts = {(int(round(y)), int(round(x))) for x, y in strokes.points[strokes.offsets[:-1]]}
    assert starts == set(hot)


def test_threshold_compares_the_cell_sum_with_t_times_g_squared():
    # A cell of spacing g = 4 sums 5 x 5 pixels; a uniform error e passes
    # T when 25 e > 16 T, i.e. for e > 0.64 T, not only for e > T.  On an odd
    # canvas the cut border cells count as whole ones.
    h, w = 37, 43
    cells = -(-h // 4) * -(-w // 4)
    reference = np.full((h, w, 3), 0.5, np.float32)
    style = Style(stroke_size=16, layers=2, threshold=100, max_length=0, min_length=0,
                  direction_source=1)          # g = f_g * R = 4 on layer 1
    for e, painted in ((70.0, True), (60.0, False)):
        canvas = reference.copy()
        canvas[..., 0] += e / 255.0
        strokes, _ = _plan(reference, canvas, style, layer=1)
        assert (len(strokes) == cells) is painted and (len(strokes) == 0) is not painted


def test_rgb_jitter_is_drawn_in_plus_minus_j():
    rng = np.random.default_rng(0)
    from painter.strokes import stroke_colors
    base = np.full((4000, 3), 0.5, np.float32)
    out = stroke_colors(base, rng=rng, jitter_rgb=0.15)
    dev = out - base
    assert np.abs(dev).max() <= 0.15 + 1e-6 and np.abs(dev).max() > 0.14


def test_colorist_wash_noise_matches_the_reference_code():
    # Hertzmann's RGBjitter draws (rand - 0.5) * 0.3 per channel: ±0.15.
    style = PRESETS["colorist-wash"].style
    img = np.full((60, 90, 3), 0.5, np.float32)
    s = painter.paint(img, style, seed=2, lighting=False).strokes
    dev = s.color[:, :3] - 0.5
    assert 0.12 < np.abs(dev).max() <= 0.15 + 1e-6


def test_direction_source_per_region_follows_each_source():
    # Left half: Hertzmann's gradient (along the stripes); right half: the
    # given tensor field everywhere pointing vertically.
    from painter.style import propagate_styles
    h, w = 97, 160
    img = _stripes(h, w, 0.0, period=16)         # horizontal edges
    labels = np.zeros((h, w), np.int32)
    labels[:, w // 2:] = 1
    base = Style(stroke_size=8, layers=1, min_length=3, max_length=8, threshold=0)
    styles = {0: base.replace(direction_source="gradient"),
              1: base.replace(direction_source="field")}
    style_map = propagate_styles(labels, styles)
    result = painter.paint(img, style_map, seed=0, lighting=False, regions=labels)
    s = result.strokes
    owner = np.repeat(np.arange(len(s)), s.lengths)
    seg = np.diff(s.points, axis=0)
    keep = owner[1:] == owner[:-1]
    start_x = s.points[s.offsets[:-1], 0][owner[1:]]
    seg, start_x = seg[keep], start_x[keep]
    seg_len = np.hypot(*seg.T)
    ok = seg_len > 0
    horiz = np.abs(seg[ok, 0]) / seg_len[ok]
    left = start_x[ok] < w // 2 - 4
    assert np.median(horiz[left]) > 0.95          # along the horizontal edges


def test_direction_source_accepts_names_and_rejects_others():
    assert Style(direction_source="gradient").direction_source == 1
    assert Style(direction_source="field").direction_source == 0
    with pytest.raises(painter.StyleError, match="direction_source"):
        Style(direction_source="sideways")
    info = {p["name"]: p for p in Style.parameter_info()}
    assert info["direction_source"]["choices"] == ["field", "gradient"]


@pytest.mark.parametrize("name", HERTZMANN)
def test_hertzmann_presets_follow_the_gradient(name):
    assert PRESETS[name].style.direction_source == 1


@pytest.mark.parametrize("name", [n for n in PRESETS if n not in HERTZMANN])
def test_kagaya_presets_follow_the_field(name):
    assert PRESETS[name].style.direction_source == 0
