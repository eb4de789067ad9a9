"""The trainable salience measure (painter.salience, seed 000 §2.2.1, eqs 5-13)."""

import json

import cv2
import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id

from painter.errors import ImageError, PainterError
from painter.salience import (
    JND,
    SalienceError,
    SalienceModel,
    class_image,
    colour_gradient,
    load_model,
    measure_salience,
    rarity,
    train_model,
    visibility,
)
from painter.salience._sampling import patches_at, ring_offsets, signal_matrix
from painter.salience.train_default import rule_mask


def _grey(values):
    return np.repeat(np.asarray(values, np.float32)[..., None], 3, axis=2)


# ------------------------------------------------------------ sampling
def test_signal_matrix_samples_rings_bilinearly():
    rng = np.random.default_rng(0)
    img = rng.random((20, 23, 3)).astype(np.float32)
    row, col = 9, 11
    x = signal_matrix() @ patches_at(img, np.array([row]), np.array([col]))[0]
    off = ring_offsets()
    # sample (ring 2 = radius 2, angle 3 = 3π/16) of channel 1 by hand
    dx, dy = off[2, 3]
    x0, y0 = int(np.floor(col + dx)), int(np.floor(row + dy))
    fx, fy = col + dx - x0, row + dy - y0
    want = ((1 - fy) * ((1 - fx) * img[y0, x0, 1] + fx * img[y0, x0 + 1, 1])
            + fy * ((1 - fx) * img[y0 + 1, x0, 1] + fx * img[y0 + 1, x0 + 1, 1]))
    assert x.shape == (480,)
    assert x[(2 * 32 + 3) * 3 + 1] == pytest.approx(want, abs=1e-5)
    assert off.shape == (5, 32, 2)
    assert np.allclose(np.hypot(off[..., 0], off[..., 1])[:, 0], [1, 1.5, 2, 2.5, 3])


# ------------------------------------------------------------ rarity
def test_rarity_is_high_on_a_lone_feature_in_a_repetitive_texture():
    h, w = 72, 91
    yy, xx = np.mgrid[0:h, 0:w]
    texture = 0.5 + 0.25 * np.sin(xx * 2 * np.pi / 6.0)          # vertical stripes
    img = _grey(texture)
    cv2.circle(img, (60, 30), 3, (0.95, 0.1, 0.1), thickness=-1)  # one red dot
    rare, dist = rarity(img, rng=np.random.default_rng(0))
    assert rare.shape == (h, w) and rare.dtype == np.float32
    assert 0.0 <= rare.min() and rare.max() <= 1.0
    far = np.hypot(xx - 60, yy - 30) > 8
    # eq. 8: the share of the total distance held by pixels no rarer; the
    # dot holds the rarest pixels, the stripes share the bulk of the mass
    assert rare[~far].max() == 1.0
    assert rare[30, 60] > rare[far].max()
    assert np.median(rare[far]) < 0.5
    assert dist[30, 60] > 5 * np.median(dist[far])


def test_rarity_of_a_flat_image_is_zero():
    rare, _ = rarity(np.full((17, 12, 3), 0.3, np.float32), rng=np.random.default_rng(0))
    assert not rare.any()


