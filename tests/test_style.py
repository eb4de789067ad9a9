import json
import math

import numpy as np
import pytest

from painter.errors import StyleError
from painter.style import PRESETS, Style, get_preset, style_schema


def test_roundtrip_default_and_presets():
    for style in [Style()] + [p.style for p in PRESETS.values()]:
        assert Style.from_dict(style.to_dict()) == style
        assert Style.from_dict(json.loads(json.dumps(style.to_dict()))) == style


def test_all_presets_present():
    assert set(PRESETS) == {
        "impressionist", "expressionist", "colorist-wash", "pointillist", "van-gogh",
        "kagaya-colorist-wash", "kagaya-impressionism", "kagaya-pointillism", "fracture",
        "impressionist-implicit", "kagaya-colorist-wash-implicit",
        "kagaya-impressionism-implicit"}


def test_hertzmann_values_from_the_paper():
    imp = PRESETS["impressionist"].style
    assert (imp.threshold, imp.brush_radii, imp.curvature_filter,
            imp.opacity, imp.grid_factor, imp.min_length, imp.max_length) == (
        100, (8, 4, 2), 1.0, 1.0, 1.0, 4, 16)
    # f_σ = 0.5 as the code blurs it: σ/6 in a kernel exp(-x²/(2π s²)).
    assert imp.blur_factor == pytest.approx(0.5 * np.sqrt(np.pi) / 6, abs=0.01)
    exp = PRESETS["expressionist"].style
    assert (exp.threshold, exp.curvature_filter, exp.opacity, exp.min_length,
            exp.jitter_value) == (50, 0.25, 0.7, 10, 0.5)
    wash = PRESETS["colorist-wash"].style
    # The code's RGBjit 0.3 draws ±0.15; our jitter_rgb draws ±j.
    assert (wash.threshold, wash.opacity, wash.jitter_rgb) == (200, 0.5, 0.3 / 2)
    pt = PRESETS["pointillist"].style
    assert (pt.brush_radii, pt.grid_factor, pt.max_length, pt.jitter_value,
            pt.jitter_hue) == ((4, 2), 0.5, 0, 1.0, 0.3)


def test_kagaya_traits_are_real():
    vg, wash, imp = (PRESETS[n].style for n in ("van-gogh", "kagaya-colorist-wash",
                                                "kagaya-impressionism"))
    pt, fr = PRESETS["kagaya-pointillism"].style, PRESETS["fracture"].style
    # Van Gogh: short, opaque, one layer, edges and texture lit.
    assert vg.max_length < imp.max_length and vg.opacity == 1 and vg.layers == 1
    assert vg.brush_height > 0 and vg.stroke_height > 0
    # Colorist wash: long, translucent, three layers, only edges lit.
    assert wash.opacity < 1 and wash.layers == 3 and wash.brush_height == 0 < wash.stroke_height
    # Impressionism: long, opaque, three layers, both lit.
    assert imp.opacity == 1 and imp.layers == 3 and imp.brush_height > 0 < imp.stroke_height
    # Pointillism and Fracture: round dabs, large position jitter, small colour jitter.
    for s in (pt, fr):
        assert s.max_length == 0 and s.jitter_position >= 1 and 0 < s.jitter_rgb < 0.1
    assert not pt.lighting_enabled and fr.brush_height > 0 and fr.stroke_height > 0


@pytest.mark.parametrize("field,value", [
    ("opacity", 1.5), ("opacity", -0.1), ("threshold", math.nan), ("stroke_size", math.inf),
    ("layers", 2.5), ("layers", 0), ("max_length", "long"), ("jitter_rgb", True),
])
def test_bad_values_name_the_field(field, value):
    with pytest.raises(StyleError, match=field) as info:
        Style.from_dict({field: value})
    assert info.value.field == field
    assert isinstance(info.value, ValueError)


def test_cross_field_validation():
    with pytest.raises(StyleError, match="min_length") as info:
        Style(min_length=10, max_length=5)
    assert info.value.field == "min_length"
    with pytest.raises(StyleError, match="layers"):
        Style(stroke_size=4, layers=8)


def test_unknown_field_and_non_dict():
    with pytest.raises(StyleError, match="colour_jitter"):
        Style.from_dict({"colour_jitter": 1})
    with pytest.raises(StyleError):
        Style.from_dict([1, 2])
    with pytest.raises(StyleError, match="nope"):
        Style().replace(nope=1)


def test_partial_overrides_over_a_base():
    base = get_preset("van-gogh").style
    s = Style.from_dict({"opacity": 0.5}, base=base)
    assert s.opacity == 0.5 and s.max_length == base.max_length
    assert Style.from_dict({"layers": 2.0}).layers == 2  # integral floats are accepted


def test_unknown_preset_lists_known():
    with pytest.raises(StyleError, match="impressionist"):
        get_preset("cubist")


def test_parameter_info_and_schema_cover_every_field():
    names = [i["name"] for i in Style.parameter_info()]
    assert names == list(Style().to_dict())
    groups = {i["group"] for i in Style.parameter_info()}
    assert groups == {"strokes", "colour", "layers", "lighting", "renderer"}
    for i in Style.parameter_info():
        assert i["min"] <= i["ga_min"] <= i["ga_max"] <= i["max"], i["name"]
        assert i["min"] <= i["default"] <= i["max"]
    assert set(style_schema()["properties"]) == set(names)
