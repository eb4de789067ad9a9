"""Evenly spaced streamlines (painter.painters.streamlines, Jobard and Lefer)."""

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from scipy import ndimage
from scipy.spatial import cKDTree

from painter.errors import PaintingCancelled, StyleError
from painter.fields.design import DesignElement, design_field
from painter.fields.tensor import EdgeField, edge_field
from painter.painters.registry import get_painter, paint_with
from painter.painters.streamlines import (
    PRESETS,
    StreamlineParams,
    evenly_spaced_streamlines,
    line_strokes,
    paint_streamlines,
    place_streamlines,
)
from painter.search import ParameterSpace

P = StreamlineParams


def _line_ids(offsets):
    return np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))


def _close_pairs_of_different_lines(points, offsets, distance):
    """Pairs of points of two different lines closer than ``distance`` (KD-tree)."""
    ids = _line_ids(offsets)
    pairs = cKDTree(points.astype(np.float64)).query_pairs(distance, output_type="ndarray")
    return pairs[ids[pairs[:, 0]] != ids[pairs[:, 1]]]


def _circles(shape, centre):
    """Tensor field whose streamlines are circles around ``centre`` (x, y)."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    phi = np.arctan2(yy - centre[1], xx - centre[0]) + np.pi / 2     # the tangent
    return np.stack([np.cos(2 * phi), np.sin(2 * phi)], axis=-1).astype(np.float32)


def _sampled_directions(tensor, points):
    """Major eigenvectors of ``tensor`` at ``points`` (bilinear in the components)."""
    a = ndimage.map_coordinates(tensor[..., 0], [points[:, 1], points[:, 0]], order=1)
    b = ndimage.map_coordinates(tensor[..., 1], [points[:, 1], points[:, 0]], order=1)
    half = 0.5 * np.arctan2(b, a)
    return np.stack([np.cos(half), np.sin(half)], axis=1)


@pytest.fixture(scope="module")
def photo_field(photo_at_module):
    image = photo_at_module((150, 201), "astronaut")
    return image, edge_field(image, sigma=2.0)


@pytest.fixture(scope="module")
def photo_at_module():
    from skimage import data, transform

    def make(shape, name):
        return transform.resize(getattr(data, name)(), shape,
                                anti_aliasing=True).astype(np.float32)
    return make


# --------------------------------------------------------------- placement
@pytest.mark.parametrize("integrator", ["rk2", "rk4"])
@pytest.mark.parametrize("d_sep, fraction", [(6.0, 0.5), (10.0, 0.8), (4.0, 0.3)])
def test_lines_keep_at_least_d_test_apart(photo_field, d_sep, fraction, integrator):
    _, field = photo_field
    d_test = fraction * d_sep
    points, offsets = evenly_spaced_streamlines(field.tensor, d_sep=d_sep, d_test=d_test,
                                                step=0.5 * d_test, integrator=integrator,
                                                rng=1)
    assert len(offsets) > 20 and np.all(np.diff(offsets) >= 2)
    assert len(_close_pairs_of_different_lines(points, offsets, d_test)) == 0
    # ... yet they are packed: many pairs of lines come closer than d_sep.
    assert len(_close_pairs_of_different_lines(points, offsets, d_sep)) > 50


def test_lines_cover_the_canvas_evenly(photo_field):
    """Jobard and Lefer's seeding leaves no hole much wider than d_sep."""
    _, field = photo_field
    d_sep = 6.0
    points, offsets = evenly_spaced_streamlines(field.tensor, d_sep=d_sep, d_test=3.0,
                                                step=1.0, rng=0)
    h, w = field.shape
    empty = np.ones((h, w), bool)
    pix = np.rint(points).astype(int)
    empty[pix[:, 1], pix[:, 0]] = False
    gap = ndimage.distance_transform_edt(empty)
    assert np.percentile(gap, 99) <= d_sep and gap.max() <= 2.5 * d_sep


def test_lines_follow_the_field(photo_field):
    _, field = photo_field
    points, offsets = evenly_spaced_streamlines(field.tensor, d_sep=6.0, d_test=3.0,
                                                step=1.0, rng=0)
    ids = _line_ids(offsets)
    same = ids[1:] == ids[:-1]
    tangent = np.diff(points.astype(np.float64), axis=0)[same]
    step = np.linalg.norm(tangent, axis=1)
    assert np.allclose(step, 1.0, atol=1e-3)              # arc-length steps
    middle = 0.5 * (points[1:] + points[:-1])[same]
    cos = np.abs(np.sum(tangent / step[:, None] * _sampled_directions(field.tensor, middle),
                        axis=1))
    assert np.median(cos) > 0.999 and np.percentile(cos, 5) > 0.98


