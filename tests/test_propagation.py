import numpy as np
import pytest
from painter_synth import ODD_FULL_SHAPES, direct_laplace, shape_id

from painter.errors import StyleError
from painter.style import NUMERIC_FIELDS, Style, StyleMap, get_preset, propagate_styles
from painter.style.propagation import CHOICE_FIELDS

#: (H, W) of the propagation tests: even, then odd and non-square (wide, tall).
SHAPES = [(48, 64), (47, 65), (67, 45)]
shapes = pytest.mark.parametrize("shape", SHAPES, ids=shape_id)


def _labels(shape=(48, 64)):
    h, w = shape
    labels = np.zeros(shape, np.int32)
    labels[:, w * 5 // 8:] = 1                      # right strip: source B
    labels[:h // 3, :w // 4] = 2                    # top-left block: source A
    labels[h * 5 // 8:, w * 5 // 16:w * 15 // 32] = 3   # unassigned island inside region 0
    return labels


A = Style(stroke_size=32, opacity=0.2, layers=1)
B = Style(stroke_size=4, opacity=1.0, layers=3)


@shapes
def test_sources_fixed_and_filled_within_range(shape):
    labels = _labels(shape)
    smap = propagate_styles(labels, {2: A, 1: B})
    size = smap.field("stroke_size")
    assert np.all(size[labels == 2] == 32) and np.all(size[labels == 1] == 4)
    free = (labels == 0) | (labels == 3)
    assert size[free].min() >= 4 and size[free].max() <= 32
    assert size[free].std() > 1          # really varies between the sources
    # Unchanged parameters stay scalar constants.
    assert smap.values["curvature_filter"] == A.curvature_filter
    # The discrete Laplacian is near zero inside the unassigned area.
    lap = (np.roll(size, 1, 0) + np.roll(size, -1, 0) + np.roll(size, 1, 1)
           + np.roll(size, -1, 1) - 4 * size)
    inner = free.copy()
    inner[[0, -1], :] = False
    inner[:, [0, -1]] = False
    for axis in (0, 1):
        for shift in (1, -1):
            inner &= np.roll(free, shift, axis)
    assert np.abs(lap[inner]).mean() < 0.05 * (32 - 4)


@shapes
def test_matches_direct_sparse_solve(shape):
    labels = _labels(shape)
    smap = propagate_styles(labels, {2: A, 1: B}, iterations=1000)
    fixed = (labels == 2) | (labels == 1)
    values = np.where(labels == 2, 32.0, 4.0)
    exact = direct_laplace(values, fixed)
    assert np.abs(smap.field("stroke_size") - exact).max() < 0.5   # of a 28 range


@shapes
def test_one_source_is_constant_and_none_is_an_error(shape):
    labels = _labels(shape)
    smap = propagate_styles(labels, {3: A})
    assert smap.is_uniform() and smap.style_at(0, 0) == A
    with pytest.raises(StyleError, match="at least one region"):
        propagate_styles(labels, {})
    with pytest.raises(StyleError, match="region 9"):
        propagate_styles(labels, {9: A})


@shapes
def test_sample_style_at_and_preview(shape):
    labels = _labels(shape)
    right = shape[1] - 1
    smap = propagate_styles(labels, {2: A, 1: B})
    vals = smap.sample(np.array([0, 0]), np.array([0, right]))
    assert vals["stroke_size"].tolist() == [32.0, 4.0]
    assert vals["layers"].dtype == np.int64 and vals["layers"].tolist() == [1, 3]
    assert smap.style_at(0, right) == B
    img, lo, hi = smap.preview("opacity")
    assert img.shape == shape + (3,) and img.dtype == np.float32
    assert (lo, hi) == pytest.approx((0.2, 1.0))
    assert not np.allclose(img[0, 0], img[0, right])
    uni = StyleMap.uniform(A, (4, 4))
    flat = uni.preview("opacity")[0].reshape(-1, 3)
    assert (flat == flat[0]).all()


def _two_presets():
    a, b = get_preset("impressionist").style, get_preset("kagaya-pointillism").style
    varying = [n for n in NUMERIC_FIELDS if getattr(a, n) != getattr(b, n)]
    assert len(varying) > 4      # more channels than OpenCV resamples at once
    return a, b, varying


@pytest.mark.parametrize("shape", SHAPES + list(ODD_FULL_SHAPES), ids=shape_id)
def test_two_presets_propagate_every_differing_parameter(shape):
    labels = _labels(shape)
    a, b, varying = _two_presets()
    smap = propagate_styles(labels, {2: a, 1: b})
    free = (labels == 0) | (labels == 3)
    for name in NUMERIC_FIELDS:
        field = smap.field(name)
        assert field.shape == shape
        if name not in varying:
            assert smap.values[name] == getattr(a, name)
            continue
        va, vb = np.float32(getattr(a, name)), np.float32(getattr(b, name))   # maps are float32
        assert np.all(field[labels == 2] == va) and np.all(field[labels == 1] == vb), name
        assert min(va, vb) <= field[free].min() and field[free].max() <= max(va, vb), name
        if name in CHOICE_FIELDS:
            # A choice is taken whole, one per region, not blended.
            for rid in (0, 3):
                assert len(np.unique(field[labels == rid])) == 1, name
            continue
        assert field[free].std() > 0, name
    # The maps are float32: the styles read back agree to float32 precision.
    for (row, col), style in (((0, 0), a), ((shape[0] - 1, shape[1] - 1), b)):
        assert smap.style_at(row, col).to_dict() == pytest.approx(style.to_dict(), rel=1e-6)


def test_sample_of_named_fields_is_the_full_sample_cut_down():
    labels = np.repeat(np.arange(83)[None, :] * 2 // 83, 61, axis=0)
    smap = propagate_styles(labels, {0: get_preset("impressionist").style,
                                     1: get_preset("pointillist").style})
    rows, cols = np.array([0, 30, 60]), np.array([0, 41, 82])
    full = smap.sample(rows, cols)
    some = smap.sample(rows, cols, names=("threshold", "layers"))
    assert list(some) == ["threshold", "layers"]
    for name in some:
        assert some[name].dtype == full[name].dtype
        np.testing.assert_array_equal(some[name], full[name])
    with pytest.raises(ValueError, match="no_such"):
        smap.sample(rows, cols, names=("no_such",))
