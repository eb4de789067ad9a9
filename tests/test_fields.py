import numpy as np
import pytest
from painter_synth import (
    ODD_FULL_SHAPES,
    ODD_SHAPES,
    concentric_circles,
    direct_laplace,
    odd_halvings,
    shape_id,
)

from painter.fields import diffuse, edge_field, edge_tensor, sobel_gradients


def _tangent_cos(directions, center, min_radius=8):
    h, w = directions.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    rx, ry = xx - center[0], yy - center[1]
    r = np.hypot(rx, ry)
    tx, ty = -ry / np.maximum(r, 1e-6), rx / np.maximum(r, 1e-6)
    cos = np.abs(directions[..., 0] * tx + directions[..., 1] * ty)
    return cos[(r > min_radius) & (r < min(h, w) / 2 - 4)]


@pytest.mark.parametrize("size", [128, (101, 151), (173, 111)], ids=str)
def test_field_is_tangent_to_concentric_circles(size):
    img, center = concentric_circles(size)
    cos = _tangent_cos(edge_field(img).directions(), center)
    assert cos.mean() > 0.9


@pytest.mark.parametrize("shape", [(160, 160), (141, 187), (187, 141)], ids=shape_id)
def test_propagation_fills_weak_areas_along_strong_edges(shape):
    # Rings only in an annulus; the flat inside and outside get their
    # direction by propagation and stay (roughly) tangent.
    img, center = concentric_circles(shape, period=3.0)
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]]
    r = np.hypot(xx - center[0], yy - center[1])
    flat = (r < 30) | (r > 60)
    img = np.where(flat[..., None], 0.5, img).astype(np.float32)
    field = edge_field(img, sigma=1.0)
    assert not field.strong[flat & (np.abs(r - 45) > 20)].any()
    cos = _tangent_cos(field.directions(), center)
    assert cos.mean() > 0.85
    raw = edge_field(img, sigma=1.0, propagate=False)
    assert (raw.strength()[(r < 20)] == 0).all()
    assert (field.strength()[(r < 20) & (r > 8)] > 0).all()


def test_edge_tensor_major_eigenvector_is_perpendicular_to_gradient():
    rng = np.random.default_rng(0)
    gx, gy = rng.normal(size=(2, 20, 20)).astype(np.float32)
    t = edge_tensor(gx, gy)
    a, b = t[..., 0], t[..., 1]
    # Full tensor [[a, b], [b, -a]]; its major eigenvector v satisfies T v = µ v.
    mu = np.hypot(a, b)
    theta = 0.5 * np.arctan2(b, a)
    v = np.stack([np.cos(theta), np.sin(theta)], -1)
    assert np.allclose(np.abs(v[..., 0] * gx + v[..., 1] * gy), 0, atol=1e-4)
    assert np.allclose(mu, np.hypot(gx, gy), rtol=1e-5)


def test_flat_image_has_zero_field():
    img = np.full((32, 32, 3), 0.3, np.float32)
    field = edge_field(img)
    assert not field.strong.any()
    assert (field.directions() == 0).all()


def test_sobel_units():
    ramp = np.tile(np.arange(16, dtype=np.float32) * 0.01, (16, 1))
    gx, gy = sobel_gradients(ramp)
    assert np.allclose(gx[2:-2, 2:-2], 0.01, atol=1e-6)
    assert np.allclose(gy[2:-2, 2:-2], 0.0, atol=1e-6)


@pytest.mark.parametrize("shape", [(40, 48), (37, 53), (53, 37)], ids=shape_id)
def test_diffuse_matches_direct_sparse_solve_and_keeps_sources(shape):
    h, w = shape
    values = np.zeros((h, w), np.float32)
    fixed = np.zeros((h, w), bool)
    values[5:9, 5:9], fixed[5:9, 5:9] = 1.0, True
    values[30:34, 36:44], fixed[30:34, 36:44] = -0.5, True
    values[20, 10:30], fixed[20, 10:30] = 0.25, True
    u = diffuse(values, fixed, full_sweeps=3000)
    exact = direct_laplace(values, fixed)
    assert np.array_equal(u[fixed], values[fixed])
    assert u.min() >= -0.5 - 1e-6 and u.max() <= 1.0 + 1e-6
    assert np.abs(u - exact).max() < 0.02
    # Default (fast) settings are close too.
    assert np.abs(diffuse(values, fixed) - exact).mean() < 0.05


def test_diffuse_validates_and_does_not_mutate():
    values = np.ones((8, 8, 2), np.float32)
    fixed = np.zeros((8, 8), bool)
    fixed[0, 0] = True
    before = values.copy()
    diffuse(values, fixed)
    assert np.array_equal(values, before)
    with pytest.raises(ValueError, match="fixed"):
        diffuse(values, np.zeros((4, 4), bool))
    assert (diffuse(values, np.zeros((8, 8), bool)) == 0).all()


@pytest.mark.parametrize("size", [192, (151, 201), (201, 151)], ids=str)
def test_reduced_scale_field_stays_tangent(size):
    img, center = concentric_circles(size, period=8.0)
    cos = _tangent_cos(edge_field(img, sigma=2.0, scale=0.5).directions(), center, 12)
    assert cos.mean() > 0.9


def _sources(shape, channels, seed=0):
    """Blocks and a bar of fixed pixels, each channel its own random values."""
    h, w = shape
    rng = np.random.default_rng(seed)
    fixed = np.zeros(shape, bool)
    fixed[2:6, 3:9] = fixed[h - 9:h - 3, w - 10:w - 4] = True
    fixed[h // 2, 5:w - 5] = True
    values = rng.uniform(-1, 1, shape + (channels,)).astype(np.float32)
    return values, fixed


@pytest.mark.parametrize("shape", [(37, 53), (53, 37)] + list(ODD_SHAPES), ids=shape_id)
def test_diffuse_solves_many_channels_on_odd_sizes(shape):
    # Odd sides halve inexactly, where OpenCV resamples at most four channels
    # at once; style propagation diffuses one channel per differing parameter.
    assert odd_halvings(shape)
    values, fixed = _sources(shape, 7)
    before = values.copy()
    u = diffuse(values, fixed)
    np.testing.assert_array_equal(values, before)
    assert u.shape == values.shape and u.dtype == np.float32
    assert np.array_equal(u[fixed], values[fixed])
    # Every channel is diffused as if it were alone (up to float rounding).
    for c in range(values.shape[2]):
        alone = diffuse(values[..., c], fixed)
        np.testing.assert_allclose(u[..., c], alone, atol=1e-5)
        lo, hi = values[..., c][fixed].min(), values[..., c][fixed].max()
        assert lo - 1e-5 <= u[..., c].min() and u[..., c].max() <= hi + 1e-5


def test_diffuse_many_channels_matches_direct_sparse_solve_on_an_odd_size():
    values, fixed = _sources((37, 53), 6, seed=1)
    u = diffuse(values, fixed, full_sweeps=3000)
    for c in range(values.shape[2]):
        exact = direct_laplace(values[..., c], fixed)
        assert np.abs(u[..., c] - exact).max() < 0.02


@pytest.mark.parametrize("shape", ODD_FULL_SHAPES, ids=shape_id)
def test_diffuse_many_channels_at_the_photo_sizes_of_issue_9(shape):
    values, fixed = _sources(shape, 22)
    u = diffuse(values, fixed, iterations=5)
    assert u.shape == values.shape and np.isfinite(u).all()
    assert np.array_equal(u[fixed], values[fixed])