# ------------------------------------------------------------ visibility
def _step(contrast, shape=(40, 53)):
    img = np.full(shape, 0.5, np.float32)
    img[:, shape[1] // 2:] += contrast
    return _grey(img)


def test_visibility_is_low_under_one_jnd_and_high_well_above_it():
    faint = visibility(_step(0.5 * JND), jnd=JND, jnd_spread=0.01)
    strong = visibility(_step(10 * JND), jnd=JND, jnd_spread=0.01)
    flat = visibility(_step(0.0), jnd=JND, jnd_spread=0.01)
    assert faint.max() < 0.02
    assert not flat.any()
    assert strong.max() > 0.95
    # far from the edge nothing is visible, near it every ring sees it
    assert strong[:, :15].max() == 0.0
    # a larger JND hides the same edge
    assert visibility(_step(10 * JND), jnd=20 * JND, jnd_spread=0.01).max() < 0.02


# ------------------------------------------------------------ classifier
def _squares(shape, squares, *, angle=0.0):
    """Grey canvas with filled squares (cx, cy, half, value), rotated by angle."""
    img = np.full(shape, 0.35, np.float32)
    corners = []
    for cx, cy, half, value in squares:
        t = np.deg2rad(angle)
        base = np.array([[-half, -half], [half, -half], [half, half], [-half, half]], float)
        rot = base @ np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
        pts = rot + [cx, cy]
        cv2.fillPoly(img, [np.round(pts * 16).astype(np.int32)], float(value),
                     lineType=cv2.LINE_AA, shift=4)
        corners.append(pts)
    return _grey(img), corners


def _train_shapes_model():
    img, corners = _squares((96, 120), [(30, 30, 14, 0.9), (85, 60, 18, 0.1),
                                        (40, 72, 10, 0.75)])
    gray = img[..., 0]
    edge = cv2.Canny((gray * 255).astype(np.uint8), 20, 60) > 0
    edge = cv2.dilate(edge.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    near_corner = np.zeros(gray.shape, np.uint8)
    for pts in corners:
        for x, y in pts:
            cv2.circle(near_corner, (int(round(x)), int(round(y))), 2, 1, -1)
    mask = np.zeros(gray.shape, np.int32)
    flat = cv2.dilate(edge.astype(np.uint8), np.ones((9, 9), np.uint8)) == 0
    mask[flat] = 1
    mask[edge] = 2
    mask[near_corner > 0] = 3
    return train_model([img], [mask], classes=("edge", "corner"), name="shapes", seed=1)


@pytest.fixture(scope="module")
def shapes_model():
    return _train_shapes_model()


def test_trained_classifier_labels_new_edges_and_corners(shapes_model):
    # a new image: rotated squares of other sizes and contrasts, odd size
    img, corners = _squares((101, 87), [(44, 50, 22, 0.8)], angle=30.0)
    res = measure_salience(img, model=shapes_model)
    assert res.class_names == ("edge", "corner")
    pts = corners[0]
    for k in range(4):
        x, y = np.round(pts[k]).astype(int)
        window = res.classes[y - 1:y + 2, x - 1:x + 2]
        assert (window == 1).any(), f"corner {k} at {(x, y)} not labelled corner"
        mx, my = np.round((pts[k] + pts[(k + 1) % 4]) / 2).astype(int)
        window = res.classes[my - 1:my + 2, mx - 1:mx + 2]
        assert (window == 0).sum() >= 6, f"edge midpoint {(mx, my)} not labelled edge"
    assert res.classes[50, 44] == -1          # the flat inside
    assert res.classes[3, 3] == -1            # the flat background
    assert res.probabilities.shape == (101, 87, 2)


def test_model_round_trips_bytes_and_json(shapes_model, astronaut_small):
    for again in (SalienceModel.from_bytes(shapes_model.to_bytes()),
                  SalienceModel.from_json(shapes_model.to_json())):
        assert again.classes == shapes_model.classes and again.name == "shapes"
        feats = shapes_model.features(astronaut_small)
        assert np.allclose(again.probabilities(feats), shapes_model.probabilities(feats),
                           atol=1e-6)
    assert shapes_model.to_bytes() == shapes_model.to_bytes()
    json.loads(shapes_model.to_json())


def test_model_file_loads_by_path(shapes_model, tmp_path):
    path = tmp_path / "shapes.npz"
    shapes_model.save(path)
    assert load_model(str(path)).classes == ("edge", "corner")
    (tmp_path / "m.json").write_text(shapes_model.to_json())
    assert load_model(str(tmp_path / "m.json")).name == "shapes"
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(SalienceError, match="bad.npz"):
        load_model(str(tmp_path / "bad.npz"))


def test_default_model_is_built_in():
    model = load_model("default")
    assert model.classes == ("edge", "ridge", "corner")
    assert load_model(model) is model


def test_unknown_model_name_is_a_clear_error():
    with pytest.raises(SalienceError, match="'no-such-model'") as err:
        load_model("no-such-model")
    assert isinstance(err.value, ValueError) and isinstance(err.value, PainterError)
    with pytest.raises(SalienceError, match="no-such-model"):
        measure_salience(np.zeros((8, 8, 3), np.float32), model="no-such-model")


def test_training_refuses_bad_masks():
    img = np.random.default_rng(0).random((20, 30, 3)).astype(np.float32)
    good = np.ones((20, 30), np.int32)
    good[5, 5], good[6, 6] = 2, 3
    with pytest.raises(SalienceError, match=r"mask 0 has shape \(20, 29\)"):
        train_model([img], [good[:, :29]], classes=("edge", "corner"))
    bad = good.copy()
    bad[0, 0] = 7
    with pytest.raises(SalienceError, match="value 7"):
        train_model([img], [bad], classes=("edge", "corner"))
    with pytest.raises(SalienceError, match="'corner'"):
        train_model([img], [np.where(good == 3, 0, good)], classes=("edge", "corner"))
    with pytest.raises(SalienceError, match="one mask per image"):
        train_model([img, img], [good], classes=("edge", "corner"))
    with pytest.raises(SalienceError, match="clusters"):
        train_model([img], [good], classes=("edge", "corner"), clusters=0)


def test_default_training_rule_labels_every_class(astronaut_small):
    mask = rule_mask(astronaut_small)
    assert mask.shape == astronaut_small.shape[:2]
    assert set(np.unique(mask)) <= {0, 1, 2, 3, 4}
    for value in (1, 2, 3, 4):
        assert (mask == value).any()


# ------------------------------------------------------------ the map
@pytest.mark.parametrize("shape", ODD_SHAPES, ids=shape_id)
def test_salience_map_on_odd_photos(photo_at, shape):
    img = photo_at(shape, "astronaut")
    before = img.copy()
    res = measure_salience(img)
    assert np.array_equal(img, before)
    assert res.salience.shape == shape and res.salience.dtype == np.float32
    assert 0.0 <= res.salience.min() and res.salience.max() <= 1.0
    assert res.probabilities.shape == shape + (3,)
    assert res.classes.shape == shape and np.issubdtype(res.classes.dtype, np.integer)
    assert set(np.unique(res.classes)) <= {-1, 0, 1, 2}
    assert np.allclose(res.salience, res.rarity * res.visibility * res.p_class, atol=1e-6)
    # salient pixels are few and lie on structure: more gradient there than elsewhere
    top = res.salience > np.percentile(res.salience, 90)
    grad = colour_gradient(img)
    assert grad[top].mean() > 2 * grad[~top].mean()
    again = measure_salience(img)
    assert again.salience.tobytes() == res.salience.tobytes()
    pic = class_image(res)
    assert pic.shape == shape + (3,) and pic.min() >= 0 and pic.max() <= 1


def test_salience_bad_parameters():
    img = np.zeros((9, 9, 3), np.float32)
    with pytest.raises(SalienceError, match="jnd must be a positive number, got 0"):
        measure_salience(img, jnd=0)
    with pytest.raises(SalienceError, match="jnd_spread"):
        measure_salience(img, jnd_spread=-1.0)
    with pytest.raises(ImageError):
        measure_salience(np.zeros((9, 9), np.float32))


def test_default_model_tells_lines_from_edges_and_flat():
    line = np.full((70, 97), 0.8, np.float32)
    cv2.line(line, (10, 20), (85, 55), 0.2, thickness=1, lineType=cv2.LINE_AA)
    res = measure_salience(_grey(line))
    xs = np.arange(20, 76)
    ys = np.round(20 + (xs - 10) * 35 / 75).astype(int)
    assert (res.classes[ys, xs] == res.class_names.index("ridge")).mean() > 0.8
    assert (res.classes[:8] == -1).all()                   # flat: not salient
    step = np.full((70, 97), 0.8, np.float32)
    step[:, 48:] = 0.3
    res = measure_salience(_grey(cv2.GaussianBlur(step, (0, 0), 1.5)))
    assert (res.classes[10:60, 47:49] == res.class_names.index("edge")).mean() > 0.8
    assert (res.classes[:, :35] == -1).all() and (res.classes[:, 62:] == -1).all()
    shade = _grey(np.tile(np.linspace(0.2, 0.6, 97, dtype=np.float32), (70, 1)))
    assert (measure_salience(shade).classes == -1).mean() > 0.95  # weak shading


def test_classification_in_bands_equals_one_pass(monkeypatch, photo_at):
    import painter.salience._measure as measure

    img = photo_at((173, 111), "coffee")
    whole = measure_salience(img)
    monkeypatch.setattr(measure, "BAND_PIXELS", 111 * 20)      # bands of 20 rows
    banded = measure_salience(img)
    assert np.array_equal(whole.probabilities, banded.probabilities)
    assert np.array_equal(whole.salience, banded.salience)