@pytest.mark.parametrize("integrator", ["rk2", "rk4"])
def test_circles_stay_circles(integrator):
    """Streamlines of a circular field are circles: RK2 and RK4 keep the radius
    (to far below a pixel around whole turns), and the lines stop short of
    closing onto themselves."""
    shape, centre = (121, 141), (70.3, 60.1)
    tensor = _circles(shape, centre)
    points, offsets = evenly_spaced_streamlines(tensor, d_sep=8.0, d_test=4.0, step=2.0,
                                                integrator=integrator, rng=0)
    r = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1])
    long = np.diff(offsets) > 20
    spread = np.maximum.reduceat(r, offsets[:-1]) - np.minimum.reduceat(r, offsets[:-1])
    assert long.sum() > 5 and np.median(spread[long]) < 0.02
    # The rings inside the canvas turn almost once, stopping d_test short.
    radius = np.array([np.median(r[a:b]) for a, b in zip(offsets[:-1], offsets[1:])])
    turns = (np.diff(offsets) - 1) * 2.0 / (2 * np.pi * radius)
    inside = long & (radius + 2 < min(centre[0], centre[1], shape[1] - centre[0],
                                      shape[0] - centre[1]))
    assert inside.sum() >= 3 and np.all((turns[inside] > 0.8) & (turns[inside] < 1.0))
    other = evenly_spaced_streamlines(tensor, d_sep=8.0, d_test=4.0, step=2.0,
                                      integrator="rk4" if integrator == "rk2" else "rk2",
                                      rng=0)
    assert not np.array_equal(points, other[0])


def test_length_limits():
    tensor = _circles((81, 95), (47.0, 40.0))
    points, offsets = evenly_spaced_streamlines(tensor, d_sep=6.0, d_test=3.0, step=1.0,
                                                min_length=30.0, max_length=60.0, rng=2)
    counts = np.diff(offsets)
    assert counts.min() >= 31 and counts.max() <= 61


def test_flat_field_gives_no_lines():
    points, offsets = evenly_spaced_streamlines(np.zeros((20, 30, 2), np.float32), d_sep=4.0,
                                                d_test=2.0, rng=0)
    assert points.shape == (0, 2) and offsets.tolist() == [0]


def test_a_flat_photo_is_painted_with_horizontal_lines():
    flat = np.full((41, 67, 3), 0.3, np.float32)
    painting = paint_streamlines(flat, P(d_sep=4.0, width=5.0, taper=0.0), seed=0,
                                 lighting=False)
    s = painting.strokes
    d = s.points[s.offsets[1:] - 1] - s.points[s.offsets[:-1]]
    assert len(s) > 5 and np.allclose(d[:, 1], 0, atol=1e-4)
    assert np.allclose(s.color[:, :3], 0.3, atol=1e-6)
    assert np.mean(np.all(painting.canvas == 1.0, axis=2)) < 0.2


def test_seed_gives_the_same_lines_and_another_other_lines(photo_field):
    _, field = photo_field
    params = P(d_sep=6.0)
    a = place_streamlines(field, params, rng=3)
    b = place_streamlines(field, params, rng=3)
    c = place_streamlines(field, params, rng=4)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0][:100], c[0][:100])


# --------------------------------------------------------- design elements
def test_design_elements_steer_the_lines(photo_field):
    image, field = photo_field
    element = DesignElement("center", x=100.0, y=75.0, decay=1.0 / 30.0 ** 2, strength=2.0)
    designed = design_field(image, elements=[element])
    params = P(d_sep=5.0)
    plain = place_streamlines(field, params, rng=0)
    steered = place_streamlines(designed, params, rng=0)
    assert not np.array_equal(plain[0][:200], steered[0][:200])
    # Around a center element the lines circle it: near it they run
    # perpendicular to the radius, which the photo's own lines do not.

    def radial_cos(points, offsets):
        ids = _line_ids(offsets)
        same = ids[1:] == ids[:-1]
        t = np.diff(points.astype(np.float64), axis=0)[same]
        m = 0.5 * (points[1:] + points[:-1])[same]
        r = m - [100.0, 75.0]
        near = (np.hypot(r[:, 0], r[:, 1]) > 4) & (np.hypot(r[:, 0], r[:, 1]) < 20)
        t, r = t[near], r[near]
        return np.abs(np.sum(t * r, 1)) / (np.linalg.norm(t, axis=1) * np.linalg.norm(r, axis=1))

    assert np.median(radial_cos(*steered)) < 0.1
    assert np.median(radial_cos(*plain)) > 0.3
    # The painting follows the field it is given.
    a = paint_streamlines(image, params, seed=0, field=designed)
    b = paint_streamlines(image, params, seed=0)
    assert a.to_png() != b.to_png()
    assert a.to_png() == paint_with("streamlines", image, params, seed=0,
                                    field=designed).to_png()


