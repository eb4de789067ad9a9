import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id
from skimage import data

from painter.errors import ImageError
from painter.imageio import resize_to_max, to_float
from painter.regions import (
    METHODS,
    RegionError,
    RegionMap,
    felzenszwalb,
    felzenszwalb_parameters,
    mean_shift,
    mean_shift_parameters,
    segment,
    slic,
    slic_parameters,
)

GRANULARITIES = (0.0, 0.25, 0.5, 0.75, 1.0)
#: (H, W) of the flat-halves image: even, then odd and non-square.
HALVES_SHAPES = pytest.mark.parametrize("shape", [(48, 64), (47, 65), (65, 47)], ids=shape_id)


@pytest.fixture(scope="module", params=["160", "odd"])
def photos(request, photo_at):
    """coffee and astronaut at most 160 px (160 x 107, 160 x 160), or at 151 x 100 and 111 x 173."""
    if request.param == "odd":
        wide, tall = ODD_SHAPES
        return {"coffee": photo_at(wide, "coffee"), "astronaut": photo_at(tall, "astronaut")}
    return {name: resize_to_max(to_float(getattr(data, name)()), 160)
            for name in ("coffee", "astronaut")}


def _halves(height=48, width=64):
    image = np.empty((height, width, 3), dtype=np.float32)
    image[:, : width // 2] = (0.85, 0.25, 0.2)
    image[:, width // 2:] = (0.2, 0.35, 0.8)
    return image


def _check_cover(region_map, shape):
    assert isinstance(region_map, RegionMap)
    labels = region_map.labels
    assert labels.shape == shape and labels.dtype == np.int32
    assert labels.min() == 0 and labels.max() == region_map.count - 1
    assert (np.bincount(labels.ravel()) > 0).all()
    assert [r.name for r in region_map.regions[:2]] == ["region 1", "region 2"][:region_map.count]
    # ids follow first appearance in raster order
    _, first = np.unique(labels.ravel(), return_index=True)
    assert (np.diff(first) > 0).all()


@pytest.mark.parametrize("method", METHODS)
def test_labels_cover_every_pixel_with_contiguous_ids(method, photos):
    image = photos["coffee"]
    for g in (0.0, 0.5, 1.0):
        _check_cover(segment(image, method=method, granularity=g), image.shape[:2])


@pytest.mark.parametrize("method", METHODS)
def test_region_count_is_monotone_in_granularity(method, photos):
    for name, image in photos.items():
        counts = [segment(image, method=method, granularity=g).count for g in GRANULARITIES]
        assert counts == sorted(counts), (name, counts)
        assert counts[-1] >= 10 * counts[0], (name, counts)


@HALVES_SHAPES
@pytest.mark.parametrize("method", METHODS)
def test_two_flat_halves_give_two_regions(method, shape):
    image = _halves(*shape)
    half = shape[1] // 2
    result = segment(image, method=method, granularity=0.5)
    assert result.count == 2
    assert (result.labels[:, :half] == 0).all() and (result.labels[:, half:] == 1).all()
    noisy = np.clip(image + np.random.default_rng(3).normal(0, 0.01, image.shape), 0, 1)
    assert segment(noisy.astype(np.float32), method=method, granularity=0.5).count == 2


@HALVES_SHAPES
def test_mean_shift_merges_salt_specks(shape):
    image = _halves(*shape)
    half = shape[1] // 2
    rng = np.random.default_rng(7)
    salt = rng.random(image.shape[:2]) < 0.02
    image[salt] = rng.random((int(salt.sum()), 3))
    for g in (0.5, 1.0):
        result = mean_shift(image, granularity=g)
        assert result.count == 2
        assert (result.labels[:, :half - 2] == 0).mean() > 0.99
        assert (result.labels[:, half + 2:] == 1).mean() > 0.99


@pytest.mark.parametrize("method", METHODS)
def test_deterministic_and_input_untouched(method, photos):
    image = photos["astronaut"]
    before = image.copy()
    first = segment(image, method=method, granularity=0.6)
    second = segment(image.copy(), method=method, granularity=0.6)
    assert first == second
    assert first.to_label_png() == second.to_label_png()
    np.testing.assert_array_equal(image, before)


@pytest.mark.parametrize("method", METHODS)
def test_downscaled_computation_is_scaled_back(method, photos):
    image = photos["coffee"]                      # 160 x 107 or 151 x 100
    result = segment(image, method=method, granularity=0.5, max_size=64)
    _check_cover(result, image.shape[:2])
    small = {"mean_shift": mean_shift, "slic": slic,
             "felzenszwalb": felzenszwalb}[method](resize_to_max(image, 64), granularity=0.5)
    assert result.count == small.count
    assert segment(image, method=method, granularity=0.5, max_size=512) == \
        {"mean_shift": mean_shift, "slic": slic,
         "felzenszwalb": felzenszwalb}[method](image, granularity=0.5)


def test_tiny_images():
    for shape in ((1, 1, 3), (2, 3, 3), (5, 40, 3)):
        image = np.random.default_rng(0).random(shape).astype(np.float32)
        for method in METHODS:
            _check_cover(segment(image, method=method, granularity=0.5), shape[:2])


def test_uint8_image_is_refused_like_everywhere_else():
    image = (_halves() * 255).astype(np.uint8)
    with pytest.raises(ImageError, match="uint8"):
        segment(image, granularity=0.5)
    assert segment(to_float(image), granularity=0.5).count == 2


def test_parameter_mappings_are_monotone():
    pixels = 384 * 384
    gs = np.linspace(0, 1, 21)
    ms = [mean_shift_parameters(g, pixels) for g in gs]
    for key in ("spatial_radius", "color_radius", "min_area"):
        values = [p[key] for p in ms]
        assert values == sorted(values, reverse=True), key
    sl = [slic_parameters(g, pixels) for g in gs]
    assert [p["n_segments"] for p in sl] == sorted(p["n_segments"] for p in sl)
    assert sl[0]["n_segments"] == 4 and sl[-1]["n_segments"] == 2000
    assert [p["fuse"] for p in sl] == sorted((p["fuse"] for p in sl), reverse=True)
    fz = [felzenszwalb_parameters(g, pixels) for g in gs]
    for key in ("scale", "min_size"):
        values = [p[key] for p in fz]
        assert values == sorted(values, reverse=True), key


def test_errors_name_the_bad_value():
    image = _halves(8, 8)
    with pytest.raises(RegionError, match="'watershed'"):
        segment(image, method="watershed")
    for bad in (-0.1, 1.5, float("nan"), "0.5", True, None):
        with pytest.raises(RegionError, match="granularity"):
            segment(image, granularity=bad)
        with pytest.raises(RegionError, match="granularity"):
            mean_shift(image, granularity=bad)
    with pytest.raises(RegionError, match="max_size"):
        segment(image, max_size=0)
    with pytest.raises(ImageError, match=r"\(H, W, 3\)"):
        segment(image[..., 0])
    with pytest.raises(ImageError, match="dtype"):
        segment(image.astype(np.int64))
    assert issubclass(RegionError, ValueError) and issubclass(ImageError, ValueError)
