"""The segmentation-based painter of seed 000 §3.1 (painter.painters.segmentation)."""

import dataclasses
import io
import itertools
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from PIL import Image
from skimage import data

import painter
from painter.errors import ImageError, PaintingCancelled, StyleError
from painter.imageio import resize_to_max, to_float, to_uint8
from painter.order import OrderingError, order_strokes, parse_ordering
from painter.painters import CANVAS_COLOR, Painting
from painter.painters.segmentation import (
    COLOR_BREAK,
    MAX_RINGS,
    PARAMETER_NAMES,
    SUBDIVISIONS,
    SegmentationParams,
    mood_offsets,
    mood_transform,
    paint_candidates,
    paint_segmented,
    plan_segmented,
    prepare,
)
from painter.search import ParameterSpace
from painter.strokes import rgb_to_hsv, sample_strokes

P = SegmentationParams


@pytest.fixture(scope="module", params=[(160, 160), ODD_SHAPES[1]], ids=shape_id)
def astronaut(request, photo_at):
    """Prepared astronaut at 160 x 160, then at an odd, non-square 111 x 173."""
    return prepare(photo_at(request.param, "astronaut"), max_size=max(request.param))


@pytest.fixture(scope="module")
def coffee():
    """Prepared coffee at 128 x 85 (odd and non-square)."""
    return prepare(resize_to_max(to_float(data.coffee()), 128), max_size=128)


def plan(prepared, seed=0, **kw):
    return plan_segmented(prepared, P(**kw), rng=np.random.default_rng(seed))


def stroke_ids(offsets):
    return np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))


# ------------------------------------------------------------ parameters
def test_parameter_names_are_the_genome_order():
    assert tuple(P().to_dict()) == PARAMETER_NAMES
    space = ParameterSpace.segmentation()
    assert space.names == PARAMETER_NAMES
    genome = np.linspace(0, 1, 8)
    assert P(**space.decode(genome)) == P.from_genome(genome)


@pytest.mark.parametrize("name", PARAMETER_NAMES)
@pytest.mark.parametrize("bad", [-0.01, 1.01, float("nan"), float("inf"), True, "0.5", None])
def test_bad_parameter_is_named(name, bad):
    with pytest.raises(StyleError) as err:
        P(**{name: bad})
    assert err.value.field == name
    assert isinstance(err.value, ValueError)
    assert name in str(err.value)


def test_params_round_trip():
    genome = np.linspace(0.0, 1.0, 8)
    params = P.from_genome(genome)
    assert np.array_equal(params.to_genome(), genome)
    assert P.from_dict(params.to_dict()) == params
    assert P.from_dict({"turbulence": 1}) == P(turbulence=1.0)
    assert isinstance(P(max_bend=1).max_bend, float)
    assert P(max_bend=0).bend_degrees == 10 and P(max_bend=1).bend_degrees == 120
    assert P(turbulence=0).rings == 0 and P(turbulence=1).rings == MAX_RINGS


def test_params_bad_containers():
    with pytest.raises(StyleError) as err:
        P.from_dict({"colour_jitter": 0.1, "hue": 0.3})
    assert err.value.field == "hue"
    with pytest.raises(StyleError):
        P.from_dict([0.1] * 8)
    with pytest.raises(StyleError) as err:
        P.from_genome([0.5] * 7)
    assert err.value.field == "genome"
    with pytest.raises(StyleError) as err:
        P.from_genome([0.5] * 7 + [2.0])
    assert err.value.field == "dampening"


