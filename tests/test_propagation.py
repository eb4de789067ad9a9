import numpy as np
import pytest
from painter_synth import direct_laplace

from painter.errors import StyleError
from painter.style import Style, StyleMap, propagate_styles


def _labels():
    labels = np.zeros((48, 64), np.int32)
    labels[:, 40:] = 1          # right strip: source B
    labels[:16, :16] = 2        # top-left block: source A
    labels[30:, 20:30] = 3      # unassigned island inside region 0
    return labels


A = Style(stroke_size=32, opacity=0.2, layers=1)
B = Style(stroke_size=4, opacity=1.0, layers=3)


def test_sources_fixed_and_filled_within_range():
    labels = _labels()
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


def test_matches_direct_sparse_solve():
    labels = _labels()
    smap = propagate_styles(labels, {2: A, 1: B}, iterations=400)
    fixed = (labels == 2) | (labels == 1)
    values = np.where(labels == 2, 32.0, 4.0)
    exact = direct_laplace(values, fixed)
    assert np.abs(smap.field("stroke_size") - exact).max() < 0.5   # of a 28 range


def test_one_source_is_constant_and_none_is_an_error():
    labels = _labels()
    smap = propagate_styles(labels, {3: A})
    assert smap.is_uniform() and smap.style_at(0, 0) == A
    with pytest.raises(StyleError, match="at least one region"):
        propagate_styles(labels, {})
    with pytest.raises(StyleError, match="region 9"):
        propagate_styles(labels, {9: A})


def test_sample_style_at_and_preview():
    labels = _labels()
    smap = propagate_styles(labels, {2: A, 1: B})
    vals = smap.sample(np.array([0, 0]), np.array([0, 63]))
    assert vals["stroke_size"].tolist() == [32.0, 4.0]
    assert vals["layers"].dtype == np.int64 and vals["layers"].tolist() == [1, 3]
    assert smap.style_at(0, 63) == B
    img, lo, hi = smap.preview("opacity")
    assert img.shape == (48, 64, 3) and img.dtype == np.float32
    assert (lo, hi) == pytest.approx((0.2, 1.0))
    assert not np.allclose(img[0, 0], img[0, 63])
    uni = StyleMap.uniform(A, (4, 4))
    flat = uni.preview("opacity")[0].reshape(-1, 3)
    assert (flat == flat[0]).all()
