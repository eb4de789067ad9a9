"""The stippling painter: dots follow the darkness (Secord), Lloyd's iterations
converge, dots sized by tone (Deussen), the density hook, SVG, determinism, errors."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from painter.errors import StyleError
from painter.painters.registry import get_painter, paint_with
from painter.painters.stippling import (
    CONVERGED,
    StipplingParams,
    jump_flood,
    stipple_density,
    stipple_points,
)
from painter.search.spaces import ParameterSpace
from painter.strokes.shapeset import ShapeSet

SVG = "{http://www.w3.org/2000/svg}"


def _ramp(shape=(90, 200)):
    """White on the left to black on the right."""
    h, w = shape
    tone = np.linspace(1.0, 0.0, w, dtype=np.float32)
    return np.repeat(np.broadcast_to(tone, (h, w))[..., None], 3, axis=2).copy()


def _centres(painting):
    shapes = painting.shapes
    return shapes.points[shapes.offsets[:-1]]


def test_dot_density_follows_darkness_on_a_gradient():
    image = _ramp()
    painting = paint_with("stippling", image, {"dots": 1500, "iterations": 20, "gamma": 1.0},
                          seed=3)
    xs = _centres(painting)[:, 0]
    bins = np.linspace(-0.5, image.shape[1] - 0.5, 11)
    counts = np.histogram(xs, bins)[0]
    centres = (bins[:-1] + bins[1:]) / 2
    darkness = 1.0 - np.interp(centres, np.arange(image.shape[1]), image[0, :, 0])
    assert np.corrcoef(counts, darkness)[0, 1] > 0.8
    assert counts[0] < counts[-1] / 5              # the white end is nearly empty
    # Proportional, not merely increasing: the dots' density is the darkness
    # (the weight kappa^2 undoes the square root of a centroidal tessellation).
    ratio = counts / darkness / (counts.sum() / darkness.sum())
    assert np.all((ratio[darkness > 0.1] > 0.75) & (ratio[darkness > 0.1] < 1.25))


def test_density_follows_darkness_on_a_photo(photo_at):
    image = photo_at((120, 160), "coffee")
    painting = paint_with("stippling", image, {"dots": 2500, "gamma": 1.0}, seed=1)
    xy = np.rint(_centres(painting)).astype(int)
    count = np.zeros(image.shape[:2])
    np.add.at(count, (xy[:, 1], xy[:, 0]), 1.0)
    k = 16                                         # local density in 16 x 16 blocks
    blocks = lambda a: a[:a.shape[0] // k * k, :a.shape[1] // k * k].reshape(
        a.shape[0] // k, k, a.shape[1] // k, k).mean(axis=(1, 3))
    dark = blocks(stipple_density(image, gamma=1.0))
    assert np.corrcoef(blocks(count).ravel(), dark.ravel())[0, 1] > 0.8


@pytest.mark.parametrize("weighted", [True, False], ids=["secord", "lloyd"])
def test_lloyd_iterations_lower_the_displacement_and_energy(photo_at, weighted):
    density = stipple_density(photo_at((96, 128), "astronaut"))
    layout = stipple_points(density, 800, weighted=weighted, iterations=25, rng=5)
    moves = layout.displacement
    assert 10 <= len(moves) <= 25 and np.all(moves >= 0)
    assert moves[-1] < moves[0] / 5
    assert np.mean(moves[-5:]) < np.mean(moves[:5]) / 3
    # The labelling and centroid steps each lower the energy (jump flooding
    # may mislabel a rare pixel: allow a hair).
    energy = layout.energy
    assert np.all(np.diff(energy) <= 1e-6 * energy[0])
    assert energy[-1] < energy[0]


def test_iterations_stop_once_converged(photo_at):
    density = stipple_density(photo_at((60, 80), "astronaut"))
    layout = stipple_points(density, 200, iterations=500, rng=1)
    assert len(layout.displacement) < 500
    assert layout.displacement[-1] < CONVERGED <= layout.displacement[:-1].min()


def test_jump_flood_is_the_nearest_seed_labelling():
    rng = np.random.default_rng(0)
    seeds = rng.random((60, 2)) * (57, 41)
    labels = jump_flood(seeds, (41, 57))
    yy, xx = np.mgrid[0:41, 0:57]
    d = (xx[..., None] - seeds[:, 0]) ** 2 + (yy[..., None] - seeds[:, 1]) ** 2
    nearest = d.argmin(axis=2)
    assert (labels == nearest).mean() > 0.999
    assert (jump_flood(np.zeros((0, 2)), (4, 5)) == -1).all()


def test_lloyd_sizes_dots_by_darkness():
    image = _ramp((80, 160))
    painting = paint_with("stippling", image, preset="deussen", params={"dots": 600}, seed=2)
    shapes = painting.shapes
    xs = _centres(painting)[:, 0]
    assert np.corrcoef(xs, shapes.radius)[0, 1] > 0.8
    # Even spacing: the dots' density no longer follows the tone much.
    counts = np.histogram(xs, np.linspace(-0.5, 159.5, 5))[0]
    assert counts[1:].max() < 2.0 * counts[1:].min()


def test_a_density_map_drives_the_dots(photo_at):
    image = photo_at((60, 90), "astronaut")
    density = np.zeros(image.shape[:2])
    density[:, :30] = 1.0
    painting = paint_with("stippling", image, {"dots": 300}, density=density, seed=4)
    xs = _centres(painting)[:, 0]
    assert len(xs) == 300 and xs.max() < 30.5
    with pytest.raises(StyleError, match=r"shape \(60, 90\)") as err:
        paint_with("stippling", image, density=density[:, :50], seed=4)
    assert err.value.field == "density"
    with pytest.raises(StyleError, match="in \\[0, 1\\]"):
        paint_with("stippling", image, density=density * 3, seed=4)
    with pytest.raises(StyleError, match="finite"):
        paint_with("stippling", image, density=np.full(image.shape[:2], np.nan), seed=4)


def test_a_white_photo_is_blank_paper():
    white = np.ones((40, 50, 3), np.float32)
    painting = paint_with("stippling", white, seed=0)
    assert painting.stroke_count == 0 and np.all(painting.canvas == 1.0)


@pytest.mark.parametrize("preset", ["secord", "deussen", "colour-dots"])
def test_svg_has_one_circle_per_dot_on_odd_canvases(odd_shape, photo_at, preset):
    image = photo_at(odd_shape, "chelsea")
    painting = paint_with("stippling", image, preset=preset, params={"dots": 700, "dot_radius": 5},
                          seed=1)
    h, w = odd_shape
    assert painting.canvas.shape == (h, w, 3) and painting.canvas.dtype == np.float32
    assert painting.strokes is None and isinstance(painting.shapes, ShapeSet)
    pts = _centres(painting)
    assert np.all((pts >= -0.5) & (pts <= (w - 0.5, h - 0.5)))
    root = ET.fromstring(painting.to_svg())
    circles = root.findall(f".//{SVG}circle")
    assert len(circles) == painting.stroke_count == len(painting.shapes) > 600
    assert (root.get("width"), root.get("height")) == (str(w), str(h))
    text = painting.strokes_json()
    again = ShapeSet.from_json(text)
    assert len(again) == len(painting.shapes) and again.to_json() == text
    assert np.allclose(again.points, painting.shapes.points, atol=1e-3)
    # The raster is the dots: their colour where they are, paper between them.
    xy = np.rint(pts).astype(int)
    under = painting.canvas[xy[:, 1], xy[:, 0]]
    fill = painting.shapes.fill[:, :3]
    assert np.abs(under - fill).mean() < 0.6 * np.abs(1.0 - fill).mean()
    assert np.mean(painting.canvas.min(axis=2) > 0.98) > 0.2


def test_same_seed_same_bytes(photo_at):
    image = photo_at((70, 95), "astronaut")
    a, b = (paint_with("stippling", image, {"dots": 400}, seed=9) for _ in range(2))
    assert a.to_png() == b.to_png() and a.to_svg() == b.to_svg()
    c = paint_with("stippling", image, {"dots": 400}, seed=10)
    assert c.to_svg() != a.to_svg()


@pytest.mark.parametrize("values, field, shown", [
    ({"dots": 5}, "dots", "5"),
    ({"method": "voronoi"}, "method", "'voronoi'"),
    ({"gamma": 0.0}, "gamma", "0.0"),
    ({"dot_radius": -1}, "dot_radius", "-1"),
    ({"colour": "blue"}, "colour", "'blue'"),
    ({"iterations": 2.5}, "iterations", "2.5"),
])
def test_bad_parameters_name_the_value(values, field, shown):
    with pytest.raises(StyleError) as err:
        paint_with("stippling", np.zeros((10, 10, 3), np.float32), values, seed=0)
    assert err.value.field == field and field in str(err.value) and shown in str(err.value)


def test_the_search_space_paints():
    spec = get_painter("stippling")
    space = ParameterSpace.for_painter("stippling", base=spec.get_preset("deussen").params)
    assert "dots" in space.names and "method" in space.names
    image = np.random.default_rng(0).random((40, 48, 3)).astype(np.float32)
    genomes = np.random.default_rng(1).random((3, len(space.names)))
    for genome in genomes:
        params = space.decode(genome)
        assert isinstance(params, StipplingParams)
        painting = spec.paint(image, params, seed=0)
        assert painting.canvas.shape == (40, 48, 3) and painting.stroke_count > 0


@pytest.mark.parametrize("shape", [(1, 1), (2, 3), (1, 40), (7, 5)], ids=str)
def test_tiny_canvases_paint(shape):
    image = np.random.default_rng(0).random(shape + (3,)).astype(np.float32)
    painting = paint_with("stippling", image, {"dot_radius": 12.0}, seed=0)
    assert painting.canvas.shape == shape + (3,)
    root = ET.fromstring(painting.to_svg())
    assert len(root.findall(f".//{SVG}circle")) == painting.stroke_count


def test_a_tiny_density_support_caps_the_dots():
    image = np.random.default_rng(0).random((120, 160, 3)).astype(np.float32)
    density = np.zeros((120, 160))
    density[40:50, 60:70] = 1.0
    painting = paint_with("stippling", image, {"dots": 100000}, density=density, seed=0)
    pts = _centres(painting)
    assert 0 < len(pts) < 100000
    assert np.all((pts[:, 0] > 58) & (pts[:, 0] < 71) & (pts[:, 1] > 38) & (pts[:, 1] < 51))