# ------------------------------------------------------------ preparation
def test_prepare_region_properties(astronaut):
    prep = astronaut
    labels = prep.regions.labels
    assert prep.image.shape == prep.shape + (3,) and labels.shape == prep.shape
    k = prep.regions.count
    for arr, shape in ((prep.area, (k,)), (prep.mean_color, (k, 3)), (prep.centroid, (k, 2)),
                       (prep.angle, (k,)), (prep.radius, (k,))):
        assert arr.shape == shape
    big = int(np.argmax(prep.area))
    mask = labels == big
    np.testing.assert_allclose(prep.mean_color[big], prep.image[mask].mean(0), atol=1e-5)
    ys, xs = np.nonzero(mask)
    np.testing.assert_allclose(prep.centroid[big], (xs.mean(), ys.mean()), atol=1e-6)
    assert (prep.depth[prep.regions.boundaries()] == 0).all()
    assert (prep.radius >= 1.0).all() and (prep.boundary_radius <= prep.radius).all()
    assert set(np.unique(prep.ring_level)) <= set(range(MAX_RINGS + 1))
    assert prep.timings["segmentation"] > 0
    assert not prep.depth.flags.writeable and not prep.ring_points.flags.writeable


def test_principal_axis_and_large_regions():
    img = np.full((120, 120, 3), 0.9, np.float32)
    yy, xx = np.mgrid[:120, :120]
    # An ellipse with its major axis at +30 degrees (x right, y down).
    a = math.radians(30)
    u = (xx - 60) * math.cos(a) + (yy - 60) * math.sin(a)
    v = -(xx - 60) * math.sin(a) + (yy - 60) * math.cos(a)
    img[(u / 40) ** 2 + (v / 12) ** 2 <= 1] = (0.8, 0.1, 0.1)
    prep = prepare(img, max_size=120)
    assert prep.regions.count == 2
    ellipse = int(np.argmin(prep.area))
    assert abs(prep.angle[ellipse] - 30) < 2          # degrees
    assert prep.elongation[ellipse] > 2.5
    assert prep.angle[1 - ellipse] == 0.0      # the large background: horizontal strokes
    # Interior strokes of the ellipse run along its axis.
    pl = plan(prep, undulation=0)
    sid = stroke_ids(pl.knot_offsets)
    inner = ~pl.boundary & (pl.region == ellipse) & (np.diff(pl.knot_offsets) > 1)
    first = pl.knot_offsets[:-1][inner]
    d = pl.placed[first + 1] - pl.placed[first]
    assert np.allclose(np.degrees(np.arctan2(d[:, 1], d[:, 0])), prep.angle[ellipse], atol=1e-4)
    assert len(sid) == len(pl.placed)


def test_prepare_rejects_bad_input_and_keeps_it():
    with pytest.raises(ImageError):
        prepare(np.zeros((10, 10)))
    with pytest.raises(ImageError):
        prepare(np.full((10, 10, 3), 2.0, np.float32))
    with pytest.raises(ValueError):
        prepare(np.zeros((40, 40, 3), np.float32), granularity=1.5)
    img = to_float(data.coffee()[::6, ::6])
    before = img.copy()
    prepare(img, max_size=64)
    assert np.array_equal(img, before)


# ------------------------------------------------------------ fragmentation
def test_strokes_break_at_colour_steps_and_length_caps():
    # One flat region, painted in horizontal rows: give the colours sampled at
    # its interior control points a step at x = 30 (more than COLOR_BREAK).
    prep = prepare(np.full((48, 64, 3), 0.2, np.float32), max_size=64)
    assert prep.regions.count == 1 and prep.angle[0] == 0
    step = np.where(prep.interior_points[:, :1] >= 30, 0.5, 0.0).astype(np.float32)
    assert 0.5 * math.sqrt(3) > COLOR_BREAK
    stepped = dataclasses.replace(prep, interior_colors=prep.interior_colors + step)
    crossing = {}
    for name, p in (("flat", prep), ("stepped", stepped)):
        pl = plan_segmented(p, P(max_bend=1.0, colour_jitter=0.0, turbulence=0.0), rng=0)
        knots = np.diff(pl.knot_offsets)
        assert knots[~pl.boundary].max() <= 10 and knots[pl.boundary].max() <= 12  # caps
        assert knots[~pl.boundary].max() > 4
        xs = [pl.placed[a:b, 0] for a, b in itertools.pairwise(pl.knot_offsets)]
        crossing[name] = sum(x.min() < 30 <= x.max() for x, b in zip(xs, pl.boundary) if not b)
    assert crossing["flat"] > 0 and crossing["stepped"] == 0


