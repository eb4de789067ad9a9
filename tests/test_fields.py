import numpy as np
import pytest
from painter_synth import concentric_circles, direct_laplace

from painter.fields import diffuse, edge_field, edge_tensor, sobel_gradients


def _tangent_cos(directions, center, min_radius=8):
    h, w = directions.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    rx, ry = xx - center[0], yy - center[1]
    r = np.hypot(rx, ry)
    tx, ty = -ry / np.maximum(r, 1e-6), rx / np.maximum(r, 1e-6)
    cos = np.abs(directions[..., 0] * tx + directions[..., 1] * ty)
    return cos[(r > min_radius) & (r < min(h, w) / 2 - 4)]


def test_field_is_tangent_to_concentric_circles():
    img, center = concentric_circles()
    cos = _tangent_cos(edge_field(img).directions(), center)
    assert cos.mean() > 0.9


def test_propagation_fills_weak_areas_along_strong_edges():
    # Rings only in an annulus; the flat inside and outside get their
    # direction by propagation and stay (roughly) tangent.
    img, center = concentric_circles(160, period=3.0)
    yy, xx = np.mgrid[0:160, 0:160]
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


def test_diffuse_matches_direct_sparse_solve_and_keeps_sources():
    h, w = 40, 48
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


def test_reduced_scale_field_stays_tangent():
    img, center = concentric_circles(192, period=8.0)
    cos = _tangent_cos(edge_field(img, sigma=2.0, scale=0.5).directions(), center, 12)
    assert cos.mean() > 0.9
