import json
import xml.etree.ElementTree as ET

import jsonschema
import numpy as np
import pytest
from painter_synth import concentric_circles

import painter
from painter import PRESETS, PaintingCancelled, Style, get_preset, paint
from painter.strokes import strokes_schema

IMP = get_preset("impressionist").style


def _error(result, image):
    return float(np.abs(result.unlit - image).mean())


def test_error_falls_with_each_added_layer(astronaut_any):
    errors = [_error(paint(astronaut_any, IMP.replace(layers=k), seed=3, lighting=False),
                     astronaut_any) for k in (1, 2, 3)]
    assert errors[0] > errors[1] > errors[2]


def test_lower_threshold_adds_strokes_and_lowers_error(astronaut_any):
    loose = paint(astronaut_any, IMP.replace(threshold=150), seed=1, lighting=False)
    tight = paint(astronaut_any, IMP.replace(threshold=30), seed=1, lighting=False)
    assert len(tight.strokes) > len(loose.strokes)
    assert _error(tight, astronaut_any) < _error(loose, astronaut_any)


@pytest.mark.parametrize("size", [128, (121, 161), (161, 121)], ids=str)
def test_strokes_follow_the_field_on_concentric_circles(size):
    img, (cx, cy) = concentric_circles(size, period=5.0)
    result = paint(img, IMP.replace(layers=2, stroke_size=8, threshold=20), seed=0,
                   lighting=False)
    doc = json.loads(result.strokes_json())
    cos = []
    for s in doc["strokes"]:
        pts = np.array(s["points"])
        if len(pts) < 2:
            continue
        seg = np.diff(pts, axis=0)
        mid = (pts[1:] + pts[:-1]) / 2 - (cx, cy)
        r = np.hypot(mid[:, 0], mid[:, 1])
        ok = (r > 10) & (r < 55)
        tangent = np.stack([-mid[:, 1], mid[:, 0]], 1) / np.maximum(r, 1e-6)[:, None]
        c = np.abs((seg * tangent).sum(1)) / np.maximum(np.hypot(seg[:, 0], seg[:, 1]), 1e-6)
        cos.extend(c[ok])
    assert len(cos) > 200
    assert np.mean(cos) > 0.9


def test_same_seed_same_bytes_other_seed_differs(astronaut_any):
    style = get_preset("van-gogh").style
    a = paint(astronaut_any, style, seed=11)
    b = paint(astronaut_any, style, seed=11)
    c = paint(astronaut_any, style, seed=12)
    assert a.to_png() == b.to_png() and a.to_svg() == b.to_svg()
    assert a.strokes_json() == b.strokes_json()
    assert a.to_png() != c.to_png() and a.to_svg() != c.to_svg()
    assert a.strokes_json() != c.strokes_json()


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_paints(name, chelsea_any):
    style = PRESETS[name].style
    assert Style.from_dict(style.to_dict()) == style
    result = paint(chelsea_any, style, seed=0)
    assert result.canvas.shape == chelsea_any.shape and result.canvas.dtype == np.float32
    assert 0 <= result.canvas.min() and result.canvas.max() <= 1
    assert len(result.strokes) > 50
    layers = set(np.unique(result.strokes.layer).tolist())
    assert 0 in layers and layers <= set(range(style.layers))
    # The painting resembles the photo far better than a blank canvas does.
    assert _error(result, chelsea_any) < 0.5 * np.abs(1 - chelsea_any).mean()


def test_dab_presets_make_single_point_strokes(chelsea_any):
    result = paint(chelsea_any, PRESETS["kagaya-pointillism"].style, seed=0)
    assert (result.strokes.lengths == 1).all()
    long = paint(chelsea_any, PRESETS["impressionist"].style, seed=0)
    assert long.strokes.lengths.max() > 4