def _turning(knots, offsets):
    """Largest |accumulated signed turning| of each stroke, radians."""
    out = []
    for a, b in itertools.pairwise(offsets):
        d = np.diff(knots[a:b], axis=0)
        if len(d) < 2:
            out.append(0.0)
            continue
        h = np.arctan2(d[:, 1], d[:, 0])
        t = (np.diff(h) + np.pi) % (2 * np.pi) - np.pi
        out.append(np.abs(np.cumsum(t)).max())
    return np.array(out)


def test_max_bend_fragments_fewer_strokes_when_larger(astronaut):
    counts = []
    for bend in (0.0, 0.5, 1.0):
        pl = plan(astronaut, max_bend=bend, turbulence=0.5)
        counts.append(int(pl.boundary.sum()))
        b = np.flatnonzero(pl.boundary)
        off = np.concatenate([[0], np.cumsum(np.diff(pl.knot_offsets)[b])])
        gather = np.concatenate([np.arange(pl.knot_offsets[i], pl.knot_offsets[i + 1])
                                 for i in b])
        turning = _turning(pl.placed[gather], off)
        assert turning.max() <= math.radians(P(max_bend=bend).bend_degrees) + 1e-6
    assert counts[0] > counts[1] > counts[2]


# ------------------------------------------------------------ turbulence
def test_turbulence_adds_boundary_strokes_on_shrunk_regions(astronaut):
    pls = [plan(astronaut, turbulence=t) for t in (0.0, 0.5, 1.0)]
    # More shrunk levels paint more boundary: their rings add knots.  (The
    # stroke count need not grow with the last levels, which hold few short
    # rings, while the random ring starts and caps cut the others anew.)
    n = [int(p.boundary.sum()) for p in pls]
    knots = [int(np.diff(p.knot_offsets)[p.boundary].sum()) for p in pls]
    assert n[0] < n[1] and n[0] < n[2]
    assert knots[0] < knots[1] < knots[2]
    assert pls[0].level.max() == 0
    assert pls[1].level.max() == 4
    assert pls[2].level.max() > 4
    # Deeper levels lie deeper inside their regions.
    p = pls[2]
    sid = stroke_ids(p.knot_offsets)
    h, w = astronaut.shape
    depth = astronaut.depth[np.clip(np.rint(p.placed[:, 1]).astype(int), 0, h - 1),
                            np.clip(np.rint(p.placed[:, 0]).astype(int), 0, w - 1)]
    lev = p.level[sid]
    means = [depth[lev == k].mean() for k in range(3)]
    assert means[0] < means[1] < means[2]
    # The interior strokes do not depend on turbulence.
    assert (~pls[0].boundary).sum() == (~pls[2].boundary).sum()
    # Drawing order: interior first, then levels from the innermost out.
    group = np.where(p.boundary, MAX_RINGS + 1 - p.level, 0)
    assert (np.diff(group) >= 0).all()


# ------------------------------------------------------------ colour
def test_colour_jitter_spreads_stroke_colours(astronaut):
    spreads = []
    for jitter in (0.0, 0.3, 1.0):
        pl = plan(astronaut, colour_jitter=jitter)
        offset = pl.strokes.color[:, :3] - pl.sampled
        dist = np.linalg.norm(offset, axis=1)
        assert dist.max() <= 0.3 * jitter + 1e-5
        spreads.append(float((offset ** 2).sum(1).mean()))
        # Region mean colours are the reference the painting stays close to.
        region_offset = pl.strokes.color[:, :3] - astronaut.mean_color[pl.region]
        spreads[-1] = (spreads[-1], float((region_offset ** 2).sum(1).mean()))
    assert spreads[0][0] == 0.0
    assert spreads[0][0] < spreads[1][0] < spreads[2][0]
    assert spreads[0][1] < spreads[1][1] < spreads[2][1]


