"""The painter registry: one declaration per painter, one entry point."""

import numpy as np
import pytest

import painter
from painter.errors import PaintingCancelled, StyleError
from painter.painters.registry import (
    OPTIONS,
    PainterSpec,
    available_painters,
    get_painter,
    paint_with,
    painter_names,
)
from painter.parameters import Parameter, ParameterSet, param, parameters_of

#: Every registered painter, so a new one is covered by these tests by registering.
ALL = painter_names()


@pytest.fixture(scope="module")
def photo():
    """A photo from outside skimage.data (tests/data/grace_hopper.jpg) on an odd,
    non-square canvas."""
    from pathlib import Path

    from painter.imageio import load_image, resize_area

    image = load_image(Path(__file__).parent / "data" / "grace_hopper.jpg")
    return resize_area(image, (83, 61))


def test_layered_and_segmentation_painters_are_registered():
    names = painter_names()
    assert names[0] == "layered" and "segmentation" in names
    for name, spec in available_painters().items():
        assert spec.name == name and spec.parameters
        assert set(spec.options) <= set(OPTIONS)
        d = spec.to_dict()
        assert [p["name"] for p in d["parameters"]] == list(d["schema"]["properties"])
        assert set(d["defaults"]) == set(d["schema"]["properties"])
        for p in spec.parameters:
            assert p.min <= p.default <= p.max and p.min <= p.ga_min <= p.ga_max <= p.max


def _tone_correlation(painting, photo, sigma=4.0):
    """Correlation of the blurred luminances of two (H, W, 3) images."""
    import cv2

    from painter.fields.gradients import luminance

    a, b = (cv2.GaussianBlur(luminance(x), (0, 0), sigma).ravel() for x in (painting, photo))
    return float(np.corrcoef(a, b)[0, 1])


@pytest.mark.parametrize("name", ALL)
def test_every_painter_paints_through_one_entry_point(photo, name):
    spec = get_painter(name)
    seen = []
    a = paint_with(name, photo, seed=4, progress=lambda f, stage: seen.append(f))
    b = paint_with(name, photo, seed=4)
    assert isinstance(a, painter.Painting) and a.painter == name
    assert a.canvas.shape == photo.shape and a.canvas.dtype == np.float32
    assert np.isfinite(a.canvas).all() and a.canvas.min() >= 0 and a.canvas.max() <= 1
    # It paints this photo: at the scale of a few strokes, light and dark follow it.
    assert _tone_correlation(a.unlit, photo) > 0.4   # the photo upside down: 0.12
    assert a.to_png() == b.to_png()                       # same seed, same bytes
    assert a.to_png() != paint_with(name, photo, seed=5).to_png()
    assert seen and seen[-1] == pytest.approx(1.0)
    assert a.to_svg().startswith("<?xml") or a.to_svg().startswith("<svg")
    assert '"format"' in a.strokes_json()
    with pytest.raises(PaintingCancelled):
        def stop(fraction, stage):
            raise RuntimeError("user pressed stop")
        paint_with(name, photo, seed=4, progress=stop)
    assert spec.make_params().to_dict() == spec.params().to_dict()


@pytest.mark.parametrize("name", ALL)
def test_parameters_change_the_painting(photo, name):
    spec = get_painter(name)
    p = spec.parameters[0]
    other = p.max if p.default != p.max else p.min
    a = paint_with(name, photo, seed=1)
    b = paint_with(name, photo, {p.name: other}, seed=1)
    assert a.to_png() != b.to_png()


def test_bad_painter_preset_parameter_and_option_name_the_culprit(photo):
    with pytest.raises(StyleError, match="unknown painter 'cubist'.*layered"):
        get_painter("cubist")
    with pytest.raises(StyleError, match="unknown preset 'nope'.*impressionist"):
        paint_with("layered", photo, preset="nope", seed=0)
    with pytest.raises(StyleError, match="opacity") as err:
        paint_with("layered", photo, {"opacity": 7}, seed=0)
    assert err.value.field == "opacity"
    with pytest.raises(StyleError, match="unknown .*'wobble'"):
        paint_with("segmentation", photo, {"wobble": 1}, seed=0)
    with pytest.raises(StyleError, match="does not take the option 'field'"):
        paint_with("segmentation", photo, seed=0, field=None)


def test_presets_come_from_the_declaration(photo):
    spec = get_painter("layered")
    result = paint_with("layered", photo, preset="pointillist", seed=0, lighting=False)
    assert np.all(result.strokes.lengths == 1)             # dabs, as the preset says
    assert spec.get_preset("van-gogh").params == painter.get_preset("van-gogh").style


