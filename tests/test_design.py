import json
import math

import numpy as np
import pytest
from painter_synth import ODD_FULL_SHAPES, shape_id

from painter.fields import (
    EdgeField,
    edge_field,
    field_preview,
    line_integral_convolution,
)
from painter.fields.design import (
    KINDS,
    DesignElement,
    DesignError,
    degenerate_points,
    design_field,
    design_preview,
    element_tensor,
    elements_from_json,
    elements_to_json,
    points_to_source,
    preview_base,
    scale_elements,
)
from painter.regions import RegionMap

R = 20.0          # element radius used throughout


def _grid(shape, x0, y0):
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]].astype(np.float64)
    dx, dy = xx - x0, yy - y0
    return dx, dy, np.hypot(dx, dy)


def _abs_cos(directions, vx, vy):
    n = np.hypot(vx, vy)
    n = np.where(n > 0, n, 1.0)
    return np.abs(directions[..., 0] * vx / n + directions[..., 1] * vy / n)


def _loop_index(tensor, x0, y0, radius, samples=720):
    """Tensor index around a circle: half the winding of θ (positive sense in x, y)."""
    t = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    cols = np.rint(x0 + radius * np.cos(t)).astype(int)
    rows = np.rint(y0 + radius * np.sin(t)).astype(int)
    theta = np.arctan2(tensor[rows, cols, 1], tensor[rows, cols, 0])
    d = np.diff(np.concatenate([theta, theta[:1]]))
    d = np.pi - np.mod(np.pi - d, 2 * np.pi)
    return d.sum() / (2 * np.pi) / 2


def _x(image, x):
    """Column ``x`` of the 96 x 96 layout the tests were drawn on, on ``image``'s width."""
    return x * image.shape[1] / 96


def _y(image, y):
    """Row ``y`` of the 96 x 96 layout, on ``image``'s height."""
    return y * image.shape[0] / 96


def _laplacian(a):
    return a[1:-1, :-2] + a[1:-1, 2:] + a[:-2, 1:-1] + a[2:, 1:-1] - 4 * a[1:-1, 1:-1]


# -- element patterns ----------------------------------------------------------


def test_center_is_tangent_to_circles(astronaut_any):
    e = DesignElement.from_radius("center", 47.3, 50.6, R)
    field = design_field(astronaut_any, elements=[e])
    dx, dy, r = _grid(field.shape, e.x, e.y)
    cos = _abs_cos(field.directions(), -dy, dx)
    assert cos[(r > 1.5) & (r < R)].mean() > 0.95
    # The pure pattern is exactly tangent (wherever its weight exp(-r²/R²)
    # is not lost to float32).
    pure = EdgeField(element_tensor(e, field.shape), np.zeros(field.shape, bool))
    assert _abs_cos(pure.directions(), -dy, dx)[(r > 0.5) & (r < 4 * R)].min() > 0.999


def test_node_is_radial(astronaut_any):
    e = DesignElement.from_radius("node", 40, 55, R, rotation=63.0)
    field = design_field(astronaut_any, elements=[e])
    dx, dy, r = _grid(field.shape, e.x, e.y)
    cos = _abs_cos(field.directions(), dx, dy)
    assert cos[(r > 1.5) & (r < R)].mean() > 0.95


@pytest.mark.parametrize("rotation", [0.0, 35.0, -70.0, 115.0, 90.0])
    # rotation is in degrees, like EdgeField.angle.
def test_regular_is_constant_along_its_rotation(astronaut_any, rotation):
    e = DesignElement.from_radius("regular", 48, 48, R, rotation=rotation)
    field = design_field(astronaut_any, elements=[e])
    _, _, r = _grid(field.shape, e.x, e.y)
    a = math.radians(rotation)
    cos = _abs_cos(field.directions(), math.cos(a), math.sin(a))
    assert cos[r < R].mean() > 0.95
    pure = EdgeField(element_tensor(e, field.shape), np.zeros(field.shape, bool))
    angle = pure.angle()[r < 3 * R]
    assert -90 < angle.min() and angle.max() <= 90
    assert np.allclose((angle - rotation + 90) % 180 - 90, 0, atol=1e-3)