def test_mood_offsets_invert_valdez_mehrabian():
    for p, a in ((0.9, 0.5), (0.5, 0.1), (0.2, 0.8), (1.0, 1.0)):
        db, ds = mood_offsets(p, a)
        np.testing.assert_allclose([0.69 * db + 0.22 * ds, -0.31 * db + 0.60 * ds],
                                   [p - 0.5, a - 0.5], atol=1e-12)
    assert mood_offsets(0.5, 0.5) == (0.0, 0.0)
    db, ds = mood_offsets(1.0, 0.5)
    assert db > 0 and ds > 0             # pleasure: brighter, a little more saturated
    db, ds = mood_offsets(0.5, 1.0)
    assert db < 0 and ds > 0             # arousal: more saturated, a little darker


def test_mood_transform_keeps_hue_and_greys():
    rgb = np.array([[0.6, 0.3, 0.2], [0.5, 0.5, 0.5], [0, 0, 0], [0.2, 0.4, 0.8]], np.float32)
    assert np.array_equal(mood_transform(rgb, 0.5, 0.5), rgb)
    for p, a in ((1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.0, 0.0)):
        out = mood_transform(rgb, p, a)
        assert out.dtype == np.float32 and (out >= 0).all() and (out <= 1).all()
        assert np.allclose(out[1], out[1, 0]) and np.array_equal(out[2], rgb[2])
        h0, h1 = rgb_to_hsv(rgb[[0, 3]])[:, 0], rgb_to_hsv(out[[0, 3]])[:, 0]
        np.testing.assert_allclose(h0, h1, atol=2e-3)


def _mean_vs(painting):
    hsv = rgb_to_hsv(painting.unlit.reshape(-1, 3))
    return hsv[:, 2].mean(), hsv[:, 1].mean()


def test_pleasure_and_arousal_move_brightness_and_saturation(coffee):
    def vs(p, a):
        return _mean_vs(paint_segmented(coffee, P(pleasure=p, arousal=a, colour_jitter=0),
                                        seed=4, lighting=False))

    v0, s0 = vs(0.5, 0.5)
    v_p, s_p = vs(1.0, 0.5)
    v_n, s_n = vs(0.0, 0.5)
    assert v_n < v0 < v_p and s_n < s0 < s_p          # dB = +1.24 dP, dS = +0.64 dP
    v_a, s_a = vs(0.5, 1.0)
    v_c, s_c = vs(0.5, 0.0)
    assert s_c < s0 < s_a and v_a < v0 < v_c           # dB = -0.46 dA, dS = +1.43 dA
    # Saturation responds more to arousal than to pleasure, brightness the reverse.
    assert (s_a - s_c) > (s_p - s_n) and (v_p - v_n) > (v_c - v_a)


# ------------------------------------------------------------ curve shape
def _chord_deviation(pl):
    """Distance of every dense control point to the chord between its knots."""
    dense, doff = pl.strokes.points.astype(np.float64), pl.strokes.offsets
    lengths = np.diff(pl.knot_offsets)
    assert np.array_equal(np.diff(doff), (lengths - 1) * SUBDIVISIONS + 1)
    # Span j of a stroke holds dense points j * SUBDIVISIONS + (0 .. SUBDIVISIONS - 1).
    spans = lengths - 1
    span_off = np.concatenate([[0], np.cumsum(spans)])
    sid = stroke_ids(span_off)
    j = np.arange(span_off[-1]) - span_off[sid]
    p = pl.knots[pl.knot_offsets[sid] + j]
    q = pl.knots[pl.knot_offsets[sid] + j + 1]
    d = q - p
    ln = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    dev = []
    for i in range(1, SUBDIVISIONS):
        pts = dense[doff[sid] + j * SUBDIVISIONS + i]
        dev.append(np.abs((pts[:, 0] - p[:, 0]) * d[:, 1] - (pts[:, 1] - p[:, 1]) * d[:, 0]) / ln)
    return np.concatenate(dev)


