"""Filled shapes (ShapeSet): arrays, JSON, the anti-aliased raster and the SVG."""

import xml.etree.ElementTree as ET

import jsonschema
import numpy as np
import pytest

from painter.painters.result import Painting
from painter.render.shapes import render_shapes, shape_coverage, shapes_to_svg
from painter.strokes.shapeset import ShapeDataError, ShapeSet, shapes_schema

SVG = "{http://www.w3.org/2000/svg}"


def _mixed(width=41, height=23):
    circles = ShapeSet.circles([[10.0, 10.0], [30.3, 6.7], [5.0, 18.0]], [4.0, 0.4, 2.0],
                               [[0, 0, 0, 1], [1, 0, 0, 0.5], [0, 0.5, 0, 1]],
                               width=width, height=height)
    square = ShapeSet.polygons([[20, 12], [28, 12], [28, 20], [20, 20]], [0, 4],
                               [0.2, 0.4, 0.6, 1.0], width=width, height=height)
    return ShapeSet(np.concatenate([circles.kind, square.kind]),
                    np.concatenate([circles.points, square.points]),
                    np.concatenate([circles.offsets, square.offsets[1:] + 3]),
                    np.concatenate([circles.radius, square.radius]),
                    np.concatenate([circles.fill, square.fill]), width=width, height=height,
                    background=(0.9, 0.9, 0.8))


def test_json_round_trip_and_schema():
    shapes = _mixed()
    data = shapes.to_dict()
    jsonschema.validate(data, shapes_schema())
    assert [s["type"] for s in data["shapes"]] == ["circle"] * 3 + ["polygon"]
    assert ShapeSet.from_json(shapes.to_json()) == shapes
    assert shapes.to_json() == _mixed().to_json()


@pytest.mark.parametrize("change, message", [
    (dict(radius=[0.0, 1, 1, 0]), "radius"),
    (dict(fill=np.full((4, 4), 2.0)), "fill"),
    (dict(offsets=[0, 1, 2, 3, 5]), "offsets"),
    (dict(background=(1.0, 2.0, 0.0)), "background"),
])
def test_bad_arrays_are_refused(change, message):
    shapes = _mixed()
    args = dict(kind=shapes.kind, points=shapes.points, offsets=shapes.offsets,
                radius=shapes.radius, fill=shapes.fill, background=shapes.background)
    args.update(change)
    with pytest.raises(ShapeDataError, match=message):
        ShapeSet(args.pop("kind"), args.pop("points"), args.pop("offsets"), args.pop("radius"),
                 args.pop("fill"), width=41, height=23, **args)


def test_raster_fills_each_shape_with_its_colour_and_area():
    shapes = _mixed()
    canvas = render_shapes(shapes)
    assert canvas.shape == (23, 41, 3) and canvas.dtype == np.float32
    assert np.allclose(canvas[0, 0], (0.9, 0.9, 0.8))
    assert np.allclose(canvas[10, 10], 0.0)                   # black circle's centre
    assert np.allclose(canvas[16, 24], (0.2, 0.4, 0.6))       # inside the square
    # A black disc of radius 4 lays down its area of ink (anti-aliased edge).
    alone = ShapeSet.circles([[10.3, 9.6]], 4.0, [0, 0, 0, 1], width=25, height=21)
    ink = 1.0 - render_shapes(alone)[..., 0]
    assert ink.sum() == pytest.approx(np.pi * 16, rel=0.02)
    # A dot smaller than a pixel too.
    tiny = ShapeSet.circles([[10.3, 9.6]], 0.3, [0, 0, 0, 1], width=25, height=21)
    assert (1.0 - render_shapes(tiny)[..., 0]).sum() == pytest.approx(np.pi * 0.09, rel=0.02)
    # The square [20, 28] x [12, 20] covers the pixel centres strictly inside it.
    owner = shape_coverage(shapes)
    assert (owner[13:20, 21:28] == 3).all() and (owner[:, 29:] != 3).all()


def test_svg_has_one_element_per_shape_with_its_geometry():
    shapes = _mixed()
    root = ET.fromstring(shapes_to_svg(shapes))
    assert (root.get("width"), root.get("height")) == ("41", "23")
    circles = root.findall(f".//{SVG}circle")
    polygons = root.findall(f".//{SVG}polygon")
    assert len(circles) == 3 and len(polygons) == 1
    assert [float(c.get("r")) for c in circles] == [4.0, 0.4, 2.0]
    assert circles[1].get("fill") == "#ff0000" and circles[1].get("fill-opacity") == "0.500"
    assert circles[0].get("fill-opacity") is None
    assert polygons[0].get("points") == "20.00,12.00 28.00,12.00 28.00,20.00 20.00,20.00"
    assert root.find(f"{SVG}rect").get("fill") == "#e6e6cc"
    empty = ET.fromstring(shapes_to_svg(ShapeSet.empty(width=5, height=3)))
    assert empty.findall(f".//{SVG}circle") == []


def test_a_painting_of_shapes_exports_them():
    shapes = _mixed()
    canvas = render_shapes(shapes)
    painting = Painting(canvas=canvas, unlit=canvas, height=None, strokes=None, timings={},
                        style=None, seed=0, ordering=None, shapes=shapes)
    assert painting.stroke_count == 4
    assert painting.to_svg() == shapes_to_svg(shapes)
    assert ShapeSet.from_json(painting.strokes_json()) == shapes
    assert "4 shapes" in repr(painting)