@pytest.mark.parametrize("kind, index", [("wedge", 0.5), ("trisector", -0.5), ("node", 1.0),
                                         ("center", 1.0), ("saddle", -1.0)])
def test_singular_elements_have_their_index(astronaut_any, kind, index):
    e = DesignElement.from_radius(kind, 45.4, 50.2, R, rotation=23.0)
    field = design_field(astronaut_any, elements=[e])
    for radius in (3, 6, 10):
        assert _loop_index(field.tensor, e.x, e.y, radius) == pytest.approx(index)
    pure = element_tensor(e, field.shape)
    assert _loop_index(pure, e.x, e.y, 15) == pytest.approx(index)


def test_regular_has_no_singularity(astronaut_any):
    e = DesignElement.from_radius("regular", 45, 50, R, rotation=23.0)
    pure = element_tensor(e, astronaut_any.shape[:2])
    assert _loop_index(pure, e.x, e.y, 10) == 0
    assert degenerate_points(pure) == []


def test_saddle_and_trisector_have_their_sectors():
    # Count the separatrices: rays around p0 along which the eigenvector is
    # radial (θ = 2φ).  A saddle has 4 (four hyperbolic sectors), a trisector
    # 3, a wedge 1 (its single parabolic sector is bounded by one ray).
    shape = (81, 81)
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    cols = np.rint(40 + 15 * np.cos(t)).astype(int)
    rows = np.rint(40 + 15 * np.sin(t)).astype(int)
    phi = np.arctan2(rows - 40, cols - 40)
    for rotation in (0.0, 29.0):
        for kind, rays in (("saddle", 4), ("trisector", 3), ("wedge", 1)):
            e = DesignElement.from_radius(kind, 40, 40, R, rotation=rotation)
            tensor = element_tensor(e, shape)[rows, cols]
            delta = np.arctan2(tensor[:, 1], tensor[:, 0]) - 2 * phi
            s, c = np.sin(delta), np.cos(delta)
            positive = s >= 0
            crossings = (positive != np.roll(positive, -1)) & (c > 0) & (np.roll(c, -1) > 0)
            assert np.count_nonzero(crossings) == rays, (kind, rotation)


@pytest.mark.parametrize("kind", KINDS)
def test_rotation_rotates_the_pattern(kind):
    # A quarter turn (90°) maps pixel offsets q to R q exactly and adds π to θ.
    shape = (61, 61)
    e0 = DesignElement.from_radius(kind, 30, 30, R)
    e1 = DesignElement.from_radius(kind, 30, 30, R, rotation=90.0)
    t0 = element_tensor(e0, shape).astype(np.float64)
    t1 = element_tensor(e1, shape).astype(np.float64)
    qy, qx = np.mgrid[-20:21, -20:21]
    # p = p0 + R(π/2) q = p0 + (-qy, qx)
    rotated = t1[30 + qx, 30 - qy]
    assert np.allclose(rotated, -t0[30 + qy, 30 + qx], atol=1e-5)


def test_wedge_rotation_turns_its_radial_ray():
    shape = (81, 81)
    for rotation in (0.0, 40.0, 143.0):
        e = DesignElement.from_radius("wedge", 40, 40, R, rotation=rotation)
        dirs = EdgeField(element_tensor(e, shape), np.zeros(shape, bool)).directions()
        t = np.linspace(-np.pi, np.pi, 720, endpoint=False)
        cols = np.rint(40 + 18 * np.cos(t)).astype(int)
        rows = np.rint(40 + 18 * np.sin(t)).astype(int)
        d = dirs[rows, cols]
        radial = np.abs(d[:, 0] * np.cos(t) + d[:, 1] * np.sin(t))
        best = t[np.argmax(radial)]
        diff = (best - math.radians(rotation) + np.pi) % (2 * np.pi) - np.pi
        assert abs(diff) < 0.08