def test_jaggedness_linear_vs_catmull_rom(coffee):
    # With undulation the knots zig-zag, which the two interpolations treat apart.
    kw = {"turbulence": 0.5, "undulation": 1.0, "dampening": 0.5}
    jag = plan(coffee, jaggedness=1.0, **kw)
    smooth = plan(coffee, jaggedness=0.0, **kw)
    half = plan(coffee, jaggedness=0.5, **kw)
    assert np.array_equal(jag.knots, smooth.knots)
    d1, d0, dh = _chord_deviation(jag), _chord_deviation(smooth), _chord_deviation(half)
    assert d1.max() < 1e-4                      # polyline: every sample on its chord
    assert d0.max() > 0.2 and d0.mean() > 10 * max(d1.mean(), 1e-6)
    np.testing.assert_allclose(dh, d0 / 2, atol=1e-4)   # a linear blend
    # The knots are control points, and the rendered B-spline passes close to them.
    for pl in (jag, smooth):
        dense = pl.strokes.points
        knot_pos = pl.strokes.offsets[stroke_ids(pl.knot_offsets)] + SUBDIVISIONS * (
            np.arange(len(pl.knots)) - pl.knot_offsets[stroke_ids(pl.knot_offsets)])
        np.testing.assert_allclose(dense[knot_pos], pl.knots, atol=1e-4)
        samples, s_off, _ = sample_strokes(dense, pl.strokes.offsets, spacing=0.5,
                                           tolerance=0.02)
        far = []
        for i in range(0, len(pl.strokes), 7):
            k = pl.knots[pl.knot_offsets[i]:pl.knot_offsets[i + 1]]
            s = samples[s_off[i]:s_off[i + 1]]
            far.append(np.sqrt(((k[:, None, :] - s[None]) ** 2).sum(-1)).min(1).max())
        r = pl.strokes.radius[::7]
        assert (np.array(far) <= 0.25 * r + 0.05).all()


def test_undulation_and_dampening(astronaut):
    flat = plan(astronaut, undulation=0.0, turbulence=0.5)
    assert np.array_equal(flat.knots, flat.placed)
    # Interior strokes are straight lines before undulation.
    inner = np.flatnonzero(~flat.boundary & (np.diff(flat.knot_offsets) >= 3))
    for i in inner[:200]:
        k = flat.knots[flat.knot_offsets[i]:flat.knot_offsets[i + 1]]
        d = k[-1] - k[0]
        assert np.abs((k[:, 0] - k[0, 0]) * d[1] - (k[:, 1] - k[0, 1]) * d[0]).max() \
            < 1e-6 * max(1.0, np.hypot(*d))

    def deviation(undulation, dampening):
        pl = plan(astronaut, undulation=undulation, dampening=dampening, turbulence=0.5)
        assert np.array_equal(pl.placed, flat.placed)
        dev = np.hypot(*(pl.knots - pl.placed).T)
        b = pl.boundary[stroke_ids(pl.knot_offsets)]
        r = pl.strokes.radius[stroke_ids(pl.knot_offsets)]
        assert (dev <= 1.5 * undulation * r + 1e-6).all()
        return dev[~b].mean(), dev[b].mean()

    i0, b0 = deviation(1.0, 0.0)
    assert i0 > 0.3 and b0 == 0.0              # dampening 0: interior strokes only
    i1, b1 = deviation(1.0, 1.0)
    assert i1 == 0.0 and b1 > 0.3              # dampening 1: boundary strokes only
    ih, bh = deviation(1.0, 0.5)
    assert 0 < ih < i0 and 0 < bh < b1
    iq, bq = deviation(0.4, 0.0)
    assert 0 < iq < i0 and bq == 0.0           # amplitude grows with p7


