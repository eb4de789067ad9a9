"""The ``salience`` stroke ordering: least salient strokes drawn first, within every
layer or group, from one salience measurement of the painter's working image."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import spearmanr

from painter.order import (
    Ordering,
    OrderingError,
    order_strokes,
    order_within_layers,
    ordering_salience,
    parse_ordering,
    stroke_salience,
)
from painter.painters.layered import paint
from painter.painters.litwinowicz import paint_litwinowicz
from painter.salience import measure_salience
from painter.style import PRESETS


def test_parse_and_round_trip():
    o = parse_ordering(" Salience ")
    assert o == Ordering(method="salience") and o.to_string() == "salience"
    assert parse_ordering(o.to_dict()) == o
    with pytest.raises(OrderingError, match="salience"):
        parse_ordering("salience@30")


def test_keys_sort_least_salient_first_and_are_required():
    colors = np.random.default_rng(0).random((6, 3))
    keys = np.array([0.5, 0.1, 0.9, 0.1, 0.0, 0.7])
    order = order_strokes(colors, "salience", rng=None, salience=keys)
    assert np.all(np.diff(keys[order]) >= 0)
    layers = np.array([1, 0, 1, 0, 1, 0])
    order = order_within_layers(layers, colors, "salience", rng=None, salience=keys)
    assert list(layers[order]) == [0, 0, 0, 1, 1, 1]
    for lay in (0, 1):
        within = order[layers[order] == lay]
        assert np.all(np.diff(keys[within]) >= 0)
    with pytest.raises(OrderingError, match="salience"):
        order_strokes(colors, "salience", rng=None)
    with pytest.raises(OrderingError, match="salience"):
        order_strokes(colors, "salience", rng=None, salience=keys[:3])
    with pytest.raises(OrderingError, match="finite"):
        order_strokes(colors, "salience", rng=None, salience=np.full(6, np.nan))


def test_ordering_salience_measures_only_for_salience(astronaut_small):
    assert ordering_salience(astronaut_small, "random") is None
    sal = ordering_salience(astronaut_small, "salience")
    assert sal.shape == astronaut_small.shape[:2] and sal.dtype == np.float32
    np.testing.assert_array_equal(sal, measure_salience(astronaut_small).salience)


@pytest.mark.parametrize("shape", [(96, 96), (100, 151)], ids=lambda s: f"{s[0]}x{s[1]}")
def test_layered_strokes_rise_in_salience_within_each_layer(photo_at, shape):
    image = photo_at(shape, "astronaut")
    sal = measure_salience(image).salience
    result = paint(image, PRESETS["impressionist"].style, seed=4, ordering="salience")
    strokes = result.strokes
    keys = stroke_salience(strokes.points, strokes.offsets, sal)
    layer = strokes.layer
    assert np.all(np.diff(layer) >= 0)                  # layers stay bottom to top
    checked = 0
    for lay in np.unique(layer):
        k = keys[layer == lay]
        assert np.all(np.diff(k) >= 0), f"layer {lay}"
        # The key is the stroke's mean salience; the salience at its seed (first
        # control point) still rises with the drawing order.
        first = strokes.offsets[:-1][layer == lay]
        pts = np.rint(strokes.points[first]).astype(int)
        at_seed = sal[np.clip(pts[:, 1], 0, shape[0] - 1), np.clip(pts[:, 0], 0, shape[1] - 1)]
        if len(k) > 20:
            assert spearmanr(np.arange(len(k)), at_seed).statistic > 0.3
            checked += 1
    assert checked
    # Differs from the random order, and the same seed paints the same bytes.
    assert result.ordering.to_string() == "salience"
    other = paint(image, PRESETS["impressionist"].style, seed=4, ordering="random")
    assert not np.array_equal(other.canvas, result.canvas)
    again = paint(image, PRESETS["impressionist"].style, seed=4, ordering="salience")
    assert again.canvas.tobytes() == result.canvas.tobytes()


def test_litwinowicz_and_segmentation_take_salience(astronaut_small):
    from painter.painters.registry import get_painter

    sal = measure_salience(astronaut_small).salience
    lit = paint_litwinowicz(astronaut_small, None, seed=2, ordering="salience")
    keys = stroke_salience(lit.strokes.points, lit.strokes.offsets, sal)
    assert np.all(np.diff(keys) >= 0)
    seg = get_painter("segmentation")
    params = seg.default_params() if hasattr(seg, "default_params") else None
    one = seg.paint(astronaut_small, params, seed=1, ordering="salience")
    two = seg.paint(astronaut_small, params, seed=1, ordering="salience")
    assert one.canvas.tobytes() == two.canvas.tobytes()
    assert one.ordering.to_string() == "salience"
    s = one.strokes
    keys = stroke_salience(s.points, s.offsets, sal)
    # Within the interior group (layer 0) salience rises along the drawing order.
    interior = keys[s.layer == 0]
    assert len(interior) > 10
    assert spearmanr(np.arange(len(interior)), interior).statistic > 0.8


def test_videos_refuse_salience():
    from painter.video import paint_video

    with pytest.raises(OrderingError, match="salience"):
        paint_video(None, seed=0, ordering="salience")
