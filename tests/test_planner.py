import numpy as np
import pytest

from painter.fields import edge_field
from painter.strokes import (
    cell_errors,
    hsv_to_rgb,
    plan_layer,
    rgb_to_hsv,
    stroke_colors,
    trace_strokes,
)
from painter.style import Style, StyleMap, propagate_styles


def test_cell_errors_by_hand():
    canvas = np.zeros((3, 5, 3), np.float32)
    ref = np.zeros_like(canvas)
    ref[0, 1] = (1, 0, 0)          # distance 1 -> 255
    ref[2, 4] = (0, 0.5, 0)        # distance 0.5, alone in a partial cell
    mean, worst = cell_errors(canvas, ref, 2)
    assert mean.shape == (2, 3)
    assert mean[0, 0] == pytest.approx(255 / 4)
    assert tuple(worst[0, 0]) == (0, 1)
    assert mean[1, 2] == pytest.approx(127.5)  # one pixel in the corner cell
    assert tuple(worst[1, 2]) == (2, 4)
    assert mean[0, 1] == 0


def _uniform_tensor(h, w, angle):
    t = np.zeros((h, w, 2), np.float32)
    t[..., 0], t[..., 1] = np.cos(2 * angle), np.sin(2 * angle)
    return t


def test_tracing_follows_field_flips_and_stops():
    h, w = 60, 80
    ref = np.full((h, w, 3), 0.5, np.float32)
    canvas = np.ones_like(ref)
    seeds = np.array([[10, 30], [70, 30]], np.float32)
    colors = np.full((2, 3), 0.5, np.float32)
    pts, off = trace_strokes(seeds, colors, 3.0, reference=ref, canvas=canvas,
                             tensor=_uniform_tensor(h, w, 0.0), min_length=2, max_length=8,
                             curvature_filter=1.0)
    first = pts[off[0]:off[1]]
    assert len(first) == 9                                     # seed + max_length
    assert np.allclose(np.diff(first, axis=0), [3, 0])         # steps of one radius along x
    second = pts[off[1]:off[2]]
    assert second[-1, 0] <= w - 1 and len(second) < 9          # stopped at the border
    # Colour test: where the canvas already matches the reference, stop after min_length.
    done = ref.copy()
    pts, off = trace_strokes(seeds[:1], np.zeros((1, 3), np.float32), 3.0, reference=ref,
                             canvas=done, tensor=_uniform_tensor(h, w, 0.0), min_length=2,
                             max_length=8, curvature_filter=1.0)
    assert off[1] == 3
    # Degenerate field: a dab.
    pts, off = trace_strokes(seeds[:1], colors[:1], 3.0, reference=ref, canvas=canvas,
                             tensor=np.zeros((h, w, 2), np.float32), min_length=2,
                             max_length=8, curvature_filter=1.0)
    assert off[1] == 1


def test_tracing_stops_at_region_boundary():
    h, w = 40, 40
    ref = np.full((h, w, 3), 0.5, np.float32)
    labels = np.zeros((h, w), np.int32)
    labels[:, 20:] = 1
    pts, off = trace_strokes(np.array([[5, 20]], np.float32), np.full((1, 3), 0.5, np.float32),
                             2.0, reference=ref, canvas=np.ones_like(ref),
                             tensor=_uniform_tensor(h, w, 0.0), min_length=0, max_length=30,
                             curvature_filter=1.0, labels=labels)
    assert pts[:, 0].max() < 20 - 0.5


def test_curvature_filter_straightens():
    h, w = 80, 80
    ref = np.full((h, w, 3), 0.5, np.float32)
    yy, xx = np.mgrid[0:h, 0:w]
    angle = np.arctan2(yy - 40, xx - 40) + np.pi / 2   # circles
    t = np.stack([np.cos(2 * angle), np.sin(2 * angle)], -1).astype(np.float32)
    seeds = np.array([[40, 15]], np.float32)
    ends = []
    for fc in (1.0, 0.1):
        pts, off = trace_strokes(seeds, np.full((1, 3), 0.5, np.float32), 3.0, reference=ref,
                                 canvas=np.ones_like(ref), tensor=t, min_length=0,
                                 max_length=10, curvature_filter=fc)
        d = np.hypot(pts[:, 0] - 40, pts[:, 1] - 40)
        ends.append(d.max() - d.min())
    assert ends[1] > ends[0] * 2  # the filtered stroke leaves the circle