# ------------------------------------------------------------ painting
def test_painting_approximates_the_photo(astronaut, coffee):
    for prep in (astronaut, coffee):
        p = paint_segmented(prep, P(), seed=1)
        assert isinstance(p, Painting)
        assert p.canvas.shape == prep.image.shape and p.canvas.dtype == np.float32
        assert p.height.shape == prep.shape and p.height.max() > 0
        err = np.abs(p.canvas - prep.image).mean()
        blank = np.abs(1.0 - prep.image).mean()
        assert err < 0.25 * blank, (err, blank)
        assert not np.array_equal(p.canvas, p.unlit)       # bump-mapped
        assert set(p.timings) >= {"strokes", "render", "lighting", "total"}
        assert p.style == P() and p.ordering.to_string() == "random"
        assert len(p.strokes) > 100


def test_strokes_stay_in_their_region(astronaut):
    pl = plan(astronaut, undulation=0.0, turbulence=0.5)
    labels = astronaut.regions.labels
    pts = pl.strokes.points
    sid = stroke_ids(pl.strokes.offsets)
    col = np.clip(np.rint(pts[:, 0]).astype(int), 0, labels.shape[1] - 1)
    row = np.clip(np.rint(pts[:, 1]).astype(int), 0, labels.shape[0] - 1)
    inside = labels[row, col] == pl.region[sid]
    assert inside.mean() > 0.95
    # Every region is painted.
    assert set(np.unique(pl.region)) == set(range(astronaut.regions.count))


def test_deterministic(coffee):
    params = P(colour_jitter=0.4, undulation=0.6, jaggedness=0.3, turbulence=0.7)
    a = paint_segmented(coffee, params, seed=11)
    b = paint_segmented(coffee, params, seed=11)
    c = paint_segmented(coffee, params, seed=12)
    assert a.to_png() == b.to_png()
    assert a.strokes == b.strokes
    assert a.to_png() != c.to_png()


def test_paint_candidates(coffee):
    rng = np.random.default_rng(5)
    genomes = rng.random((9, 8))
    paintings = paint_candidates(coffee, genomes, seed=3)
    assert len(paintings) == 9
    pngs = [p.to_png() for p in paintings]
    assert len(set(pngs)) == 9
    one = paint_segmented(coffee, P.from_genome(genomes[4]), seed=3)
    assert one.to_png() == pngs[4]
    again = paint_candidates(coffee, [P.from_genome(genomes[0]).to_dict()], seed=3)
    assert again[0].to_png() == pngs[0]


def test_lighting_off_and_progress(coffee):
    seen = []
    p = paint_segmented(coffee, P(), seed=0, lighting=False,
                        progress=lambda f, stage: seen.append((f, stage)))
    assert np.array_equal(p.canvas, p.unlit)
    assert seen[-1][0] == 1.0 and [f for f, _ in seen] == sorted(f for f, _ in seen)

    def cancel(fraction, stage):
        if stage == "rendering":
            raise RuntimeError("stop")

    with pytest.raises(PaintingCancelled):
        paint_segmented(coffee, P(), seed=0, progress=cancel)


def test_bad_arguments(coffee):
    with pytest.raises(StyleError):
        paint_segmented(coffee, {"turbulence": 0.5}, seed=0)
    with pytest.raises(ValueError):
        paint_segmented(coffee, P(), seed=-1)
    with pytest.raises(ValueError):
        paint_segmented(np.zeros((4, 4, 3)), P(), seed=0)


