"""Tests of painter.order (thesis seed 002, §5.3 stroke ordering)."""

import colorsys
import functools

import numpy as np
import pytest

from painter.errors import PainterError, SeedError
from painter.order import (
    Ordering,
    OrderingError,
    all_orderings,
    order_strokes,
    order_within_layers,
    parse_ordering,
)


def rng(seed=0):
    return np.random.default_rng(seed)


def draw(colors, spec, seed=0):
    return order_strokes(np.asarray(colors, np.float32), spec, rng=rng(seed)).tolist()


def hue_color(deg):
    """A fully saturated, full-value colour of hue ``deg`` (0 <= deg < 360)."""
    return [float(c) for c in colorsys.hsv_to_rgb(deg / 360.0, 1.0, 1.0)]


# ------------------------------------------------------------------ RGB rules
RGB_COLORS = [
    (0.0, 0.0, 1.0),    # 0  I = 1, g = 0, r = 0
    (1.0, 0.0, 0.0),    # 1  I = 1, g = 0, r = 1
    (0.0, 1.0, 0.0),    # 2  I = 1, g = 1
    (0.5, 0.5, 0.5),    # 3  I = 0.75
    (0.25, 0.0, 0.0),   # 4  I = 0.0625
    (1.0, 1.0, 1.0),    # 5  I = 3
]


def test_rgb_min_exact_order_with_tie_breaks():
    # Sorted list (thesis min): 4, 3, then the I = 1 tie: G decides (0, 1 before 2),
    # R decides between 0 and 1; then 5.  Drawing order is that list backward.
    assert draw(RGB_COLORS, "rgb-min") == [5, 2, 1, 0, 3, 4]


def test_rgb_max_exact_order_with_tie_breaks():
    # Sorted list (thesis max): 5, then the I = 1 tie with larger G first (2), larger
    # R first (1 before 0), then 3, 4.
    assert draw(RGB_COLORS, "rgb-max") == [4, 3, 0, 1, 2, 5]


def test_rgb_min_darkest_is_drawn_last():
    colors = [(0.9, 0.8, 0.7), (0.05, 0.1, 0.0), (0.5, 0.5, 0.5)]
    assert draw(colors, "rgb-min")[-1] == 1
    assert draw(colors, "rgb-max")[-1] == 0


def test_rgb_uses_squared_intensity_not_sum():
    # Sum: a = 1.0 < b = 1.2; squared: a = 1.0 > b = 0.48.
    a, b = (1.0, 0.0, 0.0), (0.4, 0.4, 0.4)
    assert draw([a, b], "rgb-min") == [0, 1]      # sorted list [b, a] -> drawn a, b


def test_rgb_green_then_red_tie_break():
    # Equal intensity (exactly 0.5) so the G, then R tie breaks decide.
    colors = [(0.5, 0.5, 0.0),   # 0  g = .5, r = .5
              (0.5, 0.0, 0.5),   # 1  g = 0
              (0.0, 0.5, 0.5)]   # 2  g = .5, r = 0
    # min sorted list: g = 0 first (1), then g = .5 with smaller r (2) before 0.
    assert draw(colors, "rgb-min") == [0, 2, 1]
    assert draw(colors, "rgb-max") == [1, 2, 0]


def test_equal_keys_keep_input_order_in_sorted_list():
    colors = [(0.2, 0.3, 0.4)] * 4
    for spec in ("rgb-min", "rgb-max", "hsv:H(min)S(min)V(min)", "hsv:V(max)H(cool)S(max)"):
        assert draw(colors, spec) == [3, 2, 1, 0]


def test_alpha_is_ignored_and_input_not_mutated():
    rgba = np.array([[0.1, 0.2, 0.3, 1.0], [0.9, 0.1, 0.5, 0.1], [0.4, 0.4, 0.4, 0.5]],
                    np.float32)
    before = rgba.copy()
    for spec in ("rgb-min", "hsv:S(max)H(warm)V(min)@30"):
        assert (order_strokes(rgba, spec, rng=rng()).tolist()
                == order_strokes(rgba[:, :3], spec, rng=rng()).tolist())
    np.testing.assert_array_equal(rgba, before)


