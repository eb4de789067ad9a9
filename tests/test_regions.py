import io

import numpy as np
import pytest
from PIL import Image

from painter.errors import ImageError, PainterError, UnsupportedImageFormat
from painter.regions import (
    MAX_REGIONS,
    Region,
    RegionError,
    RegionMap,
    region_palette,
    resize_labels,
)


def _png(array, mode=None):
    buffer = io.BytesIO()
    Image.fromarray(array, mode=mode).save(buffer, format="PNG")
    return buffer.getvalue()


def _halves(height=6, width=8):
    labels = np.zeros((height, width), dtype=np.int32)
    labels[:, width // 2:] = 1
    return RegionMap.from_labels(labels)


# -- Region --------------------------------------------------------------------

def test_region_round_trip_and_validation():
    region = Region(3, "sky", (0.1, 0.2, 0.3))
    assert Region.from_dict(region.to_dict()) == region
    assert region.to_dict() == {"id": 3, "name": "sky", "color": [0.1, 0.2, 0.3]}
    assert Region(0, "a", [1, 0, 0]).color == (1.0, 0.0, 0.0)
    with pytest.raises(RegionError, match="id"):
        Region(-1, "a", (0, 0, 0))
    with pytest.raises(RegionError, match="id"):
        Region(True, "a", (0, 0, 0))
    with pytest.raises(RegionError, match="name"):
        Region(0, "", (0, 0, 0))
    with pytest.raises(RegionError, match="color"):
        Region(0, "a", (0, 0, 2))
    with pytest.raises(RegionError, match="color"):
        Region(0, "a", (0, 0))
    with pytest.raises(RegionError, match="'style'"):
        Region.from_dict({"id": 0, "name": "a", "color": [0, 0, 0], "style": {}})
    with pytest.raises(RegionError, match="'color'"):
        Region.from_dict({"id": 0, "name": "a"})


def test_palette_is_distinct_and_deterministic():
    colors = region_palette(64)
    assert colors.shape == (64, 3)
    assert colors.min() >= 0 and colors.max() <= 1
    assert len(np.unique(colors, axis=0)) == 64
    np.testing.assert_array_equal(colors, region_palette(64))
    # neighbouring ids are far apart
    assert np.linalg.norm(colors[1:] - colors[:-1], axis=1).min() > 0.2


# -- RegionMap validation --------------------------------------------------------

def test_region_map_validation_names_the_problem():
    labels = np.array([[0, 1], [1, 2]], dtype=np.int32)
    good = RegionMap.from_labels(labels).regions
    RegionMap(labels, good)
    with pytest.raises(RegionError, match="int32"):
        RegionMap(labels.astype(np.int64), good)
    with pytest.raises(RegionError, match=r"shape \(H, W\)"):
        RegionMap(labels[None], good)
    with pytest.raises(RegionError, match=r"shape \(H, W\)"):
        RegionMap(np.zeros((0, 3), np.int32), good)
    with pytest.raises(RegionError, match="numpy array"):
        RegionMap(labels.tolist(), good)
    with pytest.raises(RegionError, match="label 2 is outside"):
        RegionMap(labels, good[:2])
    with pytest.raises(RegionError, match="label -1"):
        RegionMap(np.array([[0, -1]], np.int32), good[:2])
    with pytest.raises(RegionError, match="region 1 has no pixels"):
        RegionMap(np.array([[0, 2]], np.int32), good)
    with pytest.raises(RegionError, match="id order"):
        RegionMap(labels, (good[1], good[0], good[2]))
    with pytest.raises(RegionError, match="Region"):
        RegionMap(labels, (good[0], "x", good[2]))
    with pytest.raises(RegionError, match="at least one region"):
        RegionMap(labels, ())
    assert issubclass(RegionError, ValueError) and issubclass(RegionError, PainterError)


def test_region_map_is_immutable_and_copies_its_input():
    labels = np.array([[0, 1], [1, 1]], dtype=np.int32)
    rm = RegionMap.from_labels(labels)
    labels[0, 0] = 1
    assert rm.labels[0, 0] == 0
    with pytest.raises(ValueError):
        rm.labels[0, 0] = 1
    with pytest.raises(AttributeError):
        rm.regions = ()


def test_basic_accessors():
    rm = _halves()
    assert rm.shape == (6, 8) and rm.count == 2
    areas = rm.areas()
    assert areas.dtype == np.int64 and areas.tolist() == [24, 24]
    mask = rm.mask(1)
    assert mask.dtype == bool and mask[:, 4:].all() and not mask[:, :4].any()
    with pytest.raises(RegionError, match="unknown region id 2"):
        rm.mask(2)
    assert rm.to_dict() == {"width": 8, "height": 6,
                            "regions": [r.to_dict() for r in rm.regions]}
    assert [r.name for r in rm.regions] == ["region 1", "region 2"]
    assert rm == RegionMap.from_labels(rm.labels)
    assert rm != rm.merge([0, 1])


def test_boundaries_and_colored():
    rm = _halves()
    edges = rm.boundaries()
    assert edges.dtype == bool and edges.shape == (6, 8)
    assert edges[:, 3:5].all()
    assert not edges[:, :3].any() and not edges[:, 5:].any()
    vis = rm.colored()
    assert vis.shape == (6, 8, 3) and vis.dtype == np.float32
    np.testing.assert_allclose(vis[0, 0], rm.regions[0].color, atol=1e-6)
    np.testing.assert_allclose(vis[0, 7], rm.regions[1].color, atol=1e-6)
    single = RegionMap.from_labels(np.zeros((3, 3), int))
    assert not single.boundaries().any()


# -- from_labels ---------------------------------------------------------------

def test_from_labels_relabels_in_value_order():
    rm = RegionMap.from_labels(np.array([[70, -3], [70, 1000]]))
    assert rm.labels.dtype == np.int32
    assert rm.labels.tolist() == [[1, 0], [1, 2]]
    contiguous = np.array([[2, 0], [1, 1]])
    np.testing.assert_array_equal(RegionMap.from_labels(contiguous).labels, contiguous)
    named = RegionMap.from_labels(np.array([[5, 9]]), names={9: "tree"})
    assert [r.name for r in named.regions] == ["region 1", "tree"]
    listed = RegionMap.from_labels(np.array([[5, 9]]), names=["a", "b"])
    assert [r.name for r in listed.regions] == ["a", "b"]
    with pytest.raises(RegionError, match="names has 1 entries"):
        RegionMap.from_labels(np.array([[5, 9]]), names=["a"])
    with pytest.raises(RegionError, match="integers"):
        RegionMap.from_labels(np.array([[0.5, 1.0]]))
    with pytest.raises(RegionError, match=r"shape \(H, W\)"):
        RegionMap.from_labels(np.zeros(4, int))


# -- label PNG -------------------------------------------------------------------

def test_label_png_round_trip_16_bit():
    rng = np.random.default_rng(0)
    values = rng.permutation(np.repeat(np.arange(300), 2))[:600].reshape(20, 30)
    rm = RegionMap.from_labels(values)
    assert rm.count == 300
    png = rm.to_label_png()
    assert png == rm.to_label_png()
    with Image.open(io.BytesIO(png)) as im:
        assert im.format == "PNG" and im.mode.startswith("I;16") and im.size == (30, 20)
        np.testing.assert_array_equal(np.asarray(im), rm.labels)
    back = RegionMap.from_label_png(png, shape=(20, 30))
    np.testing.assert_array_equal(back.labels, rm.labels)
    assert back == rm


def test_label_png_8_bit_grayscale_keeps_value_order():
    gray = np.full((4, 5), 200, dtype=np.uint8)
    gray[0, 0] = 50
    gray[2:, :2] = 10
    rm = RegionMap.from_label_png(_png(gray))
    assert rm.count == 3
    assert rm.labels[2, 0] == 0 and rm.labels[0, 0] == 1 and rm.labels[0, 4] == 2


def test_label_png_colour_coded_uses_first_appearance():
    rgb = np.zeros((4, 6, 3), dtype=np.uint8)
    rgb[:] = (0, 0, 255)
    rgb[:, :2] = (255, 0, 0)
    rgb[3, 5] = (0, 255, 0)
    rgb[0, 0] = (9, 9, 9)
    rm = RegionMap.from_label_png(_png(rgb), shape=(4, 6))
    assert rm.count == 4
    assert rm.labels[0, 0] == 0          # (9, 9, 9), first in raster order
    assert rm.labels[0, 1] == 1          # red
    assert rm.labels[0, 2] == 2          # blue
    assert rm.labels[3, 5] == 3          # green, last
    assert (rm.labels == 2).sum() == 4 * 4 - 1


def test_label_png_wrong_size_names_both_sizes():
    png = _halves(6, 8).to_label_png()
    with pytest.raises(RegionError, match=r"8x6.*10x7"):
        RegionMap.from_label_png(png, shape=(7, 10))
    with pytest.raises(RegionError, match=r"8x6.*6x8"):
        RegionMap.from_label_png(png, shape=(8, 6))


def test_label_png_goes_through_the_guarded_decoder():
    buffer = io.BytesIO()
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(buffer, format="JPEG")
    with pytest.raises(UnsupportedImageFormat, match="PNG"):
        RegionMap.from_label_png(buffer.getvalue())
    with pytest.raises(UnsupportedImageFormat):
        RegionMap.from_label_png(b"<svg xmlns='http://www.w3.org/2000/svg'/>")
    with pytest.raises(ImageError):
        RegionMap.from_label_png(b"")
    with pytest.raises(ImageError):
        RegionMap.from_label_png(_png(np.zeros((40, 40), np.uint8)), max_pixels=100)
    truncated = _halves(60, 80).to_label_png()[:-30]
    with pytest.raises(ImageError):
        RegionMap.from_label_png(truncated)
    with pytest.raises(RegionError, match="bytes"):
        RegionMap.from_label_png("labels.png")


# -- from_shapes ---------------------------------------------------------------

def test_polygon_and_lasso_with_later_shapes_on_top():
    yy, xx = np.mgrid[0:40, 0:50]
    angle = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    lasso = np.stack([30 + 8 * np.cos(angle), 20 + 8 * np.sin(angle)], axis=1)
    rm = RegionMap.from_shapes([
        {"type": "polygon", "points": [[5, 5], [35, 5], [35, 30], [5, 30]], "name": "house"},
        {"type": "lasso", "points": lasso.tolist()},
    ], shape=(40, 50))
    assert [r.name for r in rm.regions] == ["background", "house", "region 2"]
    lab = rm.labels
    square = (xx >= 5) & (xx <= 35) & (yy >= 5) & (yy <= 30)
    radius = np.hypot(xx - 30, yy - 20)
    assert (lab[~square & (radius > 9)] == 0).all()
    assert (lab[radius <= 7.5] == 2).all()            # the lasso is on top of the polygon
    assert (lab[square & (radius > 9)] == 1).all()
    assert abs(rm.areas()[2] - np.pi * 64) < 0.2 * np.pi * 64


def test_brush_and_eraser():
    shapes = [
        {"type": "brush", "points": [[10, 10], [30, 10]], "radius": 3, "name": "stroke"},
        {"type": "brush", "points": [[20, 25]], "radius": 4, "region": 1},
        {"type": "eraser", "points": [[20, 5], [20, 15]], "radius": 1.5},
    ]
    rm = RegionMap.from_shapes(shapes, shape=(32, 40))
    assert rm.count == 2 and [r.name for r in rm.regions] == ["background", "stroke"]
    yy, xx = np.mgrid[0:32, 0:40]
    dist_line = np.where(xx < 10, np.hypot(xx - 10, yy - 10),
                         np.where(xx > 30, np.hypot(xx - 30, yy - 10), np.abs(yy - 10)))
    dab = np.hypot(xx - 20, yy - 25) <= 4
    erased = (np.abs(xx - 20) <= 1.5) & (yy >= 4) & (yy <= 16)
    expected = ((dist_line <= 3) | dab) & ~erased
    np.testing.assert_array_equal(rm.labels == 1, expected)


def test_brush_with_sub_pixel_points_and_new_regions():
    rm = RegionMap.from_shapes([
        {"type": "brush", "points": [[3.4, 4.6], [12.2, 4.6]], "radius": 1.2},
        {"type": "polygon", "points": [[0, 0], [2, 0], [2, 2]], "region": "new"},
    ], shape=(10, 16))
    assert rm.count == 3
    assert (rm.labels[4:6, 4:12] == 1).all()
    assert rm.labels[0, 2] == 2


def test_shapes_covered_or_erased_are_dropped():
    rm = RegionMap.from_shapes([
        {"type": "polygon", "points": [[2, 2], [4, 2], [4, 4]], "name": "hidden"},
        {"type": "polygon", "points": [[0, 0], [9, 0], [9, 9], [0, 9]], "name": "all"},
        {"type": "brush", "points": [[5, 5]], "radius": 1, "name": "gone"},
        {"type": "eraser", "points": [[5, 5]], "radius": 1},
    ], shape=(10, 10))
    assert [r.name for r in rm.regions] == ["background", "all"]
    assert (rm.labels == 0).sum() == 5 and rm.labels[5, 5] == 0
    covered = RegionMap.from_shapes([
        {"type": "polygon", "points": [[2, 2], [4, 2], [4, 4]], "name": "hidden"},
        {"type": "polygon", "points": [[0, 0], [9, 0], [9, 9], [0, 9]], "name": "all"},
    ], shape=(10, 10))
    assert covered.count == 1 and covered.regions[0].name == "all"
    assert (covered.labels == 0).all()
    empty = RegionMap.from_shapes([], shape=(3, 4))
    assert empty.count == 1 and empty.regions[0].name == "background"


def test_shape_errors_name_the_shape_and_point():
    square = {"type": "polygon", "points": [[0, 0], [5, 0], [5, 5]]}
    with pytest.raises(RegionError, match=r"shape 1: point 2 \(12, 3\) lies outside the 10x8"):
        RegionMap.from_shapes([square, {"type": "lasso", "points": [[0, 0], [1, 1], [12, 3]]}],
                              shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: point 0"):
        RegionMap.from_shapes([{"type": "brush", "points": [[-1, 0]], "radius": 2}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: a polygon needs at least 3 points, got 2"):
        RegionMap.from_shapes([{"type": "polygon", "points": [[0, 0], [5, 5]]}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: a lasso needs at least 3 points"):
        RegionMap.from_shapes([{"type": "lasso", "points": []}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: unknown type 'circle'"):
        RegionMap.from_shapes([{"type": "circle", "points": [[1, 1]]}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: radius"):
        RegionMap.from_shapes([{"type": "brush", "points": [[1, 1]], "radius": 0}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: radius"):
        RegionMap.from_shapes([{"type": "eraser", "points": [[1, 1]]}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 1: unknown region id 5"):
        RegionMap.from_shapes([square, {"type": "brush", "points": [[1, 1]], "radius": 1,
                                        "region": 5}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: unknown key 'radius'"):
        RegionMap.from_shapes([dict(square, radius=3)], shape=(8, 10))
    with pytest.raises(RegionError, match=r"shape 0: points must be a list of \[x, y\] pairs"):
        RegionMap.from_shapes([{"type": "polygon", "points": [1, 2, 3]}], shape=(8, 10))
    with pytest.raises(RegionError, match="shape 0: must be an object"):
        RegionMap.from_shapes(["polygon"], shape=(8, 10))
    with pytest.raises(RegionError, match="shape"):
        RegionMap.from_shapes([square], shape=(0, 10))
    # the image covers -0.5 .. W - 0.5
    RegionMap.from_shapes([{"type": "polygon", "points": [[-0.5, -0.5], [9.5, -0.5],
                                                          [9.5, 7.5]]}], shape=(8, 10))


# -- merge and resize --------------------------------------------------------------

def test_merge_renumbers_and_keeps_pixels():
    labels = np.arange(16).reshape(4, 4) // 4          # rows are regions 0..3
    rm = RegionMap.from_labels(labels, names=["a", "b", "c", "d"])
    merged = rm.merge([3, 1, 3])
    assert merged.count == 3
    assert [r.name for r in merged.regions] == ["a", "b", "c"]
    assert [r.id for r in merged.regions] == [0, 1, 2]
    assert merged.regions[2].color == rm.regions[2].color
    assert merged.labels.tolist() == [[0] * 4, [1] * 4, [2] * 4, [1] * 4]
    assert merged.areas().sum() == 16 and merged.areas().tolist() == [4, 8, 4]
    assert rm.merge([2]) == rm
    assert rm.merge(range(4)).count == 1
    with pytest.raises(RegionError, match="unknown region id 4"):
        rm.merge([1, 4])
    with pytest.raises(RegionError, match="at least one"):
        rm.merge([])
    with pytest.raises(RegionError, match="integer"):
        rm.merge([1.5])


def test_resized_nearest_neighbour():
    labels = np.zeros((4, 4), np.int32)
    labels[:, 2:] = 1
    labels[0, 0] = 2
    rm = RegionMap.from_labels(labels, names=["a", "b", "c"])
    up = rm.resized((8, 12))
    assert up.shape == (8, 12) and up.count == 3
    assert (up.labels[:2, :3] == 2).all() and (up.labels[:, 6:] == 1).all()
    down = rm.resized((2, 2))
    assert down.count == 2 and [r.name for r in down.regions] == ["a", "b"]
    assert down.labels.tolist() == [[0, 1], [0, 1]]
    assert MAX_REGIONS == 65536


@pytest.mark.parametrize("shape", [(43, 64), (64, 43), (300, 451), (7, 5)])
def test_resized_says_which_ids_survive(shape):
    """Issue 10: resized() renumbers the regions that survive; return_ids says how,
    so callers need not rename regions to find out."""
    rng = np.random.default_rng(4)
    labels = np.repeat(np.repeat(rng.integers(0, 5, (5, 7)), 20, 0), 21, 1)[:97, :131]
    labels[3, 4] = 5                       # one pixel: gone at any reduction
    labels[90, 120] = 6
    rm = RegionMap.from_labels(labels, names=[f"r{i}" for i in range(7)])
    before = rm.labels.copy()
    small, new_ids = rm.resized(shape, return_ids=True)
    assert np.array_equal(rm.labels, before)
    assert new_ids.shape == (rm.count,)
    nearest = resize_labels(rm.labels, shape)
    for old in range(rm.count):
        if new_ids[old] < 0:
            assert not (nearest == old).any()
        else:
            assert np.array_equal(small.labels == new_ids[old], nearest == old)
            assert small.regions[new_ids[old]].name == rm.regions[old].name
    kept = new_ids[new_ids >= 0]
    assert kept.tolist() == list(range(small.count))         # renumbered in order
    if max(shape) < 20:
        assert new_ids[5] == -1
    same, ids = rm.resized(rm.shape, return_ids=True)
    assert same == rm and ids.tolist() == list(range(rm.count))
    assert rm.resized(shape) == small


def test_resize_labels_keeps_ids_and_maps_pixel_centres():
    labels = np.array([[0, 0, 3], [7, 7, 3]], np.int32)
    up = resize_labels(labels, (4, 6))
    assert up.dtype == labels.dtype and up.shape == (4, 6)
    assert up.tolist() == [[0, 0, 0, 0, 3, 3], [0, 0, 0, 0, 3, 3],
                           [7, 7, 7, 7, 3, 3], [7, 7, 7, 7, 3, 3]]
    assert set(np.unique(resize_labels(labels, (1, 1)))) <= {0, 3, 7}
    same = resize_labels(labels, labels.shape)
    assert np.array_equal(same, labels) and same is not labels
    for bad in (np.zeros((2, 2), np.float32), np.zeros(4, np.int32), np.zeros((0, 3), np.int32)):
        with pytest.raises(RegionError, match="labels"):
            resize_labels(bad, (2, 2))
    with pytest.raises(RegionError, match="shape"):
        resize_labels(labels, (0, 2))


def test_shapes_drawn_over_a_base_map_cut_new_regions_out_of_it():
    labels = np.zeros((61, 83), np.int32)
    labels[:, 30:] = 1
    labels[40:, :] = 2
    base = RegionMap.from_labels(labels, names=["sky", "sea", "sand"])
    kept = base.labels.copy()
    square = [[10, 10], [40, 10], [40, 30], [10, 30]]
    edited = RegionMap.from_shapes([{"type": "polygon", "points": square, "name": "boat"}],
                                   shape=(61, 83), base=base)
    assert [r.name for r in edited.regions] == ["sky", "sea", "sand", "boat"]
    assert [r.color for r in edited.regions[:3]] == [r.color for r in base.regions]
    assert edited.labels[20, 20] == 3 and edited.labels[5, 5] == 0
    assert edited.labels[5, 60] == 1 and edited.labels[50, 50] == 2
    assert np.array_equal(base.labels, kept)
    # Brushing into a base region grows it; erasing gives pixels back to the base.
    grown = RegionMap.from_shapes([{"type": "polygon", "points": square},
                                   {"type": "brush", "points": [[70, 50]], "radius": 3,
                                    "region": 0},
                                   {"type": "eraser", "points": [[20, 20]], "radius": 3}],
                                  shape=(61, 83), base=base)
    assert grown.labels[50, 70] == 0 and grown.labels[20, 20] == 0 and grown.labels[12, 38] == 3
    # A region the shapes cover entirely is dropped, and the ids renumbered.
    whole = [[-0.5, 39.5], [82.5, 39.5], [82.5, 60.5], [-0.5, 60.5]]
    covered = RegionMap.from_shapes([{"type": "polygon", "points": whole, "name": "beach"}],
                                    shape=(61, 83), base=base)
    assert [r.name for r in covered.regions] == ["sky", "sea", "beach"]
    with pytest.raises(RegionError, match="base has shape"):
        RegionMap.from_shapes([], shape=(60, 83), base=base)
