"""painter.studio: designs taken to a working size, the same way for previews and
paintings, on odd and non-square photos."""

import math

import numpy as np
import pytest

from painter import studio
from painter.fields.design import DesignElement, DesignError, design_preview, scale_elements
from painter.imageio import resize_to_max
from painter.painters.layered import paint
from painter.regions import RegionMap
from painter.style import Style, get_preset

SIZES = [(300, 451), (517, 333), (61, 90)]


def _photo(shape, seed=0):
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]].astype(np.float32)
    base = np.dstack([xx / shape[1], yy / shape[0], 0.5 + 0.3 * np.sin(xx / 9.0)])
    return np.clip(base + rng.normal(0, 0.02, base.shape), 0, 1).astype(np.float32)


def _three_regions(shape):
    """Left half 0, right half 2, and a one-pixel region 1 that vanishes when reduced."""
    labels = np.zeros(shape, np.int32)
    labels[:, shape[1] // 2:] = 1
    labels[1, 1] = 2
    return RegionMap.from_labels(np.where(labels == 1, 2, np.where(labels == 2, 1, 0)))


@pytest.mark.parametrize("shape", SIZES)
def test_scaled_elements_keep_their_place_and_stay_inside(shape):
    height, width = shape
    small = studio.work_shape(shape, 64)
    corner = DesignElement("node", width - 0.5, height - 0.5)
    middle = DesignElement.from_radius("wedge", (width - 1) / 2, (height - 1) / 2, 30.0)
    out_corner, out_middle = scale_elements([corner, middle], shape, small)
    out_corner.validate(small)                      # inside the working image
    assert out_corner.x == pytest.approx(small[1] - 0.5)
    assert out_corner.y == pytest.approx(small[0] - 0.5)
    assert out_middle.x == pytest.approx((small[1] - 1) / 2)
    assert out_middle.y == pytest.approx((small[0] - 1) / 2)
    factor = math.sqrt(small[0] / height * small[1] / width)
    assert out_middle.radius == pytest.approx(30.0 * factor)
    assert scale_elements([middle.to_dict()], shape, shape) == [middle]


def test_resampling_drops_a_vanished_region_with_its_style_elements_and_flag():
    shape = (300, 451)
    regions = _three_regions(shape)
    assert regions.count == 3 and regions.areas()[1] == 1
    a, b, c = (Style(stroke_size=s) for s in (4, 8, 12))
    design = studio.resample_design(
        shape, (43, 64), regions=regions, region_styles={0: a, 1: b, 2: c},
        elements=[DesignElement("wedge", 400, 150),                 # region 2 (under it)
                  DesignElement("node", 1, 1, region=1)],           # the tiny region
        zero_field_regions=[1, 2])
    assert design.labels.shape == (43, 64)
    assert set(np.unique(design.labels).tolist()) == {0, 1}
    assert design.region_styles == {0: a, 1: c}
    assert [(e.kind, e.region) for e in design.elements] == [("wedge", 1)]
    assert design.zero_field_regions == (1,)
    with pytest.raises(DesignError, match="zero_field_regions"):
        studio.resample_design(shape, (43, 64), regions=regions, zero_field_regions=[3])
    with pytest.raises(DesignError, match=r"elements\[0\]\.y"):
        studio.resample_design(shape, (43, 64), elements=[DesignElement("node", 3, 400)])


@pytest.mark.parametrize("shape", SIZES)
def test_preview_and_painting_use_identical_element_geometry(monkeypatch, shape):
    """Issue 9 part 3: the field preview scaled elements with separate x and y
    factors, the painting with one; both now take theirs from resample_design."""
    seen = []
    real = studio.design_field

    def spy(image, **kwargs):
        seen.append((image.shape[:2], kwargs["elements"], kwargs["zero_field_regions"]))
        return real(image, **kwargs)

    monkeypatch.setattr(studio, "design_field", spy)
    height, width = shape
    image = _photo(shape)
    elements = [DesignElement.from_radius("wedge", width * 0.3, height * 0.6, 0.2 * width),
                {"kind": "center", "x": width - 0.5, "y": 0.0, "radius": 0.1 * width}]
    _, points = studio.field_preview(image, max_size=48, elements=elements,
                                     zero_field_regions=[0])
    studio.paint_designed(image, get_preset("van-gogh").style, seed=1, max_size=48,
                          elements=elements, zero_field_regions=[0], lighting=False)
    assert len(seen) == 2
    assert seen[0] == seen[1]
    assert seen[0][0] == studio.work_shape(shape, 48)
    # The wedge is found where it was placed, in the photo's pixels.
    wedges = [p for p in points if p["kind"] == "wedge"]
    assert any(math.hypot(p["x"] - width * 0.3, p["y"] - height * 0.6) < 2.5 * width / 48
               for p in wedges), points


@pytest.mark.parametrize("shape", SIZES)
def test_design_preview_takes_a_design_to_its_size_as_paintings_do(monkeypatch, shape):
    """Issue 10: design_preview scaled elements and resized labels with code of its
    own; on the zero field (no image field, whose blur the preview keeps in
    full-size pixels) it now composes the very field a designed painting does."""
    from painter.fields.design import preview as preview_module

    fields = []

    def spy(real):
        def wrapped(*args, **kwargs):
            fields.append(real(*args, **kwargs))
            return fields[-1]
        return wrapped

    monkeypatch.setattr(studio, "design_field", spy(studio.design_field))
    monkeypatch.setattr(preview_module, "compose_field", spy(preview_module.compose_field))
    height, width = shape
    yy, xx = np.mgrid[0:height, 0:width]
    regions = RegionMap.from_labels((xx + 0.6 * yy > 0.55 * width).astype(np.int32))
    elements = [DesignElement.from_radius("wedge", width * 0.2, height * 0.3, 0.2 * width),
                DesignElement.from_radius("center", width * 0.8, height * 0.7, 0.25 * width,
                                          rotation=20.0)]
    image = _photo(shape)
    painted_lic, painted_points = studio.field_preview(
        image, max_size=48, regions=regions, elements=elements, zero_field_regions=[0, 1])
    preview_lic, preview_points = design_preview(
        image, max_size=48, regions=regions, elements=elements, zero_field_regions=[0, 1])
    assert np.array_equal(painted_lic, preview_lic)
    painted, previewed = fields
    assert painted.shape == previewed.shape == studio.work_shape(shape, 48)
    assert np.array_equal(painted.tensor, previewed.tensor)
    assert np.array_equal(painted.strong, previewed.strong)
    # The studio also tells the design's points from the photo's; the points are the same.
    assert [{k: v for k, v in p.items() if k != "source"} for p in painted_points] \
        == preview_points


def test_style_map_preview_of_two_regions_at_an_odd_size():
    shape = (333, 517)
    labels = np.zeros(shape, np.int32)
    labels[:, 300:] = 1
    regions = RegionMap.from_labels(labels)
    small = studio.work_shape(shape, 100)
    image, lo, hi = studio.style_map_preview(
        Style(), "stroke_size", small, regions=regions,
        region_styles={0: Style(stroke_size=4), 1: Style(stroke_size=20)})
    assert image.shape == small + (3,)
    assert (lo, hi) == (4.0, 20.0)
    assert not np.allclose(image[small[0] // 2, 2], image[small[0] // 2, -3])
    uniform, lo, hi = studio.style_map_preview(Style(stroke_size=9), "stroke_size", small)
    assert (lo, hi) == (9.0, 9.0)
    assert np.all(uniform == uniform[0, 0])


def test_without_a_design_paint_designed_is_paint_of_the_reduced_photo():
    image = _photo((61, 90))
    style = get_preset("van-gogh").style
    designed = studio.paint_designed(image, style, seed=3, max_size=40)
    plain = paint(resize_to_max(image, 40), style, seed=3)
    assert np.array_equal(designed.canvas, plain.canvas)


def test_region_styles_paint_each_region_in_its_own_style_at_an_odd_size():
    shape = (61, 90)
    labels = np.zeros(shape, np.int32)
    labels[:, 45:] = 1
    regions = RegionMap.from_labels(labels)
    style = get_preset("van-gogh").style
    painting = studio.paint_designed(
        _photo(shape), style, seed=2, regions=regions,
        region_styles={0: style, 1: Style.from_dict({"stroke_size": 4}, base=style)},
        lighting=False)
    radius = painting.strokes.radius
    xs = np.array([painting.strokes.points[o, 0] for o in painting.strokes.offsets[:-1]])
    assert radius[xs < 40].mean() > radius[xs > 50].mean()


@pytest.fixture(scope="module")
def hopper_small():
    from pathlib import Path

    from painter import load_image
    return resize_to_max(load_image(Path(__file__).parent / "data" / "grace_hopper.jpg"), 151)


def test_field_report_tells_the_designs_singularities_from_the_photos(hopper_small):
    height, width = hopper_small.shape[:2]
    bare = studio.field_report(hopper_small, max_size=151)
    assert bare.changed == 0.0
    assert len(bare.singularities) > 10            # a photo has many degenerate points
    assert {p["source"] for p in bare.singularities} == {"photo"}
    wedge = {"kind": "wedge", "x": width * 0.3, "y": height * 0.7, "radius": 30.0}
    designed = studio.field_report(hopper_small, max_size=151, elements=[wedge],
                                   zero_field_regions=[0])
    ours = [p for p in designed.singularities if p["source"] == "design"]
    assert any(p["kind"] == "wedge" and math.hypot(p["x"] - wedge["x"], p["y"] - wedge["y"]) < 4
               for p in ours), ours
    assert len(ours) < len(bare.singularities)
    # The photo's own field pulls the strokes back: a heavier photo field, less changed.
    light = studio.field_report(hopper_small, max_size=151, elements=[wedge], image_weight=0.1)
    heavy = studio.field_report(hopper_small, max_size=151, elements=[wedge], image_weight=2.0)
    assert 0 < heavy.changed < light.changed < designed.changed <= 1
    with pytest.raises(DesignError, match="image_weight"):
        studio.field_report(hopper_small, elements=[wedge], image_weight=0)


def test_image_weight_reaches_the_painting(hopper_small):
    height, width = hopper_small.shape[:2]
    wedge = {"kind": "center", "x": width * 0.5, "y": height * 0.5, "radius": 40.0}
    style = get_preset("impressionist").style
    kwargs = {"seed": 2, "elements": [wedge], "lighting": False}
    default = studio.paint_designed(hopper_small, style, **kwargs)
    same = studio.paint_designed(hopper_small, style, image_weight=studio.IMAGE_WEIGHT, **kwargs)
    light = studio.paint_designed(hopper_small, style, image_weight=0.05, **kwargs)
    assert same.canvas.tobytes() == default.canvas.tobytes()
    assert light.canvas.tobytes() != default.canvas.tobytes()
