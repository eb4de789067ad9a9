"""Feathered region borders (painter.regions.feather): region styles blend over a
band of about the feather's width, strokes of both sides paint there, and a
feather of 0 leaves every byte as it was."""

from pathlib import Path

import numpy as np
import pytest

from painter import get_preset, load_image, paint
from painter.imageio import resize_area
from painter.regions import RegionError, RegionMap
from painter.regions.feather import feather_band, feather_planes, feather_window
from painter.render import render_strokes
from painter.strokes import rgb_to_hsv
from painter.studio import paint_designed
from painter.style import propagate_styles

SHAPE = (61, 83)      # odd, non-square (H, W)
SPLIT = 37            # columns < SPLIT are region 0


def _halves(shape=SHAPE, split=SPLIT):
    labels = np.zeros(shape, np.int32)
    labels[:, split:] = 1
    return labels


@pytest.fixture(scope="module")
def hopper():
    image = load_image(Path(__file__).parent / "data" / "grace_hopper.jpg")
    return resize_area(image, (101, 77))      # (H, W) odd, non-square, close to its aspect


@pytest.mark.parametrize("width", [1, 4, 6, 9, 16])
def test_a_step_becomes_a_ramp_about_the_feather_wide(width):
    labels = _halves()
    step = labels.astype(np.float32) * 10.0 + 2.0
    out = feather_planes({"v": step, "c": 3.0}, labels, width)["v"]
    mixed = (out > 2.0 + 1e-5) & (out < 12.0 - 1e-5)
    counts = mixed.sum(axis=1)
    assert (counts == counts[0]).all()          # the same across every row
    assert abs(int(counts[0]) - width) <= 1     # about ``width`` pixels
    row = out[SHAPE[0] // 2]
    assert (np.diff(row) >= -1e-6).all()        # a monotone ramp
    centre = row[SPLIT - 1:SPLIT + 1].mean()
    assert abs(centre - 7.0) < 0.5 + 10.0 / feather_window(width)
    # Outside the band, exactly the values given; scalars stay scalars.
    band = feather_band(labels, width)
    assert np.array_equal(out[~band], step[~band])
    assert feather_planes({"c": 3.0}, labels, width) == {"c": 3.0}


def test_no_feather_changes_nothing():
    labels = _halves()
    plane = np.random.default_rng(0).random(SHAPE, dtype=np.float32)
    out = feather_planes({"v": plane}, labels, 0)
    assert out["v"] is plane
    assert not feather_band(labels, 0).any()
    assert not feather_band(np.zeros(SHAPE, np.int32), 12).any()   # one region: no border


def test_the_band_follows_any_border_and_inputs_are_kept():
    yy, xx = np.mgrid[0:SHAPE[0], 0:SHAPE[1]]
    labels = (np.hypot(xx - 40, yy - 29) < 17).astype(np.int64)
    before = labels.copy()
    band = feather_band(labels, 8)
    assert np.array_equal(labels, before)
    dist = np.abs(np.hypot(xx - 40, yy - 29) - 17)
    assert band[dist < 2].all()
    assert not band[dist > 8].any()


@pytest.mark.parametrize("bad", [-1, 2.5, "3", True, 10_000])
def test_bad_feather_is_refused_by_name(bad):
    with pytest.raises(RegionError, match="feather"):
        feather_band(_halves(), bad)
    with pytest.raises(ValueError, match="feather"):
        propagate_styles(_halves(), {0: get_preset("impressionist").style,
                                     1: get_preset("van-gogh").style}, feather=bad)


def test_propagated_styles_blend_over_the_band_and_keep_choices_whole():
    labels = _halves()
    a = get_preset("impressionist").style.replace(stroke_size=8.0, renderer=0)
    b = a.replace(stroke_size=24.0, renderer=1)
    hard = propagate_styles(labels, {0: a, 1: b})
    soft = propagate_styles(labels, {0: a, 1: b}, feather=10)
    size = soft.field("stroke_size")
    mixed = ((size > 8.0 + 1e-4) & (size < 24.0 - 1e-4)).sum(axis=1)
    assert (abs(mixed - 10) <= 1).all()
    band = feather_band(labels, 10)
    assert np.array_equal(size[~band], hard.field("stroke_size")[~band])
    assert np.array_equal(soft.field("renderer"), hard.field("renderer"))
    assert np.array_equal(propagate_styles(labels, {0: a, 1: b}, feather=0).field("stroke_size"),
                          hard.field("stroke_size"))


def test_strokes_of_both_sides_paint_in_the_band_only():
    labels = _halves()
    image = np.zeros(SHAPE + (3,), np.float32)
    image[:, :SPLIT] = (0.9, 0.2, 0.1)
    image[:, SPLIT:] = (0.1, 0.3, 0.9)
    style = get_preset("impressionist").style.replace(stroke_size=12.0)
    strokes = paint(image, style, seed=3, lighting=False, regions=labels).strokes
    seeds = np.rint(strokes.points[strokes.offsets[:-1]]).astype(int)
    left = strokes.take(np.flatnonzero(labels[seeds[:, 1], seeds[:, 0]] == 0))
    blank = np.zeros_like(image)
    flat = np.zeros(SHAPE, np.float32)
    hard, _ = render_strokes(left, canvas=blank, height=flat, bristle=0, clip=labels)
    band = feather_band(labels, 8)
    soft, _ = render_strokes(left, canvas=blank, height=flat, bristle=0, clip=labels,
                             clip_open=band)
    none, _ = render_strokes(left, canvas=blank, height=flat, bristle=0, clip=labels,
                             clip_open=np.zeros(SHAPE, bool))
    assert np.array_equal(none, hard)           # nothing open: the clip as before
    painted = soft.max(axis=2) > 0
    right = labels == 1
    assert not (hard.max(axis=2) > 0)[right].any()
    assert painted[right & band].any()          # across the border, inside the band
    assert not painted[right & ~band].any()     # never beyond it
    assert np.array_equal(soft[labels == 0], hard[labels == 0])


def _two_styles():
    grey = get_preset("impressionist").style.replace(shift_saturation=-1.0, stroke_size=6.0)
    vivid = get_preset("impressionist").style.replace(shift_saturation=0.6)
    return grey, vivid


def test_zero_feather_is_the_painting_without_one(hopper):
    h, w = hopper.shape[:2]
    regions = RegionMap.from_labels(_halves((h, w), w // 2 + 1))
    grey, vivid = _two_styles()
    kwargs = {"seed": 5, "regions": regions, "region_styles": {0: grey, 1: vivid}}
    before = paint_designed(hopper, grey, **kwargs)
    after = paint_designed(hopper, grey, feather=0, **kwargs)
    assert after.canvas.tobytes() == before.canvas.tobytes()
    assert after.strokes_json() == before.strokes_json()


def test_a_feathered_border_mixes_both_styles_near_it(hopper):
    h, w = hopper.shape[:2]
    split = w // 2 + 1
    labels = _halves((h, w), split)
    regions = RegionMap.from_labels(labels)
    grey, vivid = _two_styles()
    kwargs = {"seed": 5, "regions": regions, "region_styles": {0: grey, 1: vivid},
              "lighting": False}
    hard = paint_designed(hopper, grey, **kwargs).unlit
    soft = paint_designed(hopper, grey, feather=12, **kwargs).unlit

    def saturation(img, cols):
        return rgb_to_hsv(img[:, cols].reshape(-1, 3))[:, 1].mean()

    near_grey = slice(split - 3, split)         # inside the grey region, in the band
    far_grey = slice(0, split - 10)             # outside the band
    assert saturation(hard, near_grey) < 0.01   # a hard seam: no colour crosses
    assert saturation(soft, near_grey) > saturation(hard, near_grey) + 0.03
    assert saturation(soft, far_grey) < 0.02


def test_implicit_strokes_paint_in_the_band_and_fade_between_renderers(hopper):
    h, w = hopper.shape[:2]
    split = w // 2 + 1
    labels = _halves((h, w), split)
    regions = RegionMap.from_labels(labels)
    implicit = get_preset("impressionist-implicit").style.replace(shift_saturation=-1.0)
    spline = get_preset("impressionist").style.replace(shift_saturation=0.6)
    kwargs = {"seed": 4, "regions": regions, "region_styles": {0: implicit, 1: spline},
              "lighting": False}
    hard = paint_designed(hopper, spline, **kwargs)
    assert paint_designed(hopper, spline, feather=0, **kwargs).canvas.tobytes() \
        == hard.canvas.tobytes()
    soft = paint_designed(hopper, spline, feather=10, **kwargs)
    band = feather_band(labels, 10)
    changed = np.abs(soft.unlit - hard.unlit).max(axis=2) > 1e-4
    assert changed[band].mean() > 0.3                 # the border is repainted ...
    far = np.zeros((h, w), bool)
    far[:, : split - 12] = True
    sat = rgb_to_hsv(soft.unlit.reshape(-1, 3))[:, 1].reshape(h, w)
    assert sat[far].mean() < 0.02                     # ... and the grey side stays grey away from it
    near = np.zeros((h, w), bool)
    near[:, split - 3: split] = True
    hard_sat = rgb_to_hsv(hard.unlit.reshape(-1, 3))[:, 1].reshape(h, w)
    assert sat[near].mean() > hard_sat[near].mean() + 0.03
