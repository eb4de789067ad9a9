"""Seeds and random generators (painter.rng), and every engine entry point using them."""

import hashlib

import numpy as np
import pytest

import painter
from painter.cli import main
from painter.errors import PainterError, SeedError
from painter.fields import line_integral_convolution
from painter.order import order_strokes, order_within_layers
from painter.painters.segmentation import (
    SegmentationParams,
    paint_candidates,
    paint_segmented,
    prepare,
)
from painter.rng import check_random_state, check_seed
from painter.search import InteractiveGA, ParameterSpace, next_generation

BAD_SEEDS = [-1, 1.5, 2.0, "3", True, None, [1], np.random.RandomState(0)]
BAD_RNGS = [-1, 1.5, "3", True, [1], np.random.RandomState(0), np.random.SeedSequence(1)]


def tiny_photo(h=23, w=31):
    """A small photo-like image built from numpy alone (no resampling library)."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    img = np.stack([xx / (w - 1), yy / (h - 1), 0.5 + 0.5 * np.sin((xx + yy) / 4.0)], axis=2)
    img[(xx - 14) ** 2 + (yy - 10) ** 2 < 36] = (0.9, 0.2, 0.1)
    return img.astype(np.float32)


# ------------------------------------------------------------------ the helpers
def test_check_seed_accepts_non_negative_integers():
    assert check_seed(0) == 0 and check_seed(np.int64(7)) == 7 and check_seed(2 ** 70) == 2 ** 70
    assert type(check_seed(np.uint8(3))) is int


@pytest.mark.parametrize("bad", BAD_SEEDS, ids=repr)
def test_check_seed_names_the_bad_value(bad):
    with pytest.raises(SeedError, match="seed") as err:
        check_seed(bad)
    assert repr(bad) in str(err.value) and err.value.field == "seed"
    with pytest.raises(SeedError, match="--seed"):
        check_seed(bad, name="--seed")


def test_seed_error_is_caught_by_every_idiom():
    assert issubclass(SeedError, PainterError)
    assert issubclass(SeedError, ValueError) and issubclass(SeedError, TypeError)
    assert painter.SeedError is SeedError


def test_check_random_state():
    g = np.random.default_rng(5)
    assert check_random_state(g) is g
    a, b = check_random_state(11), check_random_state(np.int32(11))
    assert a.random(4).tolist() == b.random(4).tolist() == \
        np.random.default_rng(11).random(4).tolist()
    fresh = check_random_state(None)
    assert isinstance(fresh, np.random.Generator)
    assert fresh.random() != check_random_state(None).random()


@pytest.mark.parametrize("bad", BAD_RNGS, ids=repr)
def test_check_random_state_names_the_bad_value(bad):
    with pytest.raises(SeedError, match="rng") as err:
        check_random_state(bad)
    assert repr(bad) in str(err.value) and err.value.field == "rng"


# ------------------------------------------------------ every entry point
def test_paint_keeps_its_bytes_for_a_seed():
    # Pinned before the seed handling moved into painter.rng; a change here
    # means a seed no longer reproduces the paintings it made.  Update it
    # only with a deliberate change of the painting algorithm.  The hash is of
    # the pixels, not of a PNG file (whose bytes depend on the encoder's
    # settings); the same pixels were pinned as a PNG of sha256 79be32c1...
    result = painter.paint(tiny_photo(), painter.get_preset("van-gogh").style, seed=7)
    assert len(result.strokes) > 0
    pixels = np.ascontiguousarray(painter.to_uint8(result.canvas))
    assert pixels.shape == (23, 31, 3)
    assert hashlib.sha256(pixels.tobytes()).hexdigest() == \
        "663ec0a118e19cc2744ab3d53b1b8c8caf0059d4d78e7412a5b1af088392b558"
    assert result.to_png() == result.to_png()


def test_a_numpy_integer_seed_paints_like_the_int():
    style = painter.get_preset("van-gogh").style
    a = painter.paint(tiny_photo(), style, seed=np.uint16(5))
    b = painter.paint(tiny_photo(), style, seed=5)
    assert a.seed == 5 and type(a.seed) is int and a.to_png() == b.to_png()


@pytest.fixture(scope="module")
def prepared():
    return prepare(tiny_photo(40, 48), max_size=48)


def test_every_seeded_entry_point_raises_the_same_error(prepared):
    space = ParameterSpace.segmentation()
    calls = {
        "paint": lambda s: painter.paint(tiny_photo(), painter.get_preset("van-gogh").style,
                                         seed=s),
        "paint_segmented": lambda s: paint_segmented(prepared, SegmentationParams(), seed=s),
        "paint_candidates": lambda s: paint_candidates(prepared, [SegmentationParams()], seed=s),
        "InteractiveGA": lambda s: InteractiveGA(space, seed=s, population_size=20),
        "line_integral_convolution": lambda s: line_integral_convolution(
            np.ones((8, 8, 2), np.float32), seed=s),
    }
    for name, call in calls.items():
        for bad in (-1, 1.5, "3", True):
            with pytest.raises(SeedError, match="seed") as err:
                call(bad)
            assert repr(bad) in str(err.value), name


def test_every_rng_argument_takes_a_seed_a_generator_or_none():
    colors = np.random.default_rng(0).random((12, 3))
    layers = np.repeat([0, 1, 2], 4)
    pop = np.random.default_rng(1).random((10, 3))
    fit = np.linspace(0, 1, 10)
    space = ParameterSpace.segmentation()
    calls = {
        "order_strokes": lambda r: order_strokes(colors, "random", rng=r),
        "order_within_layers": lambda r: order_within_layers(layers, colors, "random", rng=r),
        "next_generation": lambda r: next_generation(pop, fit, rng=r),
        "seed_population": lambda r: space.seed_population(r, 6),
    }
    for name, call in calls.items():
        by_int = call(4)
        by_generator = call(np.random.default_rng(4))
        assert np.array_equal(by_int, by_generator), name
        assert np.shape(call(None)) == np.shape(by_int), name
        for bad in (-1, "4", 1.5):
            with pytest.raises(SeedError, match="rng"):
                call(bad)


def test_cli_rejects_a_bad_seed_in_one_line(tmp_path, capsys):
    photo = tmp_path / "photo.png"
    photo.write_bytes(painter.encode_png(tiny_photo()))
    assert main(["paint", str(photo), "-o", str(tmp_path / "out.png"), "--seed", "-4"]) == 2
    err = capsys.readouterr().err
    assert "--seed" in err and "-4" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out.png").exists()
