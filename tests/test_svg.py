"""Tests of the SVG export (painter.svg)."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from painter.render import strokes_to_svg
from painter.strokes import Stroke, StrokeSet, bspline_to_bezier

NS = {"svg": "http://www.w3.org/2000/svg"}


def sample_set():
    return StrokeSet.from_strokes([
        Stroke(points=((10.0, 20.0), (60.0, 20.0), (110.0, 30.0), (150.0, 60.0)), radius=8,
               color=(0.8, 0.2, 0.1, 1.0), layer=0, texture=1),
        Stroke(points=((30.5, 70.25),), radius=10, color=(0.1, 0.3, 0.8, 0.5), layer=1,
               texture=2),
        Stroke(points=((20.0, 100.0), (60.0, 110.0)), radius=2.5, color=(1.0, 0.8, 0.0, 0.75),
               layer=2, texture=3),
    ], width=160, height=120)


def numbers(d):
    return [float(v) for v in re.findall(r"-?\d+\.\d+", d)]


def test_document_structure():
    text = strokes_to_svg(sample_set(), background=(0.0, 0.5, 1.0))
    root = ET.fromstring(text)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert root.get("version") == "1.1"
    assert (root.get("width"), root.get("height")) == ("160", "120")
    assert root.get("viewBox") == "0 0 160 120"
    rect = root.find("svg:rect", NS)
    assert rect.get("fill") == "#0080ff"
    assert (rect.get("width"), rect.get("height")) == ("160", "120")
    paths = root.findall(".//svg:path", NS)
    assert len(paths) == 3


def test_paths_follow_the_strokes_in_order():
    strokes = sample_set()
    paths = ET.fromstring(strokes_to_svg(strokes)).findall(".//svg:path", NS)
    expected = [("#cc331a", "1.000", "16.00"), ("#1a4dcc", "0.500", "20.00"),
                ("#ffcc00", "0.750", "5.00")]
    for path, (colour, opacity, width) in zip(paths, expected):
        assert path.get("stroke") == colour
        assert path.get("stroke-opacity") == opacity
        assert path.get("stroke-width") == width
        assert path.get("fill") == "none"
        assert path.get("stroke-linecap") == "round"
        assert path.get("stroke-linejoin") == "round"


def test_path_data_is_the_exact_bezier_form():
    strokes = sample_set()
    paths = ET.fromstring(strokes_to_svg(strokes)).findall(".//svg:path", NS)
    d = paths[0].get("d")
    assert d.startswith("M ") and " C " in d
    bez = bspline_to_bezier(np.array(strokes[0].points))
    want = np.concatenate([bez[0, 0], bez[:, 1:, :].ravel()])
    np.testing.assert_allclose(numbers(d), np.round(want, 2), atol=1e-9)
    got = np.array(numbers(d))
    assert tuple(got[:2]) == strokes[0].points[0]          # starts at the first point
    assert tuple(got[-2:]) == strokes[0].points[-1]        # ends at the last point
    # A dab is a zero-length path, drawn as a disc by its round caps.
    assert paths[1].get("d") == "M 30.50 70.25 L 30.50 70.25"


def test_pixel_centres_line_up_with_the_raster():
    root = ET.fromstring(strokes_to_svg(sample_set()))
    assert root.find("svg:g", NS).get("transform") == "translate(0.5 0.5)"


def test_deterministic_text_and_formatting():
    strokes = sample_set()
    a = strokes_to_svg(strokes)
    assert a == strokes_to_svg(strokes)
    assert "-0.00" not in strokes_to_svg(StrokeSet.from_strokes(
        [Stroke(points=((-0.001, 5.0), (10.0, -0.004)), radius=1, color=(0, 0, 0, 1))],
        width=10, height=10))
    for d in re.findall(r' d="([^"]*)"', a):
        assert all(re.fullmatch(r"-?\d+\.\d\d", tok) for tok in d.split() if tok not in "MCL")


def test_empty_set_and_bad_background():
    empty = StrokeSet.empty(width=32, height=16)
    root = ET.fromstring(strokes_to_svg(empty))
    assert root.get("viewBox") == "0 0 32 16"
    assert root.findall(".//svg:path", NS) == []
    with pytest.raises(ValueError, match="background"):
        strokes_to_svg(empty, background=(1.0, 2.0, 0.0))
    with pytest.raises(ValueError, match="background"):
        strokes_to_svg(empty, background=(1.0, 1.0))


def test_many_strokes():
    rng = np.random.default_rng(1)
    n = 500
    lengths = rng.integers(1, 12, n)
    strokes = StrokeSet(rng.uniform(0, 100, (lengths.sum(), 2)),
                        np.concatenate([[0], np.cumsum(lengths)]), rng.uniform(0.5, 9, n),
                        rng.uniform(0, 1, (n, 4)), np.zeros(n), np.arange(n),
                        width=100, height=100)
    paths = ET.fromstring(strokes_to_svg(strokes)).findall(".//svg:path", NS)
    assert len(paths) == n
    for i in (0, 17, n - 1):
        d = paths[i].get("d")
        want = 4 if lengths[i] == 1 else 2 + 6 * (lengths[i] + 1)
        assert len(numbers(d)) == want
        assert paths[i].get("stroke-width") == f"{2 * strokes.radius[i]:.2f}"


def _ground_colours(text, shape):
    """Fill colour per pixel of a document's background rectangles."""
    root = ET.fromstring(text)
    out = np.full(shape, "", dtype=object)
    count = np.zeros(shape, int)
    for rect in root.findall("svg:rect", NS):
        out[:] = rect.get("fill")
        count += 1
    for path in root.findall("svg:g[@shape-rendering='crispEdges']/svg:path", NS):
        for x, y, w, h in re.findall(r"M(\d+) (\d+)h(\d+)v(\d+)h-\d+z", path.get("d")):
            x, y, w, h = int(x), int(y), int(w), int(h)
            out[y:y + h, x:x + w] = path.get("fill")
            count[y:y + h, x:x + w] += 1
    assert (count == 1).all()
    return out