def test_outputs_parse_and_validate(astronaut_any):
    result = paint(astronaut_any, IMP, seed=5)
    root = ET.fromstring(result.to_svg())
    paths = root.findall(".//{http://www.w3.org/2000/svg}path")
    assert len(paths) == len(result.strokes)
    height, width = astronaut_any.shape[:2]
    assert root.get("viewBox").split() == ["0", "0", str(width), str(height)]
    doc = json.loads(result.strokes_json())
    jsonschema.validate(doc, strokes_schema())
    assert (doc["width"], doc["height"]) == (width, height)
    png = painter.load_image(result.to_png())
    assert png.shape == (height, width, 3)


def test_lighting_switch(astronaut_any):
    lit = paint(astronaut_any, IMP, seed=2)
    off = paint(astronaut_any, IMP, seed=2, lighting=False)
    assert np.array_equal(off.canvas, off.unlit)
    assert np.array_equal(lit.unlit, off.unlit)
    assert not np.array_equal(lit.canvas, lit.unlit)
    flat = paint(astronaut_any, IMP.replace(brush_height=0, stroke_height=0), seed=2)
    assert np.array_equal(flat.canvas, flat.unlit)


def test_ordering_changes_painting_not_first_layer_strokes(astronaut_any):
    a = paint(astronaut_any, IMP, seed=4, ordering="rgb-min", lighting=False)
    b = paint(astronaut_any, IMP, seed=4, ordering="rgb-max", lighting=False)
    # The bottom layer plans the same strokes; only their order differs.
    assert (a.strokes.layer == 0).sum() == (b.strokes.layer == 0).sum()
    assert not np.array_equal(a.canvas, b.canvas)
    # Within each layer, rgb-min draws dark strokes last (on top).
    for layer in np.unique(a.strokes.layer):
        col = a.strokes.color[a.strokes.layer == layer, :3].astype(np.float64)
        intensity = (col ** 2).sum(1)
        assert np.all(np.diff(intensity) <= 1e-9)
    assert np.all(np.diff(a.strokes.layer) >= 0)


def test_progress_reaches_one_and_cancel_raises(astronaut_any):
    seen = []
    paint(astronaut_any, IMP, seed=0, progress=lambda f, s: seen.append((f, s)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and len(seen) >= 10
    assert all(isinstance(s, str) and s for _, s in seen)

    def cancel(fraction, stage):
        if fraction > 0.3:
            raise RuntimeError("user pressed cancel")

    with pytest.raises(PaintingCancelled):
        paint(astronaut_any, IMP, seed=0, progress=cancel)


def test_inputs_are_checked_and_not_mutated(astronaut_any):
    image = astronaut_any.copy()
    paint(image, IMP, seed=0)
    assert np.array_equal(image, astronaut_any)
    with pytest.raises(painter.PainterError, match="shape"):
        paint(image[..., 0], IMP, seed=0)
    with pytest.raises(painter.PainterError, match=r"\[0, 1\]"):
        paint(image * 2, IMP, seed=0)
    with pytest.raises(painter.PainterError, match="seed"):
        paint(image, IMP, seed=-1)
    with pytest.raises(painter.PainterError, match="Style"):
        paint(image, {"opacity": 1}, seed=0)
    with pytest.raises(ValueError):
        paint(image, IMP, seed=0, ordering="sideways")


def test_given_field_steers_every_layer(astronaut_any):
    from painter.fields import EdgeField

    h, w = astronaut_any.shape[:2]
    tensor = np.zeros((h, w, 2), np.float32)
    tensor[..., 0] = -1.0          # θ = π: major eigenvector vertical
    field = EdgeField(tensor=tensor, strong=np.zeros((h, w), bool))
    result = paint(astronaut_any, IMP.replace(min_length=3), seed=0, field=field,
                   lighting=False)
    s = result.strokes
    seg = np.diff(s.points, axis=0)
    same = np.repeat(np.arange(len(s)), s.lengths)[1:] == np.repeat(np.arange(len(s)),
                                                                     s.lengths)[:-1]
    seg = seg[same]
    assert len(seg) > 100
    assert np.all(np.abs(seg[:, 0]) < 1e-3)     # every step is vertical
    with pytest.raises(painter.PainterError, match="field"):
        paint(astronaut_any, IMP, seed=0,
              field=EdgeField(tensor=tensor[:10], strong=np.zeros((10, w), bool)))