# ------------------------------------------------- what the result reports
def _svg_ground(svg, shape):
    """The colour per pixel of the SVG's background, read from its elements
    (a ``<rect>`` or rectangles ``M x y h w v h h -w z``), without rasterising."""
    root = ET.fromstring(svg)
    ns = "{http://www.w3.org/2000/svg}"
    out = np.full(shape, "", dtype=object)
    covered = np.zeros(shape, np.int64)
    rect = root.find(f"{ns}rect")
    if rect is not None:
        out[:] = rect.get("fill")
        covered += 1
    ground = root.find(f"{ns}g[@shape-rendering='crispEdges']")
    for path in ([] if ground is None else ground.findall(f"{ns}path")):
        for x, y, w, h in re.findall(r"M(\d+) (\d+)h(\d+)v(\d+)h-\d+z", path.get("d")):
            x, y, w, h = int(x), int(y), int(w), int(h)
            out[y:y + h, x:x + w] = path.get("fill")
            covered[y:y + h, x:x + w] += 1
    assert (covered == 1).all()             # every pixel exactly once
    return out


def _hex(rgb8):
    return np.array([f"#{r:02x}{g:02x}{b:02x}" for r, g, b in rgb8.reshape(-1, 3).tolist()],
                    dtype=object).reshape(rgb8.shape[:2])


def test_svg_shows_the_ground_the_png_was_painted_on(coffee):
    p = paint_segmented(coffee, P(pleasure=0.8, arousal=0.2), seed=0, lighting=False)
    # The ground is the mood-transformed region mean colours, one per region...
    expected = mood_transform(coffee.mean_color, 0.8, 0.2)[coffee.regions.labels]
    assert np.array_equal(p.ground, expected)
    # ... and the SVG's background elements carry exactly those colours.
    ground = _svg_ground(p.to_svg(), coffee.shape)
    assert (ground == _hex(to_uint8(p.ground))).all()
    assert len(set(ground.ravel().tolist())) > 1
    # Where no stroke landed, the PNG shows the SVG's background.
    png = np.asarray(Image.open(io.BytesIO(p.to_png())).convert("RGB"))
    bare = p.height == 0
    assert bare.sum() > 0
    assert (_hex(png)[bare] == ground[bare]).all()


def test_layered_paintings_keep_their_white_canvas(coffee):
    p = painter.paint(coffee.image, painter.get_preset("van-gogh").style, seed=0)
    assert p.ground is None and p.background == CANVAS_COLOR
    assert (_svg_ground(p.to_svg(), coffee.shape) == "#ffffff").all()


@pytest.mark.parametrize("ordering", ["random", "rgb-min", "hsv:V(max)S(min)H(warm)@40"])
def test_result_reports_the_ordering_it_used(coffee, ordering):
    params = P(colour_jitter=0.3, turbulence=0.5)
    p = paint_segmented(coffee, params, seed=2, ordering=ordering)
    assert p.ordering == parse_ordering(ordering)
    again = paint_candidates(coffee, [params], seed=2, ordering=ordering)[0]
    assert again.ordering == p.ordering and again.to_png() == p.to_png()
    pl = plan_segmented(coffee, params, rng=2, ordering=ordering)
    assert pl.ordering == p.ordering
    assert np.array_equal(pl.strokes.points, p.strokes.points)
    # Groups stay interior first, then boundary levels from the innermost out...
    group = np.where(pl.boundary, MAX_RINGS + 1 - pl.level, 0)
    assert (np.diff(group) >= 0).all()
    # ... and inside each the strokes are drawn in the reported ordering.
    colors = p.strokes.color[:, :3]
    if p.ordering.method != "random":
        for g in np.unique(group):
            own = colors[group == g]
            assert np.array_equal(own[order_strokes(own, p.ordering, rng=0)], own), g


def test_default_ordering_is_random_and_a_rule_only_reorders(coffee):
    params = P(colour_jitter=0.2)
    by_default = paint_segmented(coffee, params, seed=4)
    assert by_default.ordering == parse_ordering("random")
    ruled = paint_segmented(coffee, params, seed=4, ordering="rgb-max")
    key = lambda s: sorted(map(tuple, np.round(s.color, 6).tolist()))  # noqa: E731
    assert key(ruled.strokes) == key(by_default.strokes)
    assert ruled.to_png() != by_default.to_png()
    with pytest.raises(OrderingError):
        paint_segmented(coffee, params, seed=4, ordering="sideways")