# ------------------------------------------------------------------ HSV rules
def test_evaluation_order_precedence():
    red = (1.0, 0.0, 0.0)         # h = 0,   s = 1,   v = 1
    pale_green = (0.5, 1.0, 0.5)  # h = 120, s = 0.5, v = 1
    colors = [red, pale_green]
    # HSV: hue decides, map1(red) = 0 < 120 -> red first in sorted list -> drawn last.
    assert draw(colors, "hsv:H(min)S(min)V(min)") == [1, 0]
    # SHV: saturation decides, 0.5 < 1 -> pale green first in sorted list -> drawn last.
    assert draw(colors, "hsv:S(min)H(min)V(min)") == [0, 1]
    # Flipping the deciding evaluator flips the result; the others do not matter.
    assert draw(colors, "hsv:H(max)S(min)V(max)") == [0, 1]
    assert draw(colors, "hsv:S(max)H(min)V(max)") == [1, 0]
    # Value is equal, so VHS falls through to H and VSH to S.
    assert draw(colors, "hsv:V(min)H(min)S(max)") == [1, 0]
    assert draw(colors, "hsv:V(max)S(min)H(min)") == [0, 1]


def test_saturation_and_value_min_max():
    colors = [(1.0, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.5, 0.5)]   # same hue 0
    # S: 1, 1, 0.5   V: 1, 0.5, 1
    assert draw(colors, "hsv:S(min)V(min)H(min)") == [0, 1, 2]    # sorted 2, 1, 0
    assert draw(colors, "hsv:S(max)V(max)H(min)") == [2, 1, 0]    # sorted 0, 1, 2
    assert draw(colors, "hsv:V(min)S(max)H(min)") == [2, 0, 1]    # sorted 1, 0, 2
    assert draw(colors, "hsv:V(max)S(min)H(min)") == [1, 0, 2]    # sorted 2, 0, 1


def test_hue_min_max_with_cut():
    red, cyan = (1.0, 0.0, 0.0), (0.0, 1.0, 1.0)
    # h_c = 0: map1(red) = 0 < map1(cyan) = 180.
    assert draw([red, cyan], "hsv:H(min)S(min)V(min)") == [1, 0]
    assert draw([red, cyan], "hsv:H(max)S(min)V(min)") == [0, 1]
    # h_c = 180: map1(cyan) = 0 < map1(red) = 180, the order flips.
    assert draw([red, cyan], "hsv:H(min)S(min)V(min)@180") == [0, 1]
    assert draw([red, cyan], "hsv:H(max)S(min)V(min)@180") == [1, 0]


def test_hue_map1_is_counterclockwise_from_cut():
    hues = [100, 350, 10, 200]
    colors = [hue_color(h) for h in hues]
    # h_c = 90: map1 = 10, 260, 280, 110 -> min sorted list 0, 3, 1, 2.
    assert draw(colors, "hsv:H(min)S(min)V(min)@90") == [2, 1, 3, 0]
    assert draw(colors, "hsv:H(max)S(min)V(min)@90") == [0, 3, 1, 2]


def test_warm_cool_with_wrap_around():
    h10, h300 = hue_color(10), hue_color(300)
    # h_c = 350: map2(10) = 20 < map2(300) = 50 (map1 would say 20 < 310 as well,
    # but map2 measures both ways round).
    assert draw([h300, h10], "hsv:H(warm)S(min)V(min)@350") == [0, 1]   # 10 drawn last
    assert draw([h300, h10], "hsv:H(cool)S(min)V(min)@350") == [1, 0]
    # map2 is symmetric around h_c where map1 is not: h_c = 20, hues 350 and 60.
    h350, h60 = hue_color(350), hue_color(60)
    # map2: 30 vs 40 -> 350 is warmer; map1: 330 vs 40 -> 60 is "smaller".
    assert draw([h60, h350], "hsv:H(warm)S(min)V(min)@20") == [0, 1]
    assert draw([h60, h350], "hsv:H(min)S(min)V(min)@20") == [1, 0]


