"""Tests of the lighting post-process (painter.lighting)."""

import numpy as np
import pytest

from painter.render import apply_lighting, light_direction, render_strokes
from painter.strokes import Stroke, StrokeSet


def colour_image(h=40, w=60, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.1, 0.9, (h, w, 3)).astype(np.float32)


def bump(h=40, w=60, cx=30.0, cy=20.0, radius=10.0, amplitude=3.0):
    """A smooth dome that is exactly 0 outside ``radius``."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / radius ** 2
    return (amplitude * np.clip(1.0 - r2, 0.0, None) ** 2).astype(np.float32)


@pytest.mark.parametrize("level", [0.0, 2.5])
@pytest.mark.parametrize("azimuth", [0.0, 135.0, 300.0])
def test_flat_height_changes_nothing(level, azimuth):
    canvas = colour_image()
    out = apply_lighting(canvas, np.full(canvas.shape[:2], level, np.float32), azimuth=azimuth)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, canvas)
    assert out is not canvas


def test_bump_shades_only_where_the_height_varies():
    canvas = np.full((40, 60, 3), 0.5, np.float32)
    height = bump()
    out = apply_lighting(canvas, height, azimuth=45.0)
    gy, gx = np.gradient(height.astype(np.float64))
    changed = np.any(out != canvas, axis=2)
    # Far from the dome (beyond the reach of the central differences) the
    # surface is flat: untouched.
    yy, xx = np.mgrid[0:40, 0:60]
    far = np.hypot(xx - 30, yy - 20) > 11.5
    assert not changed[far].any()
    assert changed[np.hypot(gx, gy) > 0.05].all()
    assert out.min() >= 0 and out.max() <= 1


def test_light_direction_decides_the_bright_side():
    canvas = np.full((40, 60, 3), 0.5, np.float32)
    height = bump()
    # Facing +x / -x / up (row 0) / down, inside the dome.
    left, right = (slice(16, 25), slice(22, 28)), (slice(16, 25), slice(33, 39))
    top, bottom = (slice(12, 18), slice(26, 35)), (slice(23, 29), slice(26, 35))
    from_right = apply_lighting(canvas, height, azimuth=0.0)
    from_left = apply_lighting(canvas, height, azimuth=180.0)
    assert from_right[right].mean() > from_right[left].mean() + 0.05
    assert from_left[left].mean() > from_left[right].mean() + 0.05
    from_top = apply_lighting(canvas, height, azimuth=90.0)
    from_bottom = apply_lighting(canvas, height, azimuth=270.0)
    assert from_top[top].mean() > from_top[bottom].mean() + 0.05
    assert from_bottom[bottom].mean() > from_bottom[top].mean() + 0.05


def test_light_direction_vector():
    c = np.sqrt(0.5)
    np.testing.assert_allclose(light_direction(0.0), [c, 0.0, c], atol=1e-12)
    np.testing.assert_allclose(light_direction(90.0), [0.0, -c, c], atol=1e-12)
    np.testing.assert_allclose(light_direction(180.0, elevation=90.0), [0, 0, 1], atol=1e-12)


def test_lit_painting_from_strokes():
    strokes = StrokeSet.from_strokes(
        [Stroke(points=((10.0, 20.0), (50.0, 20.0)), radius=6, color=(0.6, 0.4, 0.2, 1.0),
                texture=3)], width=60, height=40)
    canvas = np.ones((40, 60, 3), np.float32)
    height = np.zeros((40, 60), np.float32)
    unlit, h = render_strokes(strokes, canvas=canvas, height=height, bristle=0.5,
                              brush_height=0.5, stroke_height=0.5)
    lit = apply_lighting(unlit, h, azimuth=135.0)
    assert not np.array_equal(lit, unlit)
    np.testing.assert_array_equal(lit[:8], unlit[:8])       # bare canvas stays white
    _, flat = render_strokes(strokes, canvas=canvas, height=height, bristle=0.5,
                             brush_height=0.0, stroke_height=0.0)
    np.testing.assert_array_equal(apply_lighting(unlit, flat, azimuth=135.0), unlit)


def test_inputs_untouched_and_errors():
    canvas = colour_image()
    height = bump()
    c0, h0 = canvas.copy(), height.copy()
    apply_lighting(canvas, height, azimuth=10.0)
    np.testing.assert_array_equal(canvas, c0)
    np.testing.assert_array_equal(height, h0)
    with pytest.raises(ValueError, match="height"):
        apply_lighting(canvas, height[:5], azimuth=0.0)
    with pytest.raises(ValueError, match="canvas"):
        apply_lighting(canvas[..., 0], height, azimuth=0.0)
    with pytest.raises(ValueError, match="azimuth"):
        apply_lighting(canvas, height, azimuth=float("nan"))


def test_per_pixel_azimuth_matches_scalar_lighting_per_half():
    from painter.render import apply_lighting

    rng = np.random.default_rng(3)
    canvas = rng.uniform(0.2, 0.8, (24, 32, 3)).astype(np.float32)
    height = rng.uniform(0, 2, (24, 32)).astype(np.float32)
    azimuth = np.full((24, 32), 45.0, np.float32)
    azimuth[:, 16:] = 225.0
    mixed = apply_lighting(canvas, height, azimuth=azimuth)
    left = apply_lighting(canvas, height, azimuth=45.0)
    right = apply_lighting(canvas, height, azimuth=225.0)
    assert np.allclose(mixed[:, :16], left[:, :16], atol=1e-5)
    assert np.allclose(mixed[:, 16:], right[:, 16:], atol=1e-5)
    with pytest.raises(ValueError, match="azimuth"):
        apply_lighting(canvas, height, azimuth=np.zeros((3, 3)))