def test_the_studio_designed_field_steers_a_painting(photo_field):
    from painter.studio import designed_field, field_preview

    image, _ = photo_field
    element = {"kind": "center", "x": 60.0, "y": 50.0, "radius": 25.0}
    assert designed_field(image, image.shape[:2]) is None
    field = designed_field(image, image.shape[:2], elements=[element])
    assert isinstance(field, EdgeField) and field.shape == image.shape[:2]
    expected = design_field(image, elements=[DesignElement.from_dict(element)])
    assert np.array_equal(field.tensor, expected.tensor)
    # A design made on the full-size photo, painted at half its size.
    from painter.imageio import resize_to_max
    small = resize_to_max(image, 100)
    scaled = designed_field(small, image.shape[:2], elements=[element])
    assert scaled.shape == small.shape[:2]
    assert field_preview(image, max_size=100, elements=[element])[0].shape[:2] == small.shape[:2]


# ------------------------------------------------------------------ strokes
def test_strokes_taper_towards_both_ends(photo_field):
    image, field = photo_field
    params = P(d_sep=6.0, taper=12.0, tone=0.0, width=6.0, min_length=40.0)
    points, offsets = place_streamlines(field, params, rng=0)
    strokes = line_strokes(image, points, offsets, params, rng=np.random.default_rng(0))
    assert len(strokes) > len(offsets) - 1
    # The pieces of a line share its end points and texture; their radii
    # rise from the tips to the full width and fall again.
    first = strokes.points[strokes.offsets[:-1]]
    last = strokes.points[strokes.offsets[1:] - 1]
    joined = np.all(last[:-1] == first[1:], axis=1)
    line_start = np.flatnonzero(np.concatenate([[True], ~joined]))
    assert len(line_start) == len(offsets) - 1
    assert np.array_equal(first[line_start], points[offsets[:-1]])
    for s, e in zip(line_start, np.append(line_start[1:], len(strokes))):
        r = strokes.radius[s:e]
        assert len(set(strokes.texture[s:e])) == 1
        assert r[0] < 0.5 * r.max() and r[-1] < 0.5 * r.max()
        assert r.max() == pytest.approx(3.0)
        peak = np.argmax(r)
        assert np.all(np.diff(r[:peak + 1]) >= 0) and np.all(np.diff(r[peak:]) <= 0)
    blunt = line_strokes(image, points, offsets, params.replace(taper=0.0),
                         rng=np.random.default_rng(0))
    assert np.all(blunt.radius == pytest.approx(3.0))