def test_achromatic_hue_counts_as_map_value_zero():
    grey, red, blue = (0.5, 0.5, 0.5), (0.5, 0.0, 0.0), (0.0, 0.0, 0.5)
    # h_c = 90, V equal, S order puts grey first, so use HVS: hue decides.
    # map1: grey 0, red 270, blue 150 -> min sorted grey, blue, red.
    assert draw([grey, red, blue], "hsv:H(min)V(min)S(min)@90") == [1, 2, 0]
    assert draw([grey, red, blue], "hsv:H(max)V(min)S(min)@90") == [0, 2, 1]
    # map2 at h_c = 90: grey 0, red 90, blue 150.
    assert draw([grey, red, blue], "hsv:H(warm)V(min)S(min)@90") == [2, 1, 0]
    assert draw([grey, red, blue], "hsv:H(cool)V(min)S(min)@90") == [0, 1, 2]
    # map2 at h_c = 120: grey 0, red 120, blue 120 (a tie that V and S cannot
    # break, so red and blue keep input order in the sorted list).
    assert draw([grey, red, blue], "hsv:H(warm)V(min)S(min)@120") == [2, 1, 0]
    assert draw([grey, red, blue], "hsv:H(cool)V(min)S(min)@120") == [0, 2, 1]


# ------------------------------------------- comparison with the thesis code
def _thesis_first(ordering):
    """The thesis's comparator (returns True when c1 comes first), scalar Python."""
    def intensity_rule(c1, c2, sign):
        (r1, g1, b1), (r2, g2, b2) = c1, c2
        k1 = [sign * v for v in (r1 * r1 + g1 * g1 + b1 * b1, g1, r1, b1)]
        k2 = [sign * v for v in (r2 * r2 + g2 * g2 + b2 * b2, g2, r2, b2)]
        # if I1 < I2 true; elif I2 < I1 false; else g, then r, then b
        if k1[0] < k2[0]:
            return True
        if k2[0] < k1[0]:
            return False
        if k1[1] < k2[1]:
            return True
        if k1[1] == k2[1] and k1[2] < k2[2]:
            return True
        return k1[1] == k2[1] and k1[2] == k2[2] and k1[3] < k2[3]

    def hsv(c):
        h, s, v = colorsys.rgb_to_hsv(*c)           # an independent HSV conversion
        h, chrom = h * 360.0, s > 0
        m1 = (h - ordering.hue_cut) % 360.0 if chrom else 0.0
        m1 = 0.0 if m1 >= 360.0 else m1
        return {"map1": m1, "map2": min(m1, 360.0 - m1), "s": s, "v": v}

    def ev(a, b, mode):
        smaller_first = mode in ("min", "warm")
        if a == b:
            return 0
        return 1 if (a < b) == smaller_first else -1

    def hsv_rule(c1, c2):
        x1, x2 = hsv(c1), hsv(c2)
        result = []
        for ch in ordering.order:
            if ch == "H":
                key = "map1" if ordering.hue in ("min", "max") else "map2"
                result.append(ev(x1[key], x2[key], ordering.hue))
            elif ch == "S":
                result.append(ev(x1["s"], x2["s"], ordering.saturation))
            else:
                result.append(ev(x1["v"], x2["v"], ordering.value))
        if result[0] == 1:
            return True
        if result[0] == 0 and result[1] == 1:
            return True
        return result[0] == 0 and result[1] == 0 and result[2] == 1

    if ordering.method == "rgb":
        sign = 1.0 if ordering.rgb == "min" else -1.0
        return lambda c1, c2: intensity_rule(c1, c2, sign)
    return hsv_rule


def _thesis_drawing_order(colors, ordering):
    first = _thesis_first(ordering)
    cols = [tuple(float(v) for v in c[:3]) for c in np.asarray(colors, np.float64)]

    def cmp(i, j):
        if first(cols[i], cols[j]):
            return -1
        if first(cols[j], cols[i]):
            return 1
        return 0

    sorted_list = sorted(range(len(cols)), key=functools.cmp_to_key(cmp))  # stable
    return sorted_list[::-1]


def _tie_rich_colors():
    g = rng(7)
    colors = g.integers(0, 5, size=(60, 3)) / 4.0      # many exact ties in every key
    colors[:6] = colors[:6, :1]                        # some greys
    return colors.astype(np.float32)


@pytest.mark.parametrize("spec", [o.to_string() for o in all_orderings()[1:]]
                         + ["hsv:H(min)S(max)V(min)@90", "hsv:V(max)H(warm)S(min)@200",
                            "hsv:S(min)V(max)H(cool)@337.5", "hsv:H(max)V(min)S(max)@45"])