def test_plan_layer_first_layer_covers_grid(astronaut_any):
    image = astronaut_any
    shape = image.shape[:2]
    style = Style(stroke_size=8, layers=1, max_length=4, min_length=1)
    canvas = np.ones_like(image)
    field = edge_field(image)
    smap = StyleMap.uniform(style, shape)
    s, params = plan_layer(image, canvas, field.tensor, layer=0, style_map=smap,
                           rng=np.random.default_rng(0))
    # One stroke per cell of the grid of spacing R = 4, partial cells at an
    # odd border included.
    spacing = int(style.brush_radii[0] * style.grid_factor)
    cells = -(-shape[0] // spacing) * -(-shape[1] // spacing)
    seeds = s.points[s.offsets[:-1]]
    seed_cells = {(int(y) // spacing, int(x) // spacing) for x, y in seeds}
    assert len(s) == len(seed_cells) == cells
    assert np.allclose(s.color[:, 3], 1.0) and (s.radius == 4).all()
    assert set(params) >= {"bristle", "brush_height", "stroke_height", "texture_scale"}
    two = StyleMap.uniform(style.replace(layers=2), shape)
    upper, _ = plan_layer(image, image.copy(), field.tensor, layer=1,
                          style_map=two, rng=np.random.default_rng(0))
    assert len(upper) == 0   # nothing to fix where the canvas equals the reference
    # A layer beyond the style's layer count plans nothing.
    none, _ = plan_layer(image, canvas, field.tensor, layer=1, style_map=smap,
                         rng=np.random.default_rng(0))
    assert len(none) == 0


def test_plan_layer_density_follows_per_pixel_size(astronaut_any):
    image = astronaut_any
    half = image.shape[1] // 2
    labels = np.zeros(image.shape[:2], np.int32)
    labels[:, half:] = 1
    big, small = Style(stroke_size=16, layers=1), Style(stroke_size=4, layers=1)
    smap = propagate_styles(labels, {0: big, 1: small})
    s, params = plan_layer(image, np.ones_like(image),
                           edge_field(image).tensor, layer=0, style_map=smap,
                           rng=np.random.default_rng(0), labels=labels)
    seeds = s.points[s.offsets[:-1]]
    left, right = seeds[:, 0] < half - 1, seeds[:, 0] > half
    assert right.sum() > 8 * left.sum() > 0   # (16/4)^2 = 16 times denser on the right
    assert set(np.unique(s.radius[left])) == {8.0}
    assert set(np.unique(s.radius[right])) == {2.0}


def test_color_shift_and_jitter():
    base = np.array([[0.8, 0.2, 0.2], [0.5, 0.5, 0.5]], np.float32)
    rng = np.random.default_rng(0)
    same = stroke_colors(base, rng=rng)
    assert np.allclose(same, base)
    shifted = stroke_colors(base, rng=rng, shift_hue=1 / 3)
    assert np.argmax(shifted[0]) == 1            # red turned green
    assert np.allclose(shifted[1], base[1])      # grey has no hue to shift
    hsv = rgb_to_hsv(base)
    assert np.allclose(hsv_to_rgb(hsv), base, atol=1e-5)
    j = stroke_colors(np.full((500, 3), 0.5, np.float32), rng=rng, jitter_rgb=0.2)
    assert j.min() >= 0.3 - 1e-6 and j.max() <= 0.7 + 1e-6 and j.std() > 0.05


# ------------------------------------------------- the stroke budget bound
@pytest.mark.parametrize("preset", ["pointillist", "impressionist", "expressionist"])
def test_max_stroke_count_bounds_what_a_painting_seeds(preset):
    from skimage import data

    from painter.imageio import resize_to_max, to_float
    from painter.painters.layered import paint
    from painter.strokes.planning import max_stroke_count
    from painter.style import get_preset

    photo = resize_to_max(to_float(data.astronaut()), 61)[:, :47]        # 61 x 47, odd
    style = get_preset(preset).style
    painting = paint(photo, style, seed=1)
    bound = max_stroke_count(photo.shape[:2], stroke_size=style.stroke_size,
                             grid_factor=style.grid_factor, layers=style.layers)
    assert 0 < len(painting.strokes) <= bound


def test_max_stroke_count_of_the_issue_painting_and_bad_values():
    from painter.strokes.planning import max_stroke_count

    # The 4096-px Pointillist painting of issue 18 (6.4M strokes) is bounded by 15.7M.
    assert max_stroke_count((3072, 4096), stroke_size=8, grid_factor=0.5,
                            layers=2) == 4096 * 3072 // 4 + 4096 * 3072
    for bad in ({"stroke_size": 0, "grid_factor": 1, "layers": 1},
                {"stroke_size": 4, "grid_factor": 1, "layers": 0}):
        with pytest.raises(ValueError):
            max_stroke_count((10, 10), **bad)