def test_ground_image_is_written_pixel_for_pixel():
    rng = np.random.default_rng(4)
    # Blocks of colour with ragged edges, plus a few single odd pixels.
    ground = rng.random((5, 6, 3))[np.arange(120) // 24][:, np.arange(160) // 27]
    ground[rng.integers(0, 120, 9), rng.integers(0, 160, 9)] = (0.25, 0.5, 0.75)
    text = strokes_to_svg(sample_set(), background=ground.astype(np.float32))
    q = np.rint(ground * 255).astype(int)
    expected = np.array([f"#{r:02x}{g:02x}{b:02x}" for r, g, b in q.reshape(-1, 3).tolist()],
                        dtype=object).reshape(120, 160)
    assert (_ground_colours(text, (120, 160)) == expected).all()
    # One path per colour, drawn before the strokes.
    root = ET.fromstring(text)
    fills = [p.get("fill") for p in root.findall("svg:g[@shape-rendering]/svg:path", NS)]
    assert len(fills) == len(set(fills)) == len(set(expected.ravel().tolist()))
    assert list(root)[0].get("shape-rendering") == "crispEdges"
    # uint8 grounds give the same document.
    assert strokes_to_svg(sample_set(), background=np.rint(ground * 255).astype(np.uint8)) == text


def test_a_uniform_ground_is_the_colour_rectangle():
    colour = (0.2, 0.4, 0.6)
    uniform = np.empty((120, 160, 3), np.float32)
    uniform[:] = colour
    assert strokes_to_svg(sample_set(), background=uniform) == \
        strokes_to_svg(sample_set(), background=colour)


@pytest.mark.parametrize("bad", [np.zeros((120, 159, 3)), np.full((120, 160, 3), 1.5),
                                 np.zeros((120, 160, 3), np.int64), np.zeros((120, 160)),
                                 "white"])
def test_bad_ground_image_is_refused(bad):
    with pytest.raises(ValueError, match="ground|background"):
        strokes_to_svg(sample_set(), background=bad)


def _random_set(n, seed=3):
    rng = np.random.default_rng(seed)
    lengths = rng.integers(1, 6, n)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(lengths, out=offsets[1:])
    return StrokeSet(rng.random((offsets[-1], 2)) * 80, offsets, rng.random(n) * 5 + 0.5,
                     rng.random((n, 4)), rng.integers(0, 3, n), rng.integers(0, 9, n),
                     width=83, height=61)


@pytest.mark.parametrize("chunk", [1, 7, 500])
def test_the_svg_in_pieces_is_the_svg(chunk):
    from painter.render.svg import iter_svg

    strokes = _random_set(211)
    ground = np.random.default_rng(1).random((61, 83, 3)).astype(np.float32)
    for background in ((0.2, 0.4, 0.6), ground):
        pieces = list(iter_svg(strokes, background=background, chunk=chunk))
        assert "".join(pieces) == strokes_to_svg(strokes, background=background)
        assert len(pieces) == 2 + -(-len(strokes) // chunk)
        assert all(p.count("<path") <= chunk for p in pieces[1:-1])
    assert "".join(iter_svg(strokes.take_range(0, 0))) == strokes_to_svg(
        StrokeSet.empty(width=83, height=61))
    with pytest.raises(ValueError, match="chunk"):
        iter_svg(strokes, chunk=0)
    with pytest.raises(ValueError, match="background"):
        iter_svg(strokes, background=(2.0, 0.0, 0.0))