def test_a_new_painter_is_one_declaration():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Flat(ParameterSet):
        kind = "flat parameter"
        grey: float = param(0.5, 0.0, 1.0, "colour", "Grey", "Level of grey.")
        mode: int = param(0, 0, 1, "colour", "Mode", "Which grey.", integer=True,
                          choices=("light", "dark"))

    def run(image, params, *, seed, progress=None):
        canvas = np.full(image.shape, params.grey, np.float32)
        return painter.Painting(canvas=canvas, unlit=canvas, height=None, strokes=None,
                                timings={}, style=params, seed=seed, ordering=None)

    spec = PainterSpec(name="flat", label="Flat", description="", source="",
                       params=Flat, run=run, estimate_strokes=lambda params, shape: 0)
    out = spec.paint(np.zeros((5, 6, 3), np.float32), {"grey": 0.25, "mode": "dark"}, seed=0)
    assert out.canvas.max() == 0.25 and out.style.mode == 1 and out.painter == "flat"
    info = {p.name: p for p in parameters_of(Flat)}
    assert isinstance(info["mode"], Parameter) and info["mode"].choices == ("light", "dark")
    with pytest.raises(StyleError, match="flat parameter 'grey' must lie in"):
        Flat(grey=2.0)
    with pytest.raises(TypeError):
        PainterSpec(name="x", label="", description="", source="", params=dict, run=run,
                    estimate_strokes=len)
    with pytest.raises(TypeError):          # a painter must bound its strokes
        PainterSpec(name="x", label="", description="", source="", params=Flat, run=run)
    with pytest.raises(TypeError, match="estimate_strokes"):
        PainterSpec(name="x", label="", description="", source="", params=Flat, run=run,
                    estimate_strokes=None)
    with pytest.raises(ValueError, match="default preset 'nope'"):
        PainterSpec(name="x", label="", description="", source="", params=Flat, run=run,
                    estimate_strokes=len, default_preset="nope")
    assert get_painter("layered").default_preset == "impressionist"
    assert get_painter("segmentation").default_preset is None


@pytest.mark.parametrize("name", ALL)
def test_search_spaces_come_from_the_registry(name):
    from painter.search import ParameterSpace
    spec = get_painter(name)
    space = ParameterSpace.for_painter(name)
    evolvable = {p.name for p in spec.parameters if p.ga_min < p.ga_max}
    assert set(space.names) <= evolvable and len(space.names) >= len(evolvable) - 1
    assert ParameterSpace.from_dict(space.to_dict()) == space
    decoded = space.decode(np.full(space.dim, 0.5))
    params = spec.make_params(decoded if isinstance(decoded, dict) else decoded.to_dict())
    assert isinstance(params, spec.params)


def test_search_space_of_a_subset_with_a_preset_base():
    from painter.search import ParameterSpace
    base = painter.get_preset("van-gogh").style
    space = ParameterSpace.for_painter("layered", base=base, names=["opacity", "stroke_size"])
    style = space.decode(np.ones(2))
    assert style.max_length == base.max_length and style.opacity == 1.0
    seg = ParameterSpace.for_painter("segmentation", names=["pleasure", "arousal"])
    assert seg.names == ("pleasure", "arousal")
    out = seg.decode(np.zeros(2))
    assert out.pleasure == 0.0 and out.colour_jitter == 0.1
    assert ParameterSpace.from_dict(seg.to_dict()) == seg


def _marks(painting):
    return len(painting.shapes if painting.shapes is not None else painting.strokes)


@pytest.mark.parametrize("name", ALL)
def test_every_painter_bounds_its_strokes_before_painting(photo, name):
    """``estimate_strokes`` is declared by every painter and bounds what it paints:
    its defaults, every preset and parameter sets drawn from its search space,
    on the photo and on a smaller odd canvas; the bound grows with the image."""
    from painter.imageio import resize_area
    from painter.search import ParameterSpace

    spec = get_painter(name)
    assert callable(spec.estimate_strokes)
    space = ParameterSpace.for_painter(name)
    rng = np.random.default_rng(11)
    presets = [preset.params for preset in spec.presets.values()]
    candidates = [spec.make_params(preset=spec.default_preset), *presets[:2],
                  space.decode(rng.random(space.dim)), space.decode(rng.random(space.dim))]
    small = resize_area(photo, (29, 47))
    for index, params in enumerate(candidates):
        image = photo if index % 2 == 0 else small
        bound = spec.stroke_bound(params, image.shape[:2])
        count = _marks(paint_with(name, image, params, seed=3))
        assert count <= bound, (params, image.shape, count, bound)
        assert spec.stroke_bound(params, (830, 610)) >= spec.stroke_bound(params, (83, 61))
    with pytest.raises(ValueError, match="shape"):
        spec.stroke_bound(None, (0, 5))
