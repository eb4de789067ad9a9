"""Maps painted by hand (painter.regions.painted) and the painters that take them."""

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id

from painter.painters.registry import paint_with
from painter.regions import PaintedMapError, paint_weight_map


def _stroke(points, radius, value):
    return {"points": points, "radius": radius, "value": value}


@pytest.mark.parametrize("shape", ODD_SHAPES, ids=shape_id)
def test_values_where_painted_base_elsewhere_soft_edges(shape):
    h, w = shape
    y = h // 2
    m = paint_weight_map(shape, [_stroke([[10, y], [w - 11, y]], 6, 0.1)], base=0.8)
    assert m.shape == shape and m.dtype == np.float32
    assert np.allclose(m[y, 12:w - 12], 0.1)                     # on the centre line
    assert np.allclose(m[:y - 12], 0.8) and np.allclose(m[y + 12:], 0.8)
    column = m[:, w // 2]
    # Half covered at the radius, fading monotonically from the line out to the base.
    assert column[y - 6] == pytest.approx(0.45, abs=0.02)
    edge = column[y - 10:y + 1]
    assert np.all(np.diff(edge) <= 1e-6) and 0.1 < edge[3] < 0.8   # a soft edge, no step
    assert np.allclose(column[y - 3:y + 4], 0.1)


def test_later_strokes_on_top_and_a_stroke_does_not_compound_with_itself():
    shape = (41, 67)
    loop = [[10, 20], [50, 20], [50, 21], [10, 21], [10, 20]]    # crosses itself
    half = paint_weight_map(shape, [_stroke(loop, 5, 0.5)], base=1.0)
    assert np.allclose(half[20, 12:48], 0.5)
    both = paint_weight_map(shape, [_stroke([[30, 20]], 8, 0.0), _stroke([[30, 20]], 3, 1.0)],
                            base=1.0)
    assert both[20, 30] == 1.0 and both[20, 36] == pytest.approx(0.0, abs=1e-6)
    # A dot, a stroke touching the border, no strokes.
    assert paint_weight_map(shape, [_stroke([[0, 0]], 4, 0.0)], base=1.0)[0, 0] == 0.0
    assert np.array_equal(paint_weight_map(shape, [], base=0.3), np.full(shape, 0.3, np.float32))


def test_strokes_in_photo_pixels_land_in_place_at_the_working_size():
    source = (300, 451)
    stroke = [_stroke([[100, 150], [350, 150]], 20, 0.0)]
    big = paint_weight_map(source, stroke)
    small = paint_weight_map((133, 200), stroke, source_shape=source)
    assert small.shape == (133, 200)
    rows = np.flatnonzero(small[:, 100] < 0.5)
    assert abs(rows.mean() - (150.5 * 133 / 300 - 0.5)) < 1
    assert abs(len(rows) - 40 * 133 / 300) <= 2                    # radius scaled too
    assert (small < 0.5).mean() == pytest.approx((big < 0.5).mean(), rel=0.1)


def test_strokes_over_a_base_map():
    base = np.linspace(0, 1, 31, dtype=np.float32)[None, :].repeat(21, axis=0)
    keep = base.copy()
    m = paint_weight_map((21, 31), [_stroke([[15, 10]], 3, 0.5)], base=base)
    assert np.array_equal(base, keep)                              # not modified
    assert m[10, 15] == 0.5 and np.allclose(m[:, :8], base[:, :8])
    with pytest.raises(PaintedMapError, match="shape") as info:
        paint_weight_map((21, 31), [], base=base[:, :-1])
    assert info.value.field == "base"
    with pytest.raises(PaintedMapError, match=r"\[0, 1\]"):
        paint_weight_map((21, 31), [], base=base + 1)


@pytest.mark.parametrize("strokes, base, field", [
    ([_stroke([[1, 1]], 3, 1.5)], 1.0, "strokes[0].value"),
    ([_stroke([[1, 1]], 3, -0.1)], 1.0, "strokes[0].value"),
    ([_stroke([[1, 1]], 0, 0.5)], 1.0, "strokes[0].radius"),
    ([_stroke([[1, 1]], 3, 0.5), _stroke([[99, 1]], 3, 0.5)], 1.0, "strokes[1].points"),
    ([_stroke([], 3, 0.5)], 1.0, "strokes[0].points"),
    ([_stroke([[1, float("nan")]], 3, 0.5)], 1.0, "strokes[0].points"),
    ([{"points": [[1, 1]], "radius": 3}], 1.0, "strokes[0].value"),
    ([{**_stroke([[1, 1]], 3, 0.5), "colour": 1}], 1.0, "strokes[0].colour"),
    ([], 2.0, "base"),
    ("strokes", 1.0, "strokes"),
])
def test_bad_strokes_name_the_field(strokes, base, field):
    with pytest.raises(PaintedMapError, match=field.replace("[", r"\[").replace("]", r"\]")) \
            as info:
        paint_weight_map((20, 30), strokes, base=base)
    assert info.value.field == field and isinstance(info.value, ValueError)


def test_a_painted_weight_of_zero_attenuates_the_relaxations_detail(photo_at):
    """The property: where the painted weight is 0 the relaxation gives up likeness
    (fewer strokes kept there, larger error) compared with the half left at 1."""
    image = photo_at((64, 96))
    h, w = image.shape[:2]
    low = paint_weight_map((h, w), [_stroke([[0, y], [44, y]], 6, 0.0)
                                    for y in [*range(0, h, 8), h - 1]], base=1.0)
    assert np.all(low[:, :40] == 0.0) and np.all(low[:, 56:] == 1.0)
    result = paint_with("relaxation", image, {"iterations": 300}, seed=2, weights=low)
    even = paint_with("relaxation", image, {"iterations": 300}, seed=2,
                      weights=paint_weight_map((h, w), [], base=1.0))
    assert np.array_equal(result.weights, low)

    def strokes_in(p, cols):
        x = p.strokes.points[p.strokes.offsets[:-1], 0]
        return int(((x >= cols.start) & (x < cols.stop)).sum())

    def err(p, cols):
        return float(np.abs(p.unlit - image)[:, cols].mean())
    left, right = slice(0, 40), slice(56, w)
    # Where the painted weight is 0: strokes deleted, likeness given up ...
    assert strokes_in(result, left) < 0.9 * strokes_in(even, left)
    assert err(result, left) > err(even, left)
    # ... more than where it is 1, against the same painting without the map.
    assert (strokes_in(even, left) - strokes_in(result, left)
            > strokes_in(even, right) - strokes_in(result, right))


def test_a_painted_density_moves_the_stipples(photo_at):
    image = photo_at((60, 90))
    density = paint_weight_map((60, 90), [_stroke([[0, y], [44, y]], 6, 1.0)
                                          for y in range(0, 60, 8)], base=0.0)
    result = paint_with("stippling", image, {"dots": 300, "iterations": 5}, seed=1,
                        density=density)
    shapes = result.shapes
    x = shapes.points[shapes.offsets[:-1], 0]           # each dot's centre
    assert len(x) > 100 and (x < 48).mean() > 0.9