def test_matches_thesis_comparator(spec):
    ordering = parse_ordering(spec)
    # Levels 0, 1/2, 1: exact ties in every key, and hues (multiples of 30°)
    # that any HSV conversion computes exactly, so ties are ties for both.
    colors = (rng(7).integers(0, 3, size=(80, 3)) / 2.0).astype(np.float32)
    colors[:6] = colors[:6, :1]                        # some greys
    assert draw(colors, spec) == _thesis_drawing_order(colors, ordering)
    colors = rng(3).random((200, 3))
    colors[:10] = colors[:10, :1]                    # greys: no hue
    colors[10:15] = 0.0
    assert draw(colors, spec) == _thesis_drawing_order(colors, ordering)


# ----------------------------------------------------------- all orderings
def test_all_orderings_count_and_strings():
    orderings = all_orderings()
    assert len(orderings) == 99
    strings = [o.to_string() for o in orderings]
    assert len(set(strings)) == 99
    assert strings[:3] == ["random", "rgb-min", "rgb-max"]
    hsv = [o for o in orderings if o.method == "hsv"]
    assert len(hsv) == 96 and len({o.to_string() for o in hsv}) == 96
    assert {o.order for o in hsv} == {"HSV", "HVS", "SHV", "SVH", "VHS", "VSH"}
    for o, s in zip(orderings, strings):
        assert parse_ordering(s) == o
        assert parse_ordering(s).to_string() == s
        assert Ordering.from_dict(o.to_dict()) == o
        assert parse_ordering(o.to_dict()) == o


def test_every_hsv_combination_gives_a_distinct_order_somewhere():
    colors = _tie_rich_colors()
    spec_orders = {o.to_string(): tuple(draw(colors, o)) for o in all_orderings()[1:]}
    assert len(set(spec_orders.values())) == len(spec_orders)


def test_every_ordering_returns_a_permutation():
    colors = np.concatenate([rng(1).random((40, 4)),
                             np.pad(_tie_rich_colors(), ((0, 0), (0, 1)))]).astype(np.float32)
    n = len(colors)
    for o in all_orderings() + [parse_ordering("hsv:H(warm)S(min)V(max)@123.25")]:
        out = order_strokes(colors, o, rng=rng())
        assert out.dtype == np.int64 and out.shape == (n,)
        assert np.array_equal(np.sort(out), np.arange(n))


def test_empty_and_single_input():
    for o in ("random", "rgb-min", "hsv:H(cool)S(max)V(min)"):
        empty = order_strokes(np.zeros((0, 3), np.float32), o, rng=rng())
        assert empty.dtype == np.int64 and empty.shape == (0,)
        assert order_strokes(np.ones((1, 4), np.float32), o, rng=rng()).tolist() == [0]


# ------------------------------------------------------------------ random
def test_random_is_deterministic_per_seed():
    colors = rng(5).random((50, 3)).astype(np.float32)
    a = order_strokes(colors, "random", rng=rng(11))
    b = order_strokes(colors, "random", rng=rng(11))
    c = order_strokes(colors, "random", rng=rng(12))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    # Ascending random depths, rendered backward.
    depths = rng(11).random(50)
    assert np.array_equal(a, np.argsort(depths, kind="stable")[::-1])


def test_random_checks_its_rng_colour_rules_do_not_use_it():
    with pytest.raises(SeedError, match="rng"):
        order_strokes(np.zeros((3, 3)), "random", rng="seven")
    g = rng(9)
    state = g.bit_generator.state
    order_strokes(rng(0).random((5, 3)), "hsv:H(min)S(min)V(min)", rng=g)
    assert g.bit_generator.state == state


# ---------------------------------------------------------- within layers
@pytest.mark.parametrize("spec", ["random", "rgb-min", "rgb-max", "hsv:S(max)H(warm)V(min)@30",
                                  "hsv:V(min)S(min)H(max)@300"])
def test_order_within_layers(spec):
    g = rng(21)
    n = 80
    colors = np.concatenate([g.random((n - 20, 3)), _tie_rich_colors()[:20]]).astype(np.float32)
    layers = g.integers(0, 4, size=n).astype(np.int16)
    out = order_within_layers(layers, colors, spec, rng=rng())
    assert out.dtype == np.int64 and out.shape == (n,)
    assert np.array_equal(np.sort(out), np.arange(n))
    assert np.all(np.diff(layers[out].astype(int)) >= 0)        # bottom to top
    if spec != "random":
        for k in range(4):
            idx = np.flatnonzero(layers == k)
            expected = idx[order_strokes(colors[idx], spec, rng=rng())]
            assert np.array_equal(out[layers[out] == k], expected)
    else:
        again = order_within_layers(layers, colors, spec, rng=rng())
        assert np.array_equal(out, again)