_ZHANG = {   # (a, b) of Zhang et al.'s basis tensors [[a, b], [b, -a]] at (x, y)
    "wedge": lambda x, y: (x, y),
    "trisector": lambda x, y: (x, -y),
    "node": lambda x, y: (x * x - y * y, 2 * x * y),
    "center": lambda x, y: (y * y - x * x, -2 * x * y),
    "saddle": lambda x, y: (x * x - y * y, -2 * x * y),
    "regular": lambda x, y: (np.ones_like(x), np.zeros_like(x)),
}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("rotation", [0.0, 26.0, -132.0])
def test_patterns_are_zhangs_tensors_rotated_and_normalised(kind, rotation):
    shape = (41, 47)
    e = DesignElement.from_radius(kind, 20.4, 19.7, 12.0, rotation=rotation, strength=1.7)
    got = element_tensor(e, shape).astype(np.float64)
    dx, dy, r = _grid(shape, e.x, e.y)
    c, s = math.cos(math.radians(rotation)), math.sin(math.radians(rotation))
    rot = np.array([[c, -s], [s, c]])
    # T'(p) = R T(R^T (p - p0)) R^T, normalised, times strength exp(-d r²).
    u, v = c * dx + s * dy, -s * dx + c * dy
    a, b = _ZHANG[kind](u, v)
    tensors = np.stack([np.stack([a, b], -1), np.stack([b, -a], -1)], -2)
    turned = rot @ tensors @ rot.T
    a2, b2 = turned[..., 0, 0], turned[..., 0, 1]
    norm = np.hypot(a2, b2)
    weight = 1.7 * np.exp(-e.decay * r * r)
    expected = np.stack([a2, b2], -1) / norm[..., None] * weight[..., None]
    assert np.allclose(got, expected, atol=2e-6)


def test_element_weight_and_radius():
    e = DesignElement.from_radius("regular", 10, 10, 8.0, strength=2.0)
    assert e.decay == pytest.approx(1 / 64)
    assert e.radius == pytest.approx(8.0)
    t = element_tensor(e, (21, 40))
    mag = np.hypot(t[..., 0], t[..., 1])
    assert mag[10, 10] == pytest.approx(2.0)
    assert mag[10, 18] == pytest.approx(2.0 * math.exp(-1), rel=1e-5)
    assert t.dtype == np.float32 and t.shape == (21, 40, 2)


# -- composition ---------------------------------------------------------------


