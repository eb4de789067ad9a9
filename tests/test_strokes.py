import json

import jsonschema
import numpy as np
import pytest

from painter.strokes import Stroke, StrokeSet, strokes_schema


def _sample():
    strokes = [Stroke(points=((1.0, 2.0), (3.5, 4.25), (6.0, 7.0)), radius=2.0,
                      color=(0.1, 0.2, 0.3, 1.0), layer=0, texture=7),
               Stroke(points=((10.0, 10.0),), radius=4.0, color=(1.0, 0.5, 0.0, 0.5), layer=1,
                      texture=9)]
    return StrokeSet.from_strokes(strokes, width=20, height=16)


def test_roundtrip_json_and_schema():
    s = _sample()
    doc = json.loads(s.to_json())
    jsonschema.validate(doc, strokes_schema())
    assert StrokeSet.from_json(s.to_json()) == s
    assert Stroke.from_dict(s[0].to_dict()).to_dict() == s[0].to_dict()
    assert len(s) == 2 and s.lengths.tolist() == [3, 1]


def test_take_reorders_without_loops():
    s = _sample()
    t = s.take(np.array([1, 0]))
    assert t[0] == s[1] and t[1] == s[0]
    assert StrokeSet.concatenate([s, t], width=20, height=16)[3] == s[0]


def test_invalid_data_is_rejected():
    with pytest.raises(ValueError):
        StrokeSet.from_dict({"format": "other"})
    doc = json.loads(_sample().to_json())
    doc["version"] = 99
    with pytest.raises(ValueError, match="version"):
        StrokeSet.from_dict(doc)
    doc["version"] = 1
    doc["strokes"][0]["points"] = []
    with pytest.raises(ValueError):
        StrokeSet.from_dict(doc)
    with pytest.raises(ValueError):
        StrokeSet(np.zeros((2, 2)), [0, 3], [1], [[0, 0, 0, 1]], [0], [0], width=4, height=4)


def test_the_json_in_pieces_is_the_json_and_ranges_are_views():
    rng = np.random.default_rng(5)
    n = 97
    offsets = np.concatenate([[0], np.cumsum(rng.integers(1, 5, n))])
    strokes = StrokeSet(rng.random((offsets[-1], 2)) * 50, offsets, rng.random(n) + 1,
                        rng.random((n, 4)), rng.integers(0, 4, n), rng.integers(0, 99, n),
                        width=83, height=61)
    for chunk in (1, 10, 97, 1000):
        assert "".join(strokes.iter_json(chunk=chunk)) == strokes.to_json()
    empty = StrokeSet.empty(width=3, height=2)
    assert json.loads("".join(empty.iter_json())) == json.loads(empty.to_json())
    part = strokes.take_range(10, 20)
    assert part == strokes.take(np.arange(10, 20))
    assert np.shares_memory(part.points, strokes.points)
    assert len(strokes.take_range(90, 200)) == 7 and len(strokes.take_range(5, 2)) == 0
