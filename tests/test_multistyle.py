import cv2
import numpy as np
import pytest
from painter_synth import ODD_FULL_SHAPES, ODD_SHAPES, shape_id

from painter import get_preset, paint
from painter.strokes import rgb_to_hsv
from painter.style import propagate_styles


@pytest.fixture(params=((120, 160),) + ODD_SHAPES, ids=shape_id)
def coffee_any(request, photo_at):
    """coffee at 160 x 120 (exact halvings), then on the odd, non-square canvases."""
    return photo_at(request.param, "coffee")


def _disc_labels(h, w):
    yy, xx = np.mgrid[0:h, 0:w]
    return (np.hypot(xx - w / 2, yy - h / 2) < 40).astype(np.int32)   # 1 = foreground


def _saturation(img, mask):
    return rgb_to_hsv(img[mask])[:, 1].mean()


def test_background_preset_desaturates_background_only(coffee_any):
    img = coffee_any
    labels = _disc_labels(*img.shape[:2])
    fg_style = get_preset("impressionist").style
    bg_style = get_preset("kagaya-pointillism").style.replace(shift_saturation=-0.8)
    smap = propagate_styles(labels, {1: fg_style, 0: bg_style})
    singles = [paint(img, fg_style, seed=k, lighting=False, regions=labels) for k in range(3)]
    multis = [paint(img, smap, seed=k, lighting=False, regions=labels) for k in range(3)]
    single, multi = singles[0], multis[0]
    bg = labels == 0
    fg = cv2.erode(labels.astype(np.uint8), np.ones((17, 17), np.uint8)).astype(bool)
    assert _saturation(multi.unlit, bg) < 0.5 * _saturation(single.unlit, bg)
    # The foreground keeps its look: over a few seeds, the same mean colour and
    # saturation within the seed-to-seed noise (about 0.015 here).
    mean_single = np.mean([p.unlit[fg].mean(0) for p in singles], axis=0)
    mean_multi = np.mean([p.unlit[fg].mean(0) for p in multis], axis=0)
    assert np.abs(mean_multi - mean_single).max() < 0.03
    sat_single = np.mean([_saturation(p.unlit, fg) for p in singles])
    sat_multi = np.mean([_saturation(p.unlit, fg) for p in multis])
    assert abs(sat_multi - sat_single) < 0.03
    # Background strokes are dabs, foreground strokes are long.
    seeds = multi.strokes.points[multi.strokes.offsets[:-1]].astype(int)
    in_fg = labels[seeds[:, 1], seeds[:, 0]] == 1
    assert (multi.strokes.lengths[~in_fg] == 1).all()
    assert multi.strokes.lengths[in_fg].max() > 4


def test_strokes_stay_in_their_seed_region(coffee_any):
    img = coffee_any
    labels = _disc_labels(*img.shape[:2])
    result = paint(img, get_preset("impressionist").style, seed=2, regions=labels)
    s = result.strokes
    region_of_point = labels[np.rint(s.points[:, 1]).astype(int), np.rint(s.points[:, 0]).astype(int)]
    seed_region = np.repeat(region_of_point[s.offsets[:-1]], s.lengths)
    assert (region_of_point == seed_region).all()


def test_clipping_keeps_region_paint_inside_region(coffee_any):
    img = coffee_any
    labels = _disc_labels(*img.shape[:2])
    style = get_preset("impressionist").style
    result = paint(img, style, seed=1, lighting=False, regions=labels)
    s = result.strokes
    seed_xy = np.rint(s.points[s.offsets[:-1]]).astype(int)
    in_fg = labels[seed_xy[:, 1], seed_xy[:, 0]] == 1
    from painter.render import render_strokes
    blank = np.zeros_like(img)
    only_fg, _ = render_strokes(s.take(np.flatnonzero(in_fg)), canvas=blank,
                                height=np.zeros(img.shape[:2], np.float32), bristle=0,
                                clip=labels)
    painted = only_fg.max(axis=2) > 0
    assert painted[labels == 1].mean() > 0.5
    assert not painted[labels == 0].any()
    unclipped, _ = render_strokes(s.take(np.flatnonzero(in_fg)), canvas=blank,
                                  height=np.zeros(img.shape[:2], np.float32), bristle=0)
    assert (unclipped.max(axis=2) > 0)[labels == 0].any()   # clipping really did work


def test_regions_with_their_own_light_direction(coffee_any):
    img = coffee_any
    labels = _disc_labels(*img.shape[:2])
    base = get_preset("kagaya-impressionism").style
    smap = propagate_styles(labels, {0: base.replace(light_azimuth=45.0),
                                     1: base.replace(light_azimuth=225.0)})
    result = paint(img, smap, seed=0, regions=labels)
    assert not np.array_equal(result.canvas, result.unlit)
    assert isinstance(smap.values["light_azimuth"], np.ndarray)


def _stroke_statistics(painting, mask):
    """Seed density, mean radius and mean length of the strokes seeded in ``mask``."""
    s = painting.strokes
    seeds = np.rint(s.points[s.offsets[:-1]]).astype(int)
    inside = mask[seeds[:, 1], seeds[:, 0]]
    assert inside.sum() >= 10
    return {"density": inside.sum() / mask.sum(), "radius": float(s.radius[inside].mean()),
            "length": float(s.lengths[inside].mean())}


@pytest.mark.parametrize("names", [("impressionist", "kagaya-pointillism"),
                                   ("colorist-wash", "van-gogh")], ids="+".join)
@pytest.mark.parametrize("shape, photo", [(ODD_SHAPES[0], "coffee"), (ODD_SHAPES[1], "astronaut"),
                                          (ODD_FULL_SHAPES[0], "chelsea"),
                                          (ODD_FULL_SHAPES[1], "coffee")],
                         ids=lambda v: shape_id(v) if isinstance(v, tuple) else v)
def test_each_region_looks_like_its_own_presets_painting(photo_at, shape, photo, names):
    # Two presets in two regions of an odd-sized photo: inside each region,
    # away from the border, the strokes are those of that region's preset
    # painted alone, not those of the other preset.
    img = photo_at(shape, photo)
    height, width = shape
    labels = np.zeros(shape, np.int32)
    labels[:, :width * 2 // 5] = 1
    styles = {1: get_preset(names[0]).style, 0: get_preset(names[1]).style}
    multi = paint(img, propagate_styles(labels, styles), seed=1, lighting=False, regions=labels)
    single = {rid: paint(img, style, seed=1, lighting=False, regions=labels)
              for rid, style in styles.items()}
    margin = int(max(style.stroke_size for style in styles.values())) + 1
    for rid, other in ((1, 0), (0, 1)):
        interior = cv2.erode((labels == rid).astype(np.uint8),
                             np.ones((margin, margin), np.uint8)).astype(bool)
        got = _stroke_statistics(multi, interior)
        own = _stroke_statistics(single[rid], interior)
        theirs = _stroke_statistics(single[other], interior)
        compared = 0
        for key in got:
            if abs(own[key] - theirs[key]) < 0.1 * max(own[key], theirs[key]):
                continue     # the presets hardly differ here: no evidence either way
            compared += 1
            assert abs(got[key] - own[key]) < abs(got[key] - theirs[key]), (rid, key, got, own,
                                                                            theirs)
        assert compared >= 2, (rid, own, theirs)