def _halves(shape):
    labels = np.zeros(shape, np.int32)
    labels[:, shape[1] // 2:] = 1
    return RegionMap.from_labels(labels)


def test_elements_act_within_their_region_only(astronaut_any):
    regions = _halves(astronaut_any.shape[:2])
    right = regions.labels == 1
    eb = DesignElement.from_radius("center", _x(astronaut_any, 70), 40, R)      # region 1
    ea = DesignElement.from_radius("center", _x(astronaut_any, 44), 50, 2 * R)  # region 0,
    assert ea.x + ea.radius > astronaut_any.shape[1] // 2                       # reaches over
    assert ea.validate(astronaut_any.shape, regions) == 0
    with_a = design_field(astronaut_any, elements=[ea, eb], regions=regions)
    without = design_field(astronaut_any, elements=[eb], regions=regions)
    assert np.array_equal(with_a.tensor[right], without.tensor[right])
    assert not np.allclose(with_a.tensor[~right], without.tensor[~right])
    # An element assigned explicitly to region 1 while sitting in region 0
    # changes region 1 only.
    ec = DesignElement.from_radius("regular", ea.x, 50, 2 * R, rotation=57.0, region=1)
    moved = design_field(astronaut_any, elements=[ea, ec], regions=regions,
                         keep_image_field=True)
    base = design_field(astronaut_any, elements=[ea], regions=regions, keep_image_field=True)
    assert np.array_equal(moved.tensor[~right], base.tensor[~right])
    assert not np.allclose(moved.tensor[right], base.tensor[right])


def test_keep_image_field_leaves_other_regions_as_without_elements(astronaut_any):
    regions = _halves(astronaut_any.shape[:2])
    right = regions.labels == 1
    plain = design_field(astronaut_any, regions=regions)
    e = DesignElement.from_radius("saddle", 30, 50, R)
    edited = design_field(astronaut_any, elements=[e], regions=regions, keep_image_field=True)
    assert np.array_equal(plain.tensor[right], edited.tensor[right])
    # No elements at all: every region keeps the (scaled) image field.
    field = edge_field(astronaut_any)
    mag = np.hypot(field.tensor[..., 0], field.tensor[..., 1])
    scale = 0.5 / np.percentile(mag[mag > 0], 95)
    assert np.allclose(plain.tensor, field.tensor * scale, atol=1e-6)
    assert plain.strong.all()


def test_element_free_regions_receive_a_smooth_field(astronaut_any):
    regions = _halves(astronaut_any.shape[:2])
    right = regions.labels == 1
    e = DesignElement.from_radius("regular", 30, 48, 3 * R, rotation=52.0)
    field = design_field(astronaut_any, elements=[e], regions=regions)
    assert not field.strong[right].any() and field.strong[~right].all()
    image = design_field(astronaut_any, regions=regions)
    # Close to harmonic inside the element-free region: tiny discrete Laplacian.
    inner = right[1:-1, 1:-1] & right[1:-1, :-2]
    for c in range(2):
        lap = np.abs(_laplacian(field.tensor[..., c].astype(np.float64)))[inner]
        lap_image = np.abs(_laplacian(image.tensor[..., c].astype(np.float64)))[inner]
        scale = np.abs(field.tensor[..., c][right]).mean()
        assert lap.mean() < 0.02 * max(scale, 1e-3)
        assert lap.mean() < 0.1 * lap_image.mean()
    # Across the shared border the direction continues.
    dirs = field.directions()
    col = astronaut_any.shape[1] // 2
    cos = np.abs((dirs[:, col - 1] * dirs[:, col]).sum(axis=1))
    assert cos.mean() > 0.97
    inside = np.abs(dirs[:, col + 2] @ np.array([math.cos(0.9), math.sin(0.9)]))
    assert inside.mean() > 0.9


def test_zero_field_region_choice(astronaut_any):
    shape = astronaut_any.shape[:2]
    regions = _halves(shape)
    right = regions.labels == 1
    e = DesignElement.from_radius("center", _x(astronaut_any, 70), _y(astronaut_any, 48), R)
    zero = design_field(astronaut_any, elements=[e], regions=regions, zero_field_regions=[1],
                        keep_image_field=True)
    pure = element_tensor(e, shape)
    fixed = zero.strong & right
    assert fixed.sum() > 0.5 * right.sum()
    assert np.allclose(zero.tensor[fixed], pure[fixed], atol=1e-7)
    # The whole right half follows the center (far pixels are filled from it).
    dx, dy, r = _grid(shape, e.x, e.y)
    cos = _abs_cos(zero.directions(), -dy, dx)
    assert cos[right & (r > 1.5)].mean() > 0.9
    # Every pixel but the singular one keeps a usable magnitude for the tracer.
    assert (np.hypot(zero.tensor[..., 0], zero.tensor[..., 1])[right & (r > 0.5)] > 1e-9).all()
    image = design_field(astronaut_any, elements=[e], regions=regions, keep_image_field=True)
    assert not np.allclose(image.tensor[right], zero.tensor[right])
    assert np.array_equal(image.tensor[~right], zero.tensor[~right])
    # A zero-field region without elements is filled from its neighbours.
    filled = design_field(astronaut_any, regions=regions, zero_field_regions=[1])
    assert not filled.strong[right].any()
    assert (np.hypot(filled.tensor[..., 0], filled.tensor[..., 1])[right] > 0).all()
    # Everything zero and no element: the zero field.
    nothing = design_field(astronaut_any, zero_field_regions=[0])
    assert not nothing.tensor.any()


def test_without_regions_elements_add_to_the_image_field(astronaut_any):
    e = DesignElement.from_radius("node", 40, 40, R)
    base = edge_field(astronaut_any, sigma=1.0)
    plain = design_field(astronaut_any, base=base, image_weight=None)
    assert np.array_equal(plain.tensor, base.tensor)
    field = design_field(astronaut_any, elements=[e], base=base, image_weight=None)
    assert np.allclose(field.tensor, base.tensor + element_tensor(e, base.shape), atol=1e-6)
    same = design_field(astronaut_any, elements=[e], sigma=1.0, image_weight=None)
    assert np.array_equal(same.tensor, field.tensor)


def test_design_field_is_deterministic_and_does_not_mutate(astronaut_any):
    img = astronaut_any.copy()
    regions = _halves(img.shape[:2])
    els = [DesignElement.from_radius("wedge", 20, 30, R), {"kind": "saddle", "x": 70, "y": 60}]
    a = design_field(img, elements=els, regions=regions)
    b = design_field(img, elements=els, regions=regions)
    assert np.array_equal(a.tensor, b.tensor) and a.tensor.dtype == np.float32
    assert np.array_equal(img, astronaut_any)


# -- degenerate points ---------------------------------------------------------


def test_degenerate_points_find_placed_wedge_and_trisector(astronaut_any):
    wedge = DesignElement.from_radius("wedge", 25.3, 30.8, R)
    tri = DesignElement.from_radius("trisector", 68, 66, R, rotation=29.0)
    field = design_field(astronaut_any, elements=[wedge, tri])
    points = degenerate_points(field)
    for e, kind, index in ((wedge, "wedge", 0.5), (tri, "trisector", -0.5)):
        near = [p for p in points if math.hypot(p["x"] - e.x, p["y"] - e.y) <= 2.0]
        assert len(near) == 1, (kind, near)
        assert near[0]["kind"] == kind and near[0]["index"] == index
    json.dumps(points)


@pytest.mark.parametrize("kind, index", [("node", 1.0), ("center", 1.0), ("saddle", -1.0)])
def test_degenerate_points_classify_other(kind, index):
    shape = (64, 64)
    e = DesignElement.from_radius(kind, 31.5, 30.25, R)
    points = degenerate_points(element_tensor(e, shape))
    assert len(points) == 1
    p = points[0]
    assert p["kind"] == "other" and p["index"] == index
    assert math.hypot(p["x"] - e.x, p["y"] - e.y) < 1.5


def test_degenerate_points_merge_and_edge_cases():
    shape = (64, 64)
    pure = element_tensor(DesignElement.from_radius("wedge", 30, 30, R), shape)
    # Singularity exactly on a pixel (value 0 there) is found from its ring.
    points = degenerate_points(pure)
    assert [(p["x"], p["y"], p["kind"]) for p in points] == [(30.0, 30.0, "wedge")]
    assert degenerate_points(np.zeros(shape + (2,), np.float32)) == []
    # A close wedge-trisector pair cancels when merged, not when kept apart.
    pair = (element_tensor(DesignElement("regular", 30, 30, rotation=17.0, decay=1e-6,
                                         strength=0.5), shape)
            + element_tensor(DesignElement.from_radius("wedge", 30.5, 30.5, 4), shape)
            + element_tensor(DesignElement.from_radius("trisector", 33.5, 30.5, 4), shape))
    assert sorted(p["kind"] for p in degenerate_points(pair, min_separation=0)) == \
        ["trisector", "wedge"]
    assert degenerate_points(pair, min_separation=5) == []
    with pytest.raises(ValueError, match="min_separation"):
        degenerate_points(pure, min_separation=-1)


# -- validation and JSON ---------------------------------------------------------


@pytest.mark.parametrize("kwargs, field", [
    ({"kind": "spiral"}, "kind"),
    ({"x": float("nan")}, "x"),
    ({"y": "3"}, "y"),
    ({"rotation": float("inf")}, "rotation"),
    ({"decay": 0.0}, "decay"),
    ({"strength": -1.0}, "strength"),
    ({"region": -2}, "region"),
    ({"region": 1.5}, "region"),
    ({"x": True}, "x"),
])
def test_element_validation_names_the_field(kwargs, field):
    args = {"kind": "wedge", "x": 10.0, "y": 10.0, **kwargs}
    with pytest.raises(DesignError, match=field) as info:
        DesignElement(**args)
    assert info.value.field == field
    assert isinstance(info.value, ValueError)


def test_position_and_region_validation(astronaut_any):
    shape = astronaut_any.shape[:2]
    regions = _halves(shape)
    height, width = shape
    for x, y, field in ((-0.6, 5, "x"), (width - 0.4, 5, "x"), (5, height, "y"),
                        (5, -1, "y")):
        with pytest.raises(DesignError) as info:
            DesignElement("node", x, y).validate(shape)
        assert info.value.field == field
    DesignElement("node", -0.5, height - 0.5).validate(shape)
    DesignElement("node", width - 0.5, -0.5).validate(shape)
    with pytest.raises(DesignError) as info:
        DesignElement("node", 5, 5, region=2).validate(shape, regions)
    assert info.value.field == "region"
    assert DesignElement("node", width - 16, 5).validate(shape, regions) == 1
    with pytest.raises(DesignError) as info:
        design_field(astronaut_any, elements=[DesignElement("node", 5, 5, region=3)],
                     regions=regions)
    assert info.value.field == "elements[0].region"
    with pytest.raises(DesignError) as info:
        design_field(astronaut_any, elements=[{"kind": "node", "x": 500, "y": 5}])
    assert info.value.field == "elements[0].x"
    with pytest.raises(DesignError) as info:
        design_field(astronaut_any, regions=regions, zero_field_regions=[5])
    assert info.value.field == "zero_field_regions"
    with pytest.raises(DesignError) as info:
        design_field(astronaut_any, regions=np.zeros((10, 10), np.int32))
    assert info.value.field == "regions"
    with pytest.raises(DesignError) as info:
        design_field(astronaut_any, base=edge_field(astronaut_any), sigma=3.0)
    assert info.value.field == "sigma"


def test_json_round_trip_and_errors():
    els = (DesignElement.from_radius("center", 12.25, 7.5, 13.0, rotation=17.5, strength=1.5),
           DesignElement("regular", 3, 4, rotation=-57.0, region=1))
    data = json.loads(json.dumps(elements_to_json(els)))
    assert elements_from_json(data) == els
    assert data[0]["kind"] == "center" and data[1]["region"] == 1
    e = DesignElement.from_dict({"kind": "node", "x": 1, "y": 2, "radius": 10})
    assert e.decay == pytest.approx(0.01)
    assert DesignElement.from_dict({"kind": "node", "x": 1, "y": 2}).radius == pytest.approx(40)
    cases = [
        ([{"kind": "node", "x": 1}], "elements[0].y"),
        ([{"kind": "node", "x": 1, "y": 2, "color": 3}], "elements[0].color"),
        ([{"kind": "node", "x": 1, "y": 2}, {"kind": "blob", "x": 1, "y": 2}], "elements[1].kind"),
        ([{"kind": "node", "x": 1, "y": 2, "radius": -3}], "elements[0].radius"),
        ([{"kind": "node", "x": 1, "y": 2, "radius": 3, "decay": 0.1}], "elements[0].radius"),
        ([{"kind": "node", "x": 1, "y": 2, "strength": None}], "elements[0].strength"),
        ([3], "elements[0]"),
        ({"kind": "node"}, "elements"),
    ]
    for data, field in cases:
        with pytest.raises(DesignError) as info:
            elements_from_json(data)
        assert info.value.field == field, data
        assert field in str(info.value)
    with pytest.raises(DesignError) as info:
        elements_from_json([{"kind": "node", "x": 1, "y": 200}], shape=(100, 100))
    assert info.value.field == "elements[0].y"


def test_scaled_element_at_one_factor():
    e = DesignElement.from_radius("wedge", 9.5, 19.5, 10.0, rotation=30.0, strength=2.0,
                                  region=1)
    (s,) = scale_elements([e], (40, 20), (20, 10))
    assert (s.x, s.y, s.radius) == pytest.approx((4.5, 9.5, 5.0))
    assert (s.kind, s.rotation, s.strength, s.region) == ("wedge", 30.0, 2.0, 1)
    assert e.x == 9.5                                         # the input is kept
    with pytest.raises(ValueError, match="source_shape"):
        scale_elements([e], (40, 0), (20, 10))
    with pytest.raises(DesignError, match=r"elements\[0\]\.kind"):
        scale_elements([{"kind": "spiral", "x": 1, "y": 1}], (40, 20), (20, 10))


@pytest.mark.parametrize("shape", ODD_FULL_SHAPES, ids=shape_id)
def test_points_to_source_inverts_scale_elements(shape):
    small = (shape[0] // 3, shape[1] // 3 + 1)
    elements = [DesignElement("node", x, y) for x, y in
                ((0.0, 0.0), (shape[1] - 0.5, shape[0] - 0.5), (17.25, 40.5))]
    scaled = scale_elements(elements, shape, small)
    points = [{"x": e.x, "y": e.y, "kind": "other", "index": 1.0} for e in scaled]
    back = points_to_source(points, shape, small)
    for p, e in zip(back, elements):
        assert (p["x"], p["y"]) == pytest.approx((e.x, e.y), abs=1e-3)
    assert all(p["kind"] == "other" for p in back)
    assert points[0]["x"] == scaled[0].x                      # the input is kept


# -- LIC and preview -----------------------------------------------------------


def _autocorr(img, lag, axis):
    a = img - img.mean()
    b = np.roll(a, lag, axis=axis)
    sl = slice(lag, -lag)
    a, b = (a[sl, sl], b[sl, sl])
    return float((a * b).mean() / (a * a).mean())


@pytest.mark.parametrize("rotation, along", [(0.0, 1), (90.0, 0)])
def test_lic_is_smoother_along_the_field(rotation, along):
    shape = (96, 128)
    e = DesignElement("regular", 60, 40, rotation=rotation, decay=1e-9)
    lic = line_integral_convolution(element_tensor(e, shape), length=15, seed=3)
    assert lic.shape == shape and lic.dtype == np.float32
    assert lic.min() >= 0.0 and lic.max() <= 1.0
    across = 1 - along
    for lag in (2, 4):
        assert _autocorr(lic, lag, along) > 0.5
        assert _autocorr(lic, lag, along) > 3 * abs(_autocorr(lic, lag, across))


def test_lic_follows_a_center(astronaut_any):
    e = DesignElement.from_radius("center", 48, 48, 30)
    field = design_field(astronaut_any, elements=[e], zero_field_regions=[0])
    lic = line_integral_convolution(field, length=11, seed=1).astype(np.float64)
    dirs = field.directions()
    # Differences along the field are smaller than across it.
    h, w = lic.shape
    yy, xx = np.mgrid[4:h - 4, 4:w - 4]
    d = dirs[4:h - 4, 4:w - 4]
    def sample(ox, oy):
        return lic[np.rint(yy + oy).astype(int), np.rint(xx + ox).astype(int)]
    along = np.abs(sample(2 * d[..., 0], 2 * d[..., 1]) - lic[4:h - 4, 4:w - 4]).mean()
    across = np.abs(sample(-2 * d[..., 1], 2 * d[..., 0]) - lic[4:h - 4, 4:w - 4]).mean()
    assert along < 0.6 * across


def test_lic_determinism_noise_and_errors():
    t = element_tensor(DesignElement("node", 20, 20, decay=1e-3), (40, 50))
    a = line_integral_convolution(t, seed=5)
    assert np.array_equal(a, line_integral_convolution(t, seed=5))
    assert not np.array_equal(a, line_integral_convolution(t, seed=6))
    noise = np.random.default_rng(5).random((40, 50), dtype=np.float32)
    assert np.array_equal(line_integral_convolution(t, noise=noise), a)
    zero = line_integral_convolution(np.zeros((10, 12, 2), np.float32))
    assert (zero == 0.5).all()
    with pytest.raises(ValueError, match="noise"):
        line_integral_convolution(t, noise=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="length"):
        line_integral_convolution(t, length=1)


def test_field_preview_shape_and_range():
    rng = np.random.default_rng(0)
    img = rng.random((300, 700, 3), dtype=np.float32)
    field = design_field(img, elements=[DesignElement("center", 350, 150, decay=1e-4)])
    out = field_preview(img, field, max_size=256)
    assert out.shape == (110, 256, 3) and out.dtype == np.float32
    assert out.min() >= 0 and out.max() <= 1
    small = field_preview(img[:50, :60], EdgeField(field.tensor[:50, :60],
                                                  field.strong[:50, :60]), max_size=256)
    assert small.shape == (50, 60, 3)
    with pytest.raises(ValueError, match="alpha"):
        field_preview(img, field, alpha=2)


def test_preview_base_gives_the_same_preview(astronaut_any):
    img = np.repeat(np.repeat(astronaut_any, 3, axis=0), 2, axis=1)   # 192 x 288 when square
    els = [DesignElement.from_radius("center", 100, 140, 60)]
    a, pa = design_preview(img, elements=els, max_size=144)
    base = preview_base(img, max_size=144)
    # The longest side shrinks to 144, the aspect ratio is kept.
    assert max(base.shape) == 144
    assert base.shape[1] / base.shape[0] == pytest.approx(img.shape[1] / img.shape[0], rel=0.02)
    assert a.shape[:2] == base.shape
    b, pb = design_preview(img, elements=els, max_size=144, base=base)
    assert np.array_equal(a, b) and pa == pb
    with pytest.raises(DesignError) as info:
        design_preview(img, elements=els, max_size=144, base=preview_base(img, max_size=100))
    assert info.value.field == "base"


@pytest.mark.parametrize("shape", ODD_FULL_SHAPES, ids=shape_id)
def test_design_preview_of_a_white_photo(shape):
    """The preview reduced the photo with cv2.resize, whose area average of an
    all-ones image is 1.0000002 in OpenCV 5, and the LIC preview's image check
    then refused it; it now reduces with resize_to_max, as paintings do."""
    white = np.ones(shape + (3,), np.float32)
    e = DesignElement.from_radius("center", shape[1] / 2, shape[0] / 2, shape[0] / 4)
    preview, _ = design_preview(white, elements=[e], max_size=100)
    assert max(preview.shape[:2]) == 100
    assert preview.min() >= 0 and preview.max() <= 1
    base = preview_base(white, max_size=100)
    again, _ = design_preview(white, elements=[e], max_size=100, base=base)
    assert np.array_equal(preview, again)


def test_painting_curves_around_a_center_on_a_flat_area():
    import painter

    rng = np.random.default_rng(0)
    img = np.clip(0.55 + 0.02 * rng.standard_normal((128, 128, 3)), 0, 1).astype(np.float32)
    e = DesignElement.from_radius("center", 64, 64, 40)
    field = design_field(img, elements=[e])
    result = painter.paint(img, painter.get_preset("impressionist").style, seed=1, field=field,
                           lighting=False)
    data = json.loads(result.strokes_json())
    cos = []
    for stroke in data["strokes"]:
        q = np.asarray(stroke["points"], np.float64)
        if len(q) < 3:
            continue
        d = np.diff(q, axis=0)
        mid = (q[1:] + q[:-1]) / 2 - [e.x, e.y]
        r = np.hypot(mid[:, 0], mid[:, 1])
        tangent = np.stack([-mid[:, 1], mid[:, 0]], 1) / np.maximum(r, 1e-9)[:, None]
        step = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
        keep = (r > 4) & (r < 40)
        cos.extend(np.abs((step * tangent).sum(1))[keep])
    assert len(cos) > 100
    assert np.mean(cos) > 0.9


@pytest.mark.parametrize("shape", [(600, 900)] + list(ODD_FULL_SHAPES), ids=shape_id)
def test_design_preview_maps_singularities_to_full_size(shape):
    rng = np.random.default_rng(1)
    img = np.clip(0.5 + 0.05 * rng.standard_normal(shape + (3,)), 0, 1).astype(np.float32)
    height, width = shape
    radius = 120 * max(shape) / 900
    wedge = DesignElement.from_radius("wedge", 301.0 * width / 900, 222.0 * height / 600, radius)
    tri = DesignElement.from_radius("trisector", 640.0 * width / 900, 380.0 * height / 600,
                                    radius)
    preview, points = design_preview(img, elements=[wedge, tri], max_size=300)
    assert preview.dtype == np.float32 and preview.shape[2] == 3
    assert max(preview.shape[:2]) == 300
    assert preview.shape[1] / preview.shape[0] == pytest.approx(width / height, rel=0.01)
    for e, kind in ((wedge, "wedge"), (tri, "trisector")):
        near = [p for p in points if math.hypot(p["x"] - e.x, p["y"] - e.y) <= 6.0]
        assert [p["kind"] for p in near] == [kind]


def test_json_rotation_is_in_degrees():
    shape = (21, 21)
    for rotation, flow in ((90, (0.0, 1.0)), (45, (math.sqrt(0.5), math.sqrt(0.5))),
                           (-30, (math.sqrt(0.75), -0.5))):
        (e,) = elements_from_json([{"kind": "regular", "x": 10, "y": 10,
                                    "rotation": rotation}], shape=shape)
        assert e.rotation == rotation and e.to_dict()["rotation"] == rotation
        dirs = EdgeField(element_tensor(e, shape), np.zeros(shape, bool)).directions()
        assert np.allclose(np.abs(dirs[10, 10] @ np.array(flow)), 1.0, atol=1e-5)