def test_ink_and_tone(photo_field):
    image, field = photo_field
    ink = P(color_source="ink", ink_red=0.2, ink_green=0.1, ink_blue=0.0, tone=1.0, taper=0.0)
    painting = paint_streamlines(image, ink, seed=0, lighting=False)
    assert np.allclose(painting.strokes.color, [0.2, 0.1, 0.0, 1.0])
    # Tone: lines are thinner where the photo is lighter.
    pts = painting.strokes.points[painting.strokes.offsets[:-1]]
    light = image[np.rint(pts[:, 1]).astype(int), np.rint(pts[:, 0]).astype(int)].mean(1)
    r = painting.strokes.radius
    assert np.corrcoef(light, r)[0, 1] < -0.5
    # Photo colours: each piece takes the colour of the photo under it.
    photo = paint_streamlines(image, P(tone=0.0), seed=0, lighting=False)
    s = photo.strokes
    mid = s.points[(s.offsets[:-1] + s.offsets[1:]) // 2]
    under = image[np.rint(mid[:, 1]).astype(int), np.rint(mid[:, 0]).astype(int)]
    assert np.median(np.abs(s.color[:, :3] - under).max(1)) < 0.1


# ---------------------------------------------------------------- painting
@pytest.mark.parametrize("shape", ODD_SHAPES, ids=shape_id)
def test_paints_odd_sizes_and_same_seed_gives_same_bytes(photo_at, shape):
    image = photo_at(shape, "chelsea")
    before = image.copy()
    a = paint_with("streamlines", image, seed=7)
    assert np.array_equal(image, before)
    assert a.canvas.shape == image.shape and a.canvas.dtype == np.float32
    assert a.painter == "streamlines" and a.params == PRESETS["brushed"].params
    assert a.strokes.points[:, 0].max() <= shape[1] - 1
    assert a.strokes.points[:, 1].max() <= shape[0] - 1
    again = paint_with("streamlines", image, seed=7)
    assert a.to_png() == again.to_png() and a.strokes_json() == again.strokes_json()
    assert a.to_png() != paint_with("streamlines", image, seed=8).to_png()
    lit_off = paint_with("streamlines", image, seed=7, lighting=False)
    assert np.array_equal(lit_off.canvas, a.unlit)


@pytest.mark.parametrize("name", list(PRESETS))
def test_presets_paint(photo_at, name):
    image = photo_at((60, 80), "astronaut")
    painting = get_painter("streamlines").paint(image, seed=0, preset=name)
    assert painting.params == PRESETS[name].params and len(painting.strokes) > 0
    if name != "brushed":
        assert painting.to_png() != get_painter("streamlines").paint(
            image, seed=0, preset="brushed").to_png()


def test_progress_and_cancel(photo_at):
    image = photo_at((40, 50), "coffee")
    seen = []
    paint_streamlines(image, seed=0, progress=lambda f, s: seen.append(f))
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)

    def stop(fraction, stage):
        raise RuntimeError("stop")

    with pytest.raises(PaintingCancelled):
        paint_streamlines(image, seed=0, progress=stop)


# -------------------------------------------------------------- parameters
@pytest.mark.parametrize("field, bad", [
    ("d_sep", 1.0), ("d_sep", float("inf")), ("d_test", 0.0), ("d_test", 1.5),
    ("step", 0.0), ("integrator", "euler"), ("integrator", 2), ("width", -1.0),
    ("color_source", "crayon"), ("taper", None), ("tone", "dark"), ("max_length", True),
])
def test_bad_parameters_name_the_value(field, bad):
    with pytest.raises(StyleError) as err:
        get_painter("streamlines").make_params({field: bad})
    assert err.value.field == field and isinstance(err.value, ValueError)
    assert field in str(err.value) and repr(bad) in str(err.value)


def test_bad_field_and_params():
    image = np.full((20, 30, 3), 0.5, np.float32)
    wrong = EdgeField(np.zeros((10, 30, 2), np.float32), np.zeros((10, 30), bool))
    with pytest.raises(StyleError, match=r"\(20, 30\).*\(10, 30\)") as err:
        paint_streamlines(image, seed=0, field=wrong)
    assert err.value.field == "field"
    with pytest.raises(StyleError, match="ndarray"):
        paint_streamlines(image, seed=0, field=np.zeros((20, 30, 2)))
    with pytest.raises(StyleError, match="StreamlineParams"):
        paint_streamlines(image, {"d_sep": 4}, seed=0)
    with pytest.raises(StyleError, match="ordering"):
        paint_with("streamlines", image, seed=0, ordering="random")
    with pytest.raises(ValueError, match="d_test"):
        evenly_spaced_streamlines(np.zeros((5, 5, 2)), d_sep=2.0, d_test=3.0)


def test_the_step_never_exceeds_half_of_d_test():
    params = P(d_sep=4.0, d_test=0.25, step=4.0)
    assert params.test_distance == 1.0 and params.integration_step == 0.5
    assert P(step=0.5).integration_step == 0.5


def test_evolution_space_paints(photo_at):
    space = ParameterSpace.for_painter("streamlines")
    for fixed in ("light_azimuth", "integrator", "color_source", "ink_red"):
        assert fixed not in space.names
    assert "d_sep" in space.names
    image = photo_at((40, 56), "coffee")
    rng = np.random.default_rng(0)
    pngs = set()
    for genome in rng.random((3, space.dim)):
        params = space.decode(genome)
        assert isinstance(params, P)
        pngs.add(paint_with("streamlines", image, params, seed=1).to_png())
    assert len(pngs) == 3
    base = ParameterSpace.for_painter("streamlines", base=PRESETS["pen-and-ink"].params)
    assert base.decode(np.full(base.dim, 0.5)).color_source == 1