def test_order_within_layers_rejects_bad_layers():
    colors = np.zeros((3, 3), np.float32)
    for bad in ([0, 1], [[0, 1, 2]], [0.5, 1.0, 2.0]):
        with pytest.raises(OrderingError, match="layers"):
            order_within_layers(np.asarray(bad), colors, "rgb-min", rng=rng())


# ------------------------------------------------------------------ parsing
def test_parse_forms():
    assert parse_ordering("random") == Ordering()
    assert parse_ordering(" RGB-Max ") == Ordering(method="rgb", rgb="max")
    o = parse_ordering("hsv:S(max)H(warm)V(min)@30")
    assert (o.method, o.order, o.hue, o.saturation, o.value, o.hue_cut) == \
        ("hsv", "SHV", "warm", "max", "min", 30.0)
    assert o.to_string() == "hsv:S(max)H(warm)V(min)@30"
    assert str(o) == o.to_string()
    assert parse_ordering("hsv: s(MAX) h(warm) v(min) @ 30") == o
    assert parse_ordering(o) is o
    assert parse_ordering("hsv:H(min)S(min)V(min)@0").to_string() == "hsv:H(min)S(min)V(min)"
    assert parse_ordering("hsv:H(cool)V(max)S(min)@22.5").to_string() == \
        "hsv:H(cool)V(max)S(min)@22.5"
    assert parse_ordering({"method": "hsv", "order": "VHS", "hue_cut": 90}) == \
        parse_ordering("hsv:V(min)H(min)S(min)@90")


def test_irrelevant_fields_are_reset():
    assert Ordering(method="rgb", hue="warm", hue_cut=40.0) == Ordering(method="rgb")
    assert Ordering(method="random", rgb="max").to_dict() == Ordering().to_dict()
    o = Ordering(method="hsv", rgb="max", hue="cool", hue_cut=10)
    assert o.rgb == "min" and o.hue == "cool" and o.hue_cut == 10.0


@pytest.mark.parametrize("text, token", [
    ("spiral", "spiral"),
    ("rgb-mid", "rgb-mid"),
    ("rgb-min@30", "rgb-min@30"),
    ("hsv:H(min)X(min)V(min)", "X(min)"),
    ("hsv:H(hot)S(min)V(min)", "H(hot)"),
    ("hsv:H(min)S(warm)V(min)", "S(warm)"),
    ("hsv:H(min)S(min)H(max)", "H(max)"),
    ("hsv:H(min)S(min)", "V"),
    ("hsv:H(min)S(min)V(min)@abc", "@abc"),
    ("hsv:H(min)S(min)V(min)@360", "@360"),
    ("hsv:H(min)S(min)V(min)@-5", "@-5"),
    ("hsv:H(min)S(min)V(min)junk", "junk"),
    ("hsv:Hue(min)S(min)V(min)", "Hue(min)"),
])
def test_parse_errors_name_the_bad_token(text, token):
    with pytest.raises(OrderingError) as info:
        parse_ordering(text)
    assert info.value.token == token
    assert repr(token)[1:-1] in str(info.value) or token in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, PainterError)


def test_invalid_fields_and_inputs():
    with pytest.raises(OrderingError, match="hue_cut"):
        Ordering(method="hsv", hue_cut=400.0)
    with pytest.raises(OrderingError, match="hue_cut"):
        Ordering(method="hsv", hue_cut=float("nan"))
    with pytest.raises(OrderingError, match="order"):
        Ordering(method="hsv", order="HHV")
    with pytest.raises(OrderingError, match="method"):
        Ordering(method="lab")
    with pytest.raises(OrderingError, match="bogus"):
        Ordering.from_dict({"method": "rgb", "bogus": 1})
    with pytest.raises(OrderingError):
        parse_ordering(42)
    with pytest.raises(OrderingError, match="colors"):
        order_strokes(np.zeros((4, 2)), "rgb-min", rng=rng())
    with pytest.raises(OrderingError, match="colors"):
        order_strokes(np.full((2, 3), np.nan), "rgb-min", rng=rng())
