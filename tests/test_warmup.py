"""painter.painters.warmup: a small painting with every painter, once."""

import numpy as np
import pytest

from painter.errors import StyleError
from painter.painters.registry import get_painter
from painter.painters.warmup import synthetic_photo, warm_up


def test_synthetic_photo_is_a_float_photo_with_edges():
    photo = synthetic_photo((61, 83))
    assert photo.shape == (61, 83, 3) and photo.dtype == np.float32
    assert 0 <= photo.min() and photo.max() <= 1
    gy, gx = np.gradient(photo.mean(axis=2))
    assert np.hypot(gx, gy).max() > 0.2            # a hard edge to trace along
    assert np.array_equal(photo, synthetic_photo((61, 83)))


@pytest.mark.parametrize("shape", [(15, 40), (40, 3)])
def test_synthetic_photo_refuses_tiny_shapes(shape):
    with pytest.raises(ValueError, match="16"):
        synthetic_photo(shape)


def test_warm_up_paints_every_preset_and_reports_progress():
    calls = []
    seconds = warm_up(painters=["litwinowicz", "oil"], shape=(37, 45),
                      progress=lambda done, total, name: calls.append((done, total, name)))
    assert set(seconds) == {"litwinowicz", "oil"} and all(s > 0 for s in seconds.values())
    expected = sum(len(get_painter(n).presets) or 1 for n in ("litwinowicz", "oil"))
    expected += sum(("regions" in get_painter(n).options) + ("ordering" in get_painter(n).options)
                    for n in ("litwinowicz", "oil"))
    assert [c[0] for c in calls] == list(range(1, expected + 1))
    assert {c[1] for c in calls} == {expected}
    assert [c[2] for c in calls] == sorted((c[2] for c in calls), key=["litwinowicz", "oil"].index)


def test_warm_up_names_an_unknown_painter():
    with pytest.raises(StyleError, match="no-such"):
        warm_up(painters=["no-such"])
