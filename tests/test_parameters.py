"""Parameter declarations for people (plain label, paper notation, unit, level, log scale) and
``ParameterSet.scaled``, the parameters of the same painting at another size."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from painter.errors import StyleError
from painter.painters.registry import available_painters
from painter.parameters import ParameterSet, param, parameters_of
from painter.style import PRESETS, Style


@dataclass(frozen=True)
class _Brush(ParameterSet):
    width: float = param(8.0, 0.5, 64.0, "strokes", "Width", "Brush width.", unit="px", scale="log",
                         notation="w")
    hops: int = param(6, 0, 40, "strokes", "Hops", "Steps per stroke.", integer=True, unit="px")
    turn: float = param(30.0, 0.0, 90.0, "strokes", "Largest turn", "Degrees.", unit="°",
                        level="advanced")


def test_a_declaration_carries_its_notation_level_unit_and_scale():
    info = {p["name"]: p for p in _Brush.parameter_info()}
    assert info["width"]["notation"] == "w" and info["width"]["scale"] == "log"
    assert info["width"]["level"] == "basic" and info["turn"]["level"] == "advanced"
    assert info["turn"]["unit"] == "°" and info["turn"]["notation"] == ""
    with pytest.raises(ValueError, match="level"):
        param(1.0, 0.0, 2.0, "g", "L", "h", level="expert")
    with pytest.raises(ValueError, match="px"):
        param(1.0, -1.0, 2.0, "g", "L", "h", unit="px")


def test_scaled_multiplies_sizes_in_pixels_only_rounds_integers_and_clamps():
    brush = _Brush(width=10.0, hops=7, turn=45.0)
    small = brush.scaled(0.25)
    assert small.width == pytest.approx(2.5) and small.hops == 2 and small.turn == 45.0
    assert brush.width == 10.0                                   # not mutated
    assert _Brush(width=1.0).scaled(0.1).width == 0.5            # clamped to the range
    assert _Brush(width=40.0).scaled(4).width == 64.0
    assert brush.scaled(1.0) == brush
    for bad in (0, -1, float("nan"), float("inf"), True, "2"):
        with pytest.raises(ValueError, match="factor"):
            brush.scaled(bad)


def test_the_styles_declarations_read_as_plain_names_with_the_papers_symbols():
    info = {p.name: p for p in parameters_of(Style)}
    assert info["stroke_size"].label == "Stroke size" and info["stroke_size"].notation == "d_w"
    assert info["stroke_size"].unit == "px" and info["stroke_size"].scale == "log"
    assert info["curvature_filter"].notation == "f_c" and info["grid_factor"].notation == "f_g"
    assert info["jitter_position"].notation == "j_pos"
    # The lengths are logarithmic too, though they start at 0.
    assert info["max_length"].scale == "log" and info["max_length"].min == 0
    # No help starts with the notation any more: the name says it in words, the symbol is the hint.
    for p in info.values():
        assert not p.notation or not p.help.startswith(p.notation), p.name
    levels = [p.level for p in info.values()]
    assert 5 <= levels.count("basic") <= 14 < len(levels)


def test_a_style_scaled_down_keeps_a_brush_of_half_a_pixel_by_using_fewer_layers():
    style = Style(stroke_size=8.0, layers=3)
    small = style.scaled(0.25)
    assert small.stroke_size == 2.0 and small.layers == 2           # 2 / 2**2 = 0.5 px
    assert small.threshold == style.threshold and small.max_length == style.max_length
    big = style.scaled(4.0)
    assert big.stroke_size == 32.0 and big.layers == 3
    with pytest.raises(StyleError):
        Style(stroke_size=2.0, layers=3)                             # what the adjustment avoids


@pytest.mark.parametrize("name", list(available_painters()))
def test_every_painters_parameters_scale_to_a_valid_set(name):
    spec = available_painters()[name]
    presets = [spec.make_params(preset=p) for p in spec.presets] or [spec.params()]
    for params in presets:
        for factor in (0.05, 0.25, 1.0, 3.0):
            scaled = params.scaled(factor)
            assert type(scaled) is type(params)
            for p in parameters_of(type(params)):
                value = getattr(scaled, p.name)
                assert p.min <= value <= p.max
                if p.unit != "px" and factor >= 1:  # smaller, joint constraints may adjust others
                    assert value == getattr(params, p.name), (name, p.name)
        assert params.scaled(1.0) == params


def test_every_preset_style_scales_to_a_quarter():
    for preset in PRESETS.values():
        small = preset.style.scaled(0.25)
        assert small.stroke_size == pytest.approx(max(1.0, preset.style.stroke_size / 4))
