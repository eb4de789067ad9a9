"""The mosaic painter (Hausner): tiles align with a straight feature and never
cross it, grout between tiles, colours from the photo, SVG, determinism, errors."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from painter.errors import StyleError
from painter.painters.mosaic import MosaicParams, plan_mosaic
from painter.painters.registry import get_painter, paint_with
from painter.render.shapes import shape_coverage
from painter.search.spaces import ParameterSpace
from painter.strokes.shapeset import ShapeSet

SVG = "{http://www.w3.org/2000/svg}"
A, B = (0.85, 0.3, 0.2), (0.15, 0.35, 0.7)


def _split(theta_deg, shape=(200, 256)):
    """Colour A on one side of the line through the centre at ``theta`` (x right,
    y down), B on the other; returns the image and the signed distance function."""
    h, w = shape
    t = np.deg2rad(theta_deg)
    cx, cy = (w - 1) / 2, (h - 1) / 2
    normal = np.array([-np.sin(t), np.cos(t)])

    def side(xy):
        return (np.asarray(xy)[..., 0] - cx) * normal[0] + (np.asarray(xy)[..., 1] - cy) * normal[1]

    yy, xx = np.mgrid[0:h, 0:w]
    left = side(np.stack([xx, yy], axis=-1)) < 0
    image = np.where(left[..., None], np.array(A, np.float32), np.array(B, np.float32))
    return image.astype(np.float32), side


def _area(p):
    return 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))


def _tiles(plan):
    return [plan.points[a:b] for a, b in zip(plan.offsets[:-1], plan.offsets[1:])]


@pytest.mark.parametrize("theta", [30.0, -20.0, 72.0])
def test_tiles_near_a_straight_edge_take_its_angle(theta):
    image, side = _split(theta)
    params = MosaicParams(tile_size=16.0, grout_width=2.0)
    plan = plan_mosaic(image, params, seed=1)
    near = np.abs(side(plan.centres)) < 1.5 * plan.tile
    assert near.sum() >= 10
    diff = (np.rad2deg(plan.angles[near]) - theta + 45.0) % 90.0 - 45.0
    assert np.median(np.abs(diff)) < 4.0 and np.abs(diff).max() < 12.0
    # The polygons themselves are turned so: the longest side of the tiles
    # that are nearly whole (a neighbour or the canvas may clip a corner).
    h, w = image.shape[:2]
    inner = lambda t: t.min() > 0 and (t.max(axis=0) < (w - 1, h - 1)).all()
    whole = [t for t, n in zip(_tiles(plan), near)
             if n and inner(t) and _area(t) > 0.8 * plan.tile ** 2]
    assert len(whole) >= 5
    for poly in whole:
        edges = np.diff(np.vstack([poly, poly[:1]]), axis=0)
        longest = edges[np.argmax(np.hypot(*edges.T))]
        angle = np.rad2deg(np.arctan2(longest[1], longest[0]))
        assert abs((angle - theta + 45.0) % 90.0 - 45.0) < 12.0


@pytest.mark.parametrize("theta", [30.0, -20.0])
def test_no_tile_crosses_the_edge(theta):
    image, side = _split(theta)
    plan = plan_mosaic(image, MosaicParams(tile_size=16.0, grout_width=2.0, iterations=4),
                       seed=2)
    for poly in _tiles(plan):
        d = side(poly)
        assert not (d.min() < -1.5 and d.max() > 1.5)
    # Nor does any tile cover a feature pixel, and each tile is one colour.
    painting = paint_with("mosaic", image, {"tile_size": 16.0, "grout_width": 2.0,
                                            "iterations": 4}, seed=2)
    owner = shape_coverage(painting.shapes)
    assert (owner[plan.features] == -1).all()
    fills = painting.shapes.fill[:, :3]
    assert np.all(np.min([np.abs(fills - A).max(axis=1), np.abs(fills - B).max(axis=1)],
                         axis=0) < 1e-5)


def test_no_tile_covers_a_feature_of_a_photo(photo_at):
    image = photo_at((150, 190), "astronaut")
    plan = plan_mosaic(image, MosaicParams(edges=0.8, region_borders="on"), seed=0)
    shapes = ShapeSet.polygons(plan.points, plan.offsets, [0, 0, 0, 1], width=190, height=150)
    assert plan.features.mean() > 0.03
    assert (shape_coverage(shapes)[plan.features] == -1).all()


def test_grout_shows_between_every_pair_of_neighbours():
    grey = np.full((160, 210, 3), 0.5, np.float32)
    params = {"tile_size": 20.0, "grout_width": 5.0, "edges": 0.0,
              "grout_red": 1.0, "grout_green": 0.0, "grout_blue": 0.0}
    painting = paint_with("mosaic", grey, params, seed=3)
    plan = plan_mosaic(grey, MosaicParams(**params), seed=3)
    assert np.allclose(plan.angles, 0.0)              # no feature: an upright grid
    canvas = painting.canvas
    grout = np.abs(canvas - (1.0, 0.0, 0.0)).max(axis=2) < 0.05
    tile = np.abs(canvas - 0.5).max(axis=2) < 0.05
    assert grout.mean() > 0.1 and tile.mean() > 0.5
    from scipy.spatial import cKDTree
    centres = plan.centres
    _, nearest = cKDTree(centres).query(centres, k=2)
    for i, j in nearest:
        a, b = centres[i], centres[j]
        line = a + np.linspace(0, 1, 200)[:, None] * (b - a)
        r, c = np.rint(line[:, 1]).astype(int), np.rint(line[:, 0]).astype(int)
        assert grout[r, c].any(), (a, b)
    # Full tiles are squares of the asked size (20 px at 512 -> 8.2 px here).
    areas = np.array([_area(p) for p in _tiles(plan)])
    assert np.median(areas) == pytest.approx(plan.tile ** 2, rel=0.1)


def test_tile_colour_is_the_mean_under_it(photo_at):
    image = photo_at((120, 150), "chelsea")
    painting = paint_with("mosaic", image, seed=5)
    owner = shape_coverage(painting.shapes)
    for k in range(0, len(painting.shapes), 17):
        under = owner == k
        if under.sum() >= 4:
            assert np.allclose(painting.shapes.fill[k, :3], image[under].mean(axis=0),
                               atol=1e-4)
            assert painting.shapes.fill[k, 3] == 1.0


def test_iterations_lower_the_displacement(photo_at):
    plan = plan_mosaic(photo_at((128, 160), "coffee"), MosaicParams(iterations=15), seed=4)
    moves = plan.displacement
    assert len(moves) == 15 and moves[-1] < moves[0] / 3


@pytest.mark.parametrize("preset", ["opus-vermiculatum", "fine-tesserae", "bold-tiles"])
def test_svg_has_one_polygon_per_tile_on_odd_canvases(odd_shape, photo_at, preset):
    image = photo_at(odd_shape, "astronaut")
    painting = paint_with("mosaic", image, preset=preset, seed=1)
    h, w = odd_shape
    assert painting.canvas.shape == (h, w, 3) and painting.canvas.dtype == np.float32
    assert painting.strokes is None and painting.stroke_count > 20
    root = ET.fromstring(painting.to_svg())
    polygons = root.findall(f".//{SVG}polygon")
    assert len(polygons) == len(painting.shapes) == painting.stroke_count
    assert (root.get("width"), root.get("height")) == (str(w), str(h))
    xy = np.array([[float(v) for v in pair.split(",")]
                   for pair in polygons[0].get("points").split()])
    assert np.allclose(xy, painting.shapes.points[:len(xy)], atol=0.006)
    pts = painting.shapes.points
    assert pts.min(axis=0).min() >= -0.5 - 1e-4
    assert np.all(pts.max(axis=0) <= (w - 0.5 + 1e-4, h - 0.5 + 1e-4))
    text = painting.strokes_json()
    assert ShapeSet.from_json(text).to_json() == text


def test_same_seed_same_bytes(photo_at):
    image = photo_at((90, 117), "coffee")
    a, b = (paint_with("mosaic", image, seed=8) for _ in range(2))
    assert a.to_png() == b.to_png() and a.to_svg() == b.to_svg()
    assert paint_with("mosaic", image, seed=9).to_svg() != a.to_svg()


@pytest.mark.parametrize("values, field, shown", [
    ({"tile_size": 1.0}, "tile_size", "1.0"),
    ({"grout_width": -0.5}, "grout_width", "-0.5"),
    ({"grout_red": 1.2}, "grout_red", "1.2"),
    ({"region_borders": "maybe"}, "region_borders", "'maybe'"),
    ({"iterations": "many"}, "iterations", "'many'"),
])
def test_bad_parameters_name_the_value(values, field, shown):
    with pytest.raises(StyleError) as err:
        paint_with("mosaic", np.zeros((10, 10, 3), np.float32), values, seed=0)
    assert err.value.field == field and field in str(err.value) and shown in str(err.value)


def test_the_search_space_paints():
    spec = get_painter("mosaic")
    space = ParameterSpace.for_painter("mosaic", base=spec.get_preset("bold-tiles").params)
    assert "tile_size" in space.names and "grout_red" in space.names
    image = np.random.default_rng(0).random((48, 64, 3)).astype(np.float32)
    for genome in np.random.default_rng(1).random((3, len(space.names))):
        params = space.decode(genome)
        assert isinstance(params, MosaicParams)
        painting = spec.paint(image, params, seed=0)
        assert painting.canvas.shape == (48, 64, 3) and painting.stroke_count > 0


@pytest.mark.parametrize("shape", [(1, 1), (2, 3), (1, 40), (7, 5)], ids=str)
def test_tiny_canvases_paint(shape):
    image = np.random.default_rng(0).random(shape + (3,)).astype(np.float32)
    painting = paint_with("mosaic", image, {"region_borders": "on"}, seed=0)
    assert painting.canvas.shape == shape + (3,)
    ET.fromstring(painting.to_svg())
    if painting.stroke_count:
        assert np.median(np.diff(painting.shapes.offsets)) >= 3
