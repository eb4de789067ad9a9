"""The oil-style painter of seed 004 (issue 12): complexity, point and
orientation maps, strokes, mixing, hole filling, the registry and its errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id

from painter.errors import StyleError
from painter.painters.oil import (
    BACKGROUND,
    EDGE,
    OilParams,
    analyse,
    complexity_map,
    directional_templates,
    edge_map,
    edge_orientations,
    fill_colours,
    orientation_map,
    paint_oil,
    partition,
    point_map,
)
from painter.painters.registry import get_painter, paint_with, painter_names


def _step(shape, theta, offset=0.0):
    """A light/dark step edge through the centre at ``theta`` degrees (0 vertical)."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    t = np.radians(theta)
    s = (xx - (w - 1) / 2) * -np.cos(t) - (yy - (h - 1) / 2) * np.sin(t) + offset
    img = np.where(s > 0, 0.85, 0.15)
    return np.repeat(img[..., None], 3, axis=2).astype(np.float32)


@pytest.fixture(scope="module")
def quarter_image():
    """Busy stripes in the top-left quarter only, flat grey elsewhere (120 x 160)."""
    img = np.full((120, 160, 3), 0.5, np.float32)
    xx = np.arange(80)
    img[:60, :80] = np.where((xx // 4) % 2, 0.9, 0.1)[None, :, None]
    return img


@pytest.fixture(scope="module")
def photo(photo_at):
    return photo_at((120, 181), "astronaut")


# ------------------------------------------------------------------- maps
def test_partition_follows_the_papers_example_and_odd_sizes():
    parts = partition((400, 600), 150)
    assert parts.shape == (10, 15)
    assert set(np.diff(parts.row_edges)) == {40} and set(np.diff(parts.col_edges)) == {40}
    for shape in ((517, 333), (7, 1001), (1, 1)):
        p = partition(shape, 150 if shape != (1, 1) else 1)
        rows, cols = p.shape
        assert p.row_edges[0] == 0 and p.row_edges[-1] == shape[0]
        assert p.col_edges[-1] == shape[1] and np.all(np.diff(p.col_edges) >= 1)
        assert p.areas().sum() == shape[0] * shape[1]
    rows, cols = partition((517, 333), 150).shape
    assert 120 <= rows * cols <= 200


def test_complexity_is_high_only_where_the_edges_are(quarter_image):
    edges = edge_map(quarter_image)
    parts = partition(edges.shape, 48)
    c = complexity_map(edges, parts)
    centre_rows = (parts.row_edges[:-1] + parts.row_edges[1:]) / 2
    centre_cols = (parts.col_edges[:-1] + parts.col_edges[1:]) / 2
    inside = (centre_rows[:, None] < 55) & (centre_cols[None, :] < 75)
    # (Rectangles starting past the quarter's own border, an edge too.)
    outside = (parts.row_edges[:-1, None] > 62) | (parts.col_edges[None, :-1] > 82)
    assert outside.sum() >= 20
    assert c[inside].min() > 0.5
    assert c[outside].max() == 0
    # It is the edge fraction of each rectangle.
    i, j = 0, 0
    block = edges[parts.row_edges[i]:parts.row_edges[i + 1],
                  parts.col_edges[j]:parts.col_edges[j + 1]]
    assert c[i, j] == pytest.approx(block.mean())


def test_edges_are_thickened_canny_edges():
    img = _step((60, 60), 0.0)
    for thickness in (1, 3, 5):
        edges = edge_map(img, thickness=thickness)
        widths = edges[10:50].sum(axis=1)
        assert set(widths.tolist()) == {thickness}


@pytest.mark.parametrize("k", [10, 17.5])
def test_points_are_one_per_k_edge_pixels_and_follow_complexity(photo, k):
    params = OilParams(k=k)
    maps = analyse(photo, params, seed=3)
    n_edges = int(maps.edges.sum())
    assert len(maps.points) == round(n_edges / k) > 50
    assert maps.per_cell.sum() == len(maps.points)
    # Each rectangle's share is its share of the complexity, to within one point.
    expected = len(maps.points) * maps.complexity / maps.complexity.sum()
    assert np.abs(maps.per_cell - expected).max() < 1
    assert np.all(maps.per_cell[maps.complexity == 0] == 0)
    # And each point lies in its rectangle.
    i, j = maps.parts.cell_of(maps.points[:, 0], maps.points[:, 1])
    counts = np.zeros_like(maps.per_cell)
    np.add.at(counts, (i, j), 1)
    assert np.array_equal(counts, maps.per_cell)


def test_point_map_refuses_a_bad_k():
    edges = np.ones((10, 10), bool)
    parts = partition(edges.shape, 4)
    with pytest.raises(StyleError, match="'k'"):
        point_map(edges, complexity_map(edges, parts), parts, 0, np.random.default_rng(0))


# ------------------------------------------------------------ orientation
def test_56_templates_seven_per_direction():
    templates, angles, offsets = directional_templates()
    assert templates.shape == (56, 9, 9) and set(np.unique(templates)) == {0, 1}
    assert sorted(set(angles.tolist())) == [22.5 * a for a in range(8)]
    assert all((angles == a).sum() == 7 for a in set(angles.tolist()))
    assert sorted(set(offsets.tolist())) == list(range(-3, 4))
    vertical = templates[(angles == 0) & (offsets == 0)][0]
    assert np.array_equal(vertical[:, 3:6], np.ones((9, 3))) and vertical.sum() == 27
    horizontal = templates[(angles == 90) & (offsets == 0)][0]
    assert np.array_equal(horizontal, vertical.T)
    # 45 degrees runs from lower left to upper right.
    diagonal = templates[(angles == 45) & (offsets == 0)][0]
    assert diagonal[0, 8] == 1 and diagonal[8, 0] == 1 and diagonal[0, 0] == 0


@pytest.mark.parametrize("theta", [11.25 * i for i in range(16)])
def test_each_of_the_16_orientations_is_recovered(theta):
    exact = []
    for offset in (0.0, 0.4):
        edges = edge_map(_step((101, 101), theta, offset))
        angles = edge_orientations(edges)
        inner = np.zeros_like(edges)
        inner[25:-25, 25:-25] = True
        found = angles[edges & inner]
        assert len(found) > 60
        assert set(np.unique(angles[edges])) <= {11.25 * i for i in range(16)}
        assert np.isnan(angles[~edges]).all()
        values, counts = np.unique(found, return_counts=True)
        assert values[counts.argmax()] == theta
        error = np.abs((found - theta + 90) % 180 - 90)
        assert error.max() <= 22.5
        exact.append((error == 0).mean())
    assert np.mean(exact) > 0.6


def test_orientation_off_the_edges_comes_from_the_nearest_edges():
    edges = np.zeros((40, 60), bool)
    edges[:, 10:13] = True             # a vertical edge on the left
    edges[20:23, 30:] = True           # a horizontal edge on the right
    angles = np.full(edges.shape, np.nan, np.float32)
    angles[:, 10:13] = 0.0
    angles[20:23, 30:] = 90.0
    full = orientation_map(edges, angles)
    assert np.all((full >= 0) & (full < 180))
    assert np.array_equal(full[edges], angles[edges])
    # Left of the vertical edge only it is seen (above/below: nothing).
    assert np.allclose(full[5:15, :10], 0.0)
    # Right above the horizontal edge it dominates; next to the vertical one, that one.
    assert abs(full[18, 45] - 90.0) < 5
    assert min(full[5, 14], 180 - full[5, 14]) < 15
    # Doubled-angle mean: 170 and 10 average to 0, not 90.
    edges2 = np.zeros((5, 21), bool)
    edges2[:, [0, 20]] = True
    a2 = np.full(edges2.shape, np.nan, np.float32)
    a2[:, 0], a2[:, 20] = 170.0, 10.0
    mid = orientation_map(edges2, a2)[2, 10]
    assert min(mid, 180 - mid) < 1e-3


def test_no_edges_gives_vertical_and_a_photo_copy():
    flat = np.full((31, 47, 3), 0.3, np.float32)
    assert orientation_map(np.zeros((31, 47), bool)).max() == 0
    painting = paint_oil(flat, seed=1)
    assert len(painting.strokes) == 0
    assert np.array_equal(painting.canvas, flat)


# ---------------------------------------------------------------- strokes
def test_stroke_sizes_follow_the_papers_formulas(photo):
    params = OilParams()
    painting = paint_oil(photo, params, seed=2)
    s, maps = painting.stroke_data, painting.maps
    h, w = photo.shape[:2]
    i, j = maps.parts.cell_of(s.x.astype(int), s.y.astype(int))
    c = maps.complexity[i, j]
    bg, edge = s.kind == BACKGROUND, s.kind == EDGE
    assert bg.sum() > 20 and edge.sum() > 20
    assert np.array_equal(edge, maps.edges[s.y.astype(int), s.x.astype(int)])
    big = np.ceil(params.k * max(w, h) * (1 - c) / 100) + 5
    assert np.all((s.width[bg] >= 6) & (s.width[bg] <= big[bg]))
    assert np.all((s.height[bg] >= 6) & (s.height[bg] <= big[bg]))
    small = np.ceil(params.k * min(w, h) * (1 - c) / 200) + 5
    assert np.all((s.height[edge] >= 6) & (s.height[edge] <= small[edge]))
    ratio = s.height[edge] / s.width[edge]
    assert np.median(ratio[s.height[edge] >= 10]) == pytest.approx(5, rel=0.25)
    # Background strokes are stamped first; colours are the photo's at the point.
    assert not np.any(np.diff(s.kind) < 0)
    assert np.allclose(s.colour, photo[s.y.astype(int), s.x.astype(int)])
    assert np.allclose(s.angle, maps.orientation[s.y.astype(int), s.x.astype(int)])
    assert np.array_equal(painting.strokes.layer, s.kind)


def test_larger_k_fewer_longer_strokes_further_from_the_photo(photo):
    results = [paint_oil(photo, OilParams(k=k), seed=4) for k in (10, 14, 20)]
    counts = [len(r.strokes) for r in results]
    sizes = [np.mean(np.maximum(r.stroke_data.width, r.stroke_data.height))
             for r in results]
    errors = [np.abs(r.canvas - photo).mean() for r in results]
    assert counts[0] > counts[1] > counts[2]
    assert sizes[0] < sizes[1] < sizes[2]
    assert errors[0] < errors[1] < errors[2]


@pytest.mark.parametrize("cap", [1, 2, 4])
def test_no_pixel_mixes_more_than_the_cap(photo, cap):
    painting = paint_oil(photo, OilParams(max_colours=cap), seed=5)
    counts = painting.colour_counts
    assert counts.max() == cap            # reached, never exceeded
    if cap == 1:
        # One colour per pixel and kind: the canvas is a shaded stroke colour.
        assert counts[1].max() == 1


def test_more_colours_are_mixed_without_a_cap(photo):
    capped = paint_oil(photo, OilParams(max_colours=4), seed=5).colour_counts
    loose = paint_oil(photo, OilParams(max_colours=8), seed=5).colour_counts
    assert loose.max() > 4 and (loose > capped).any()
    assert np.array_equal(np.minimum(loose, 4) > 0, capped > 0)


def test_no_pixel_is_left_unpainted(photo):
    for k in (10, 18):
        params = OilParams(k=k)
        painting = paint_oil(photo, params, seed=6)
        canvas = painting.canvas
        assert canvas.shape == photo.shape and canvas.dtype == np.float32
        assert np.isfinite(canvas).all() and canvas.min() >= 0 and canvas.max() <= 1
        holes = painting.colour_counts.max(axis=0) == 0
        assert 0 < holes.mean() < 0.5
        fill = fill_colours(photo, params)
        assert np.array_equal(canvas[holes], fill[holes])
    assert np.array_equal(fill_colours(photo, OilParams(k=10)), photo)
    blurred = fill_colours(photo, OilParams(k=18))
    assert np.abs(np.diff(blurred, axis=1)).mean() < np.abs(np.diff(photo, axis=1)).mean()


def test_edge_strokes_overlay_the_background(photo):
    painting = paint_oil(photo, seed=7)
    counts = painting.colour_counts
    both = (counts[0] > 0) & (counts[1] > 0)
    assert both.any()
    # Where edge strokes lie the canvas ignores the background mix: with the
    # background painted differently it is the same there.
    other = paint_oil(photo, OilParams(background_density=0.2), seed=7)
    edge_only = counts[1] > 0
    assert np.array_equal(np.asarray(other.colour_counts[1]), np.asarray(counts[1]))
    assert np.array_equal(other.canvas[edge_only], painting.canvas[edge_only])
    assert not np.array_equal(other.canvas, painting.canvas)


# ------------------------------------------------------- results, sizes
@pytest.mark.parametrize("shape", ODD_SHAPES + ((9, 64), (37, 5)), ids=shape_id)
def test_odd_non_square_sizes(photo_at, shape):
    image = photo_at(shape, "astronaut")
    cells = min(150, shape[0] * shape[1])
    painting = paint_with("oil", image, {"cells": cells}, seed=1)
    assert painting.canvas.shape == image.shape
    assert (painting.strokes.width, painting.strokes.height) == (shape[1], shape[0])
    assert painting.ground.shape == image.shape


def test_same_seed_same_bytes(photo):
    a = paint_with("oil", photo, seed=11)
    b = paint_with("oil", photo.copy(), seed=11)
    c = paint_with("oil", photo, seed=12)
    assert a.to_png() == b.to_png() and a.to_svg() == b.to_svg()
    assert a.strokes_json() == b.strokes_json()
    assert a.to_png() != c.to_png()


def test_input_is_not_modified(photo):
    before = photo.copy()
    paint_oil(photo, seed=1)
    assert np.array_equal(photo, before)


def test_svg_and_json_are_the_strokes(photo):
    painting = paint_with("oil", photo, seed=3)
    svg = painting.to_svg()
    assert "<image" not in svg and "base64" not in svg
    assert svg.count('stroke-linecap="round"') == len(painting.strokes)
    doc = json.loads(painting.strokes_json())
    assert len(doc["strokes"]) == len(painting.strokes)
    s = painting.stroke_data
    first = doc["strokes"][0]
    (x0, y0), (x1, y1) = first["points"]
    length = np.hypot(x1 - x0, y1 - y0) + 2 * first["radius"]
    assert length == pytest.approx(max(s.width[0], s.height[0]), abs=0.01)
    assert 2 * first["radius"] == pytest.approx(min(s.width[0], s.height[0]), abs=0.01)
    # The vector form is close to the raster: strokes over the blocky ground.
    assert painting.ground.shape == photo.shape


# ------------------------------------------------------------ registry
def test_the_registry_knows_the_oil_painter():
    assert "oil" in painter_names()
    spec = get_painter("oil")
    assert spec.params is OilParams and spec.options == frozenset()
    assert {"oil", "oil-abstract"} <= set(spec.presets)
    assert spec.get_preset("oil").params == OilParams()
    assert spec.get_preset("oil-abstract").params.k == pytest.approx(18)
    defaults = spec.to_dict()["defaults"]
    assert defaults["k"] == 10 and defaults["background_density"] == 0.5
    assert defaults["edge_density"] == 0.7 and defaults["max_colours"] == 4
    assert defaults["edge_thickness"] == 3 and defaults["cells"] == 150


def test_the_search_space_of_the_oil_painter(photo):
    from painter.search import ParameterSpace

    space = ParameterSpace.for_painter("oil")
    assert space.kind == "oil" and "k" in space.names and "max_colours" in space.names
    rng = np.random.default_rng(0)
    for genome in rng.random((3, space.dim)):
        params = space.decode(genome)
        assert isinstance(params, OilParams)
        assert space.decode(space.encode(params)) == params
        real = [not i for i in space.integer]
        assert np.allclose(space.encode(params)[real], genome[real])
    paint_with("oil", photo[:40, :50].copy(), space.decode(rng.random(space.dim)), seed=1)


@pytest.mark.parametrize("values, field", [
    ({"k": 0}, "k"), ({"k": -3}, "k"), ({"k": "big"}, "k"), ({"max_colours": 0}, "max_colours"),
    ({"cells": 0}, "cells"), ({"edge_thickness": 2.5}, "edge_thickness"),
    ({"background_density": 1.5}, "background_density"), ({"sparkle": 1}, "sparkle"),
])
def test_bad_parameters_name_the_value(values, field):
    with pytest.raises(StyleError) as info:
        get_painter("oil").make_params(values)
    assert info.value.field == field and repr(field) in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_partition_larger_than_the_image_is_refused():
    image = np.full((8, 9, 3), 0.5, np.float32)
    with pytest.raises(StyleError, match="'cells' = 150 .* 9 x 8 image") as info:
        paint_with("oil", image, seed=1)
    assert info.value.field == "cells"
    paint_with("oil", image, {"cells": 72}, seed=1)
    with pytest.raises(StyleError, match="'cells'"):
        partition((8, 9), 73)


def test_progress_is_reported_and_cancels(photo):
    from painter.errors import PaintingCancelled

    seen = []
    paint_with("oil", photo, seed=1, progress=lambda f, s: seen.append((f, s)))
    assert seen[-1][0] == 1.0 and [s for _, s in seen][:2] == ["maps", "strokes"]

    def stop(fraction, stage):
        if stage == "render":
            raise RuntimeError("stop")

    with pytest.raises(PaintingCancelled):
        paint_with("oil", photo, seed=1, progress=stop)


def test_a_real_photo_is_painted_like_the_photo():
    from pathlib import Path

    from painter.imageio import load_image, resize_to_max

    image = resize_to_max(load_image(Path(__file__).parent / "data" / "grace_hopper.jpg"), 200)
    painting = paint_oil(image, seed=1)
    error = np.abs(painting.canvas - image).mean()
    assert 0.01 < error < 0.12
    assert len(painting.strokes) > 100


def test_template_matching_is_the_56_correlations(photo):
    from painter.painters.oil.orientation import _reference_orientations

    edges = analyse(photo, seed=0).edges
    fast, slow = edge_orientations(edges), _reference_orientations(edges)
    assert np.array_equal(np.isnan(fast), ~edges)
    assert np.array_equal(fast[edges], slow[edges])


def test_rows_and_columns_without_edges_are_oriented_too():
    edges = np.zeros((30, 40), bool)
    edges[2:5, 2:12] = True                  # a short horizontal edge, top left
    angles = np.where(edges, 90.0, np.nan).astype(np.float32)
    full = orientation_map(edges, angles)
    assert np.allclose(full[20:, 20:], 90.0)  # no edge in their rows or columns


def test_stamping_does_not_depend_on_the_bands(photo):
    from painter.painters.oil import stamp_strokes

    s = paint_oil(photo, seed=8).stroke_data
    args = (photo.shape[:2], s.x, s.y, np.radians(s.angle), s.width, s.height, s.colour,
            s.density, s.kind, s.seed.astype(np.uint64), 4, 0.6)
    one = stamp_strokes(*args, bands=1)
    for bands in (2, 7):
        other = stamp_strokes(*args, bands=bands)
        assert np.array_equal(one[0], other[0]) and np.array_equal(one[1], other[1])


def test_the_registry_checks_the_fit_before_painting():
    spec = get_painter("oil")
    spec.check_fit({"cells": 150}, (20, 30))
    with pytest.raises(StyleError, match="'cells'") as info:
        spec.check_fit({"cells": 601}, (20, 30))
    assert info.value.field == "cells"
    get_painter("segmentation").check_fit({}, (1, 1))      # painters without a check
