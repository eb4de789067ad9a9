"""Stroke ordering rules (Kagaya's thesis, seed 002, §5.3 "Stroke Ordering").

New strokes are generated in scanline order, so drawing them in that order
gives a regular, unpleasant overlap.  The thesis sorts each stroke list by one
of three kinds of rule and then renders the sorted list *in backward order*:

``random``
    Every stroke gets a random depth; the list is sorted by ascending depth.
``rgb-min`` / ``rgb-max``
    Compare the squared colour intensity ``I = r² + g² + b²``; ties are broken
    by G, then R, then B.  ``min`` puts smaller values first in the sorted list,
    ``max`` larger values first.
``hsv:H(..)S(..)V(..)``
    Compare hue, saturation and value lexicographically in an *evaluation
    order* (any of the six permutations ``HSV HVS SHV SVH VHS VSH``).  S and V
    use ``min`` / ``max`` (eq 5.2, 5.3).  H uses ``min`` / ``max`` on *map1*,
    the angle measured counterclockwise from the cut hue ``h_c`` in
    [0, 360) (eq 5.4, 5.5), or ``warm`` / ``cool`` on *map2*, the smaller angle
    between ``h_c`` (the warmest hue) and the hue, in [0, 180] (eq 5.6, 5.7):
    ``warm`` puts hues close to ``h_c`` first, ``cool`` puts them last.
    That gives 6 · 4 · 2 · 2 = 96 HSV rules.
``salience``
    Not from the thesis: the salience of Collomosse and Hall (seed 000
    §2.2.2, "least salient first").  Every stroke's key is the mean salience
    under its control points (:func:`stroke_salience`) in the map that
    :func:`ordering_salience` measures once per painting on the painter's
    working image with the built-in model; the least salient stroke is drawn
    first and the most salient last, so salient detail ends on top.  The
    painter passes the keys as ``salience=`` to :func:`order_strokes` /
    :func:`order_within_layers`.

An evaluator "returns 1" when the first colour should come first in the sorted
list.  Because the thesis renders that list backward, :func:`order_strokes`
returns the **drawing order**, which is the sorted list reversed: index 0 is
drawn first (at the bottom) and the last index is drawn last (on top).  With
``rgb-min`` the sorted list starts with the darkest colour, so the darkest
stroke is drawn last and ends on top ("we bring a darker color in front of
lighter colors").

Strokes whose keys are all equal keep their input order in the sorted list
(a stable sort), so in the drawing order they appear in reversed input order.
The result is fully deterministic: only ``random`` consumes the generator.

Achromatic colours (saturation 0: greys, black, white) have no hue.  Their hue
map value (map1 and map2 alike) is taken as 0, i.e. the same as a colour
whose hue equals ``h_c``: ``H(min)`` and ``H(warm)`` put them first in the sorted
list (drawn last, on top), ``H(max)`` and ``H(cool)`` put them last (drawn
first).

Text form, as accepted by :func:`parse_ordering` and produced by
:meth:`Ordering.to_string`::

    random
    salience
    rgb-min | rgb-max
    hsv:H(min)S(min)V(min)          letters in any order; H in min|max|warm|cool,
    hsv:S(max)H(warm)V(min)@30      S and V in min|max; "@<degrees>" sets h_c
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, fields

import numpy as np

from ..errors import PainterError
from ..rng import check_random_state

__all__ = [
    "Ordering",
    "OrderingError",
    "parse_ordering",
    "all_orderings",
    "order_strokes",
    "order_within_layers",
    "ordering_salience",
    "salience_order",
    "stroke_salience",
    "METHODS",
    "EVALUATION_ORDERS",
    "HUE_MODES",
    "SV_MODES",
]

METHODS = ("random", "rgb", "hsv", "salience")
EVALUATION_ORDERS = tuple("".join(p) for p in itertools.permutations("HSV"))
HUE_MODES = ("min", "max", "warm", "cool")
SV_MODES = ("min", "max")

_HSV_COMPONENT = re.compile(r"\s*([A-Za-z])\s*\(\s*([A-Za-z]*)\s*\)\s*")
_COMPONENT_FIELD = {"H": "hue", "S": "saturation", "V": "value"}


class OrderingError(PainterError, ValueError):
    """An ordering string, dict or field value is invalid.

    Attributes
    ----------
    token : str or None
        The offending part of the input (a token of the text form or the name
        of a field), when there is one.
    """

    def __init__(self, message, *, token=None):
        super().__init__(message)
        self.token = token


def _format_degrees(value):
    """Shortest text that reads back as exactly ``value`` ("30", "22.5")."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


@dataclass(frozen=True)
class Ordering:
    """A stroke ordering rule.

    Fields that do not apply to ``method`` are reset to their defaults, so two
    orderings that sort the same way compare equal and
    ``parse_ordering(o.to_string()) == o`` holds for every ordering.

    Attributes
    ----------
    method : {"random", "rgb", "hsv", "salience"}
    rgb : {"min", "max"}
        RGB rule (``method == "rgb"``).
    order : str
        Evaluation order of the HSV components, a permutation of ``"HSV"``
        (``method == "hsv"``); the first letter is the primary key.
    hue : {"min", "max", "warm", "cool"}
        Hue evaluator: min/max on map1, warm/cool on map2.
    saturation, value : {"min", "max"}
        Saturation and value evaluators.
    hue_cut : float
        ``h_c`` in degrees, in [0, 360): where the hue wheel is cut (map1) and
        the warmest hue (map2).
    """

    method: str = "random"
    rgb: str = "min"
    order: str = "HSV"
    hue: str = "min"
    saturation: str = "min"
    value: str = "min"
    hue_cut: float = 0.0

    def __post_init__(self):
        def text(name, lower=True):
            val = getattr(self, name)
            if not isinstance(val, str):
                raise OrderingError(f"ordering field {name!r} must be a string, got {val!r}",
                                    token=name)
            val = val.strip().lower() if lower else val.strip().upper()
            object.__setattr__(self, name, val)
            return val

        def choice(name, allowed, lower=True):
            given = getattr(self, name)
            if text(name, lower) not in allowed:
                raise OrderingError(f"ordering field {name!r} must be one of "
                                    f"{'|'.join(allowed)}, got {given!r}", token=name)

        choice("method", METHODS)
        choice("rgb", SV_MODES)
        choice("order", EVALUATION_ORDERS, lower=False)
        choice("hue", HUE_MODES)
        choice("saturation", SV_MODES)
        choice("value", SV_MODES)
        cut = self.hue_cut
        if isinstance(cut, bool) or not isinstance(cut, (int, float, np.integer, np.floating)):
            raise OrderingError(f"ordering field 'hue_cut' must be a number of degrees, "
                                f"got {cut!r}", token="hue_cut")
        cut = float(cut)
        if not (math.isfinite(cut) and 0.0 <= cut < 360.0):
            raise OrderingError(f"ordering field 'hue_cut' must lie in [0, 360) degrees, "
                                f"got {cut!r}", token="hue_cut")
        object.__setattr__(self, "hue_cut", cut + 0.0)  # -0.0 -> 0.0
        # Reset the fields that do not apply, so equal rules compare equal.
        keep = {"random": (), "salience": (), "rgb": ("rgb",),
                "hsv": ("order", "hue", "saturation", "value", "hue_cut")}[self.method]
        for f in fields(self):
            if f.name != "method" and f.name not in keep:
                object.__setattr__(self, f.name, f.default)

    # ------------------------------------------------------------------ API
    def to_string(self):
        """Return the canonical text form, e.g. ``"hsv:S(max)H(warm)V(min)@30"``.

        The ``@<hue_cut>`` suffix is omitted when ``hue_cut`` is 0.
        """
        if self.method in ("random", "salience"):
            return self.method
        if self.method == "rgb":
            return f"rgb-{self.rgb}"
        body = "".join(f"{c}({getattr(self, _COMPONENT_FIELD[c])})" for c in self.order)
        suffix = f"@{_format_degrees(self.hue_cut)}" if self.hue_cut else ""
        return f"hsv:{body}{suffix}"

    def __str__(self):
        return self.to_string()

    def to_dict(self):
        """Return every field as a plain JSON-compatible dict."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, data):
        """Build an ordering from a dict of fields; omitted fields take defaults.

        Raises
        ------
        OrderingError
            If ``data`` is not a dict, has an unknown key or an invalid value.
        """
        if not isinstance(data, dict):
            raise OrderingError(f"an ordering must be a JSON object, got {type(data).__name__}")
        names = {f.name for f in fields(cls)}
        for key in data:
            if key not in names:
                raise OrderingError(f"unknown ordering field {key!r}", token=str(key))
        return cls(**data)


def _parse_text(text):
    src = text.strip()
    low = src.lower()
    if low in ("random", "salience"):
        return Ordering(method=low)
    if low in ("rgb-min", "rgb-max"):
        return Ordering(method="rgb", rgb=low[4:])
    if low.startswith(("random", "rgb", "salience")):
        raise OrderingError(f"invalid ordering {text!r}: expected 'random', 'salience', "
                            f"'rgb-min' or 'rgb-max' (a '@' hue cut applies to hsv "
                            f"orderings only)",
                            token=src)
    if not low.startswith("hsv:"):
        head = re.split(r"[:@(\s]", src, maxsplit=1)[0] or src
        raise OrderingError(f"unknown ordering method {head!r} in {text!r}: expected "
                            f"random, salience, rgb-min, rgb-max or hsv:H(..)S(..)V(..)", token=head)
    body = src[4:]
    cut = 0.0
    if "@" in body:
        body, cut_text = body.split("@", 1)
        try:
            cut = float(cut_text.strip())
        except ValueError:
            raise OrderingError(f"hue cut '@{cut_text}' in {text!r} is not a number of "
                                f"degrees", token=f"@{cut_text}") from None
        if not (math.isfinite(cut) and 0.0 <= cut < 360.0):
            raise OrderingError(f"hue cut '@{cut_text}' in {text!r} must lie in [0, 360) "
                                f"degrees", token=f"@{cut_text}")
    modes = {}
    letters = []
    pos = 0
    while pos < len(body):
        m = _HSV_COMPONENT.match(body, pos)
        if m is None:
            rest = body[pos:].strip()
            end = rest.find(")")
            token = rest[:end + 1] if end >= 0 else rest
            raise OrderingError(f"invalid hsv component {token!r} in {text!r}: expected "
                                f"H(min|max|warm|cool), S(min|max) or V(min|max)", token=token)
        token = m.group(0).strip()
        letter, mode = m.group(1).upper(), m.group(2).lower()
        allowed = HUE_MODES if letter == "H" else SV_MODES
        if letter not in _COMPONENT_FIELD:
            raise OrderingError(f"invalid hsv component {token!r} in {text!r}: the letter "
                                f"must be H, S or V", token=token)
        if letter in modes:
            raise OrderingError(f"hsv component {letter} given twice ({token!r}) in "
                                f"{text!r}", token=token)
        if mode not in allowed:
            raise OrderingError(f"invalid mode {mode!r} in hsv component {token!r} of "
                                f"{text!r}: expected {'|'.join(allowed)}", token=token)
        modes[letter] = mode
        letters.append(letter)
        pos = m.end()
    missing = [c for c in "HSV" if c not in modes]
    if missing:
        raise OrderingError(f"hsv ordering {text!r} is missing component(s) "
                            f"{', '.join(missing)}", token=missing[0])
    return Ordering(method="hsv", order="".join(letters), hue=modes["H"],
                    saturation=modes["S"], value=modes["V"], hue_cut=cut)


def parse_ordering(spec):
    """Turn a string, dict or :class:`Ordering` into an :class:`Ordering`.

    Parameters
    ----------
    spec : str or dict or Ordering
        Text form (``"random"``, ``"salience"``, ``"rgb-min"``, ``"rgb-max"``,
        ``"hsv:H(min)S(min)V(min)"`` with the three components in any order and
        an optional ``"@<hue_cut degrees>"`` suffix; case and spaces are not
        significant), a dict as produced by :meth:`Ordering.to_dict`, or an
        :class:`Ordering` (returned unchanged).

    Returns
    -------
    Ordering

    Raises
    ------
    OrderingError
        (a :class:`ValueError`) naming the bad token; its ``token`` attribute
        holds it.

    Examples
    --------
    >>> parse_ordering("hsv:S(max)H(warm)V(min)@30").to_string()
    'hsv:S(max)H(warm)V(min)@30'
    """
    if isinstance(spec, Ordering):
        return spec
    if isinstance(spec, dict):
        return Ordering.from_dict(spec)
    if isinstance(spec, str):
        return _parse_text(spec)
    raise OrderingError(f"an ordering must be a string, dict or Ordering, got "
                        f"{type(spec).__name__}")


def all_orderings():
    """Return every distinct ordering rule (with ``hue_cut`` 0).

    Returns
    -------
    list of Ordering
        99 orderings: ``random``, ``rgb-min``, ``rgb-max`` and the 96 HSV rules
        (6 evaluation orders × 4 hue × 2 saturation × 2 value evaluators).
        ``salience`` is not among them: it sorts by per-stroke keys that a
        painter supplies, not by colour.
    """
    result = [Ordering(method="random"), Ordering(method="rgb", rgb="min"),
              Ordering(method="rgb", rgb="max")]
    for order, hue, sat, val in itertools.product(EVALUATION_ORDERS, HUE_MODES,
                                                  SV_MODES, SV_MODES):
        result.append(Ordering(method="hsv", order=order, hue=hue, saturation=sat, value=val))
    return result


# ---------------------------------------------------------------- sort keys
def _check_colors(colors):
    arr = np.asarray(colors)
    if arr.ndim != 2 or arr.shape[1] not in (3, 4):
        raise OrderingError(f"colors must have shape (N, 3) or (N, 4), got {arr.shape}",
                            token="colors")
    if arr.dtype.kind not in "biuf":
        raise OrderingError(f"colors must be numeric, got dtype {arr.dtype}", token="colors")
    rgb = arr[:, :3].astype(np.float64)
    if not np.all(np.isfinite(rgb)):
        raise OrderingError("colors must be finite", token="colors")
    return rgb


def _rgb_to_hsv(rgb):
    """Vectorised RGB -> HSV.

    Parameters
    ----------
    rgb : (N, 3) float64 ndarray
        Colours in [0, 1].

    Returns
    -------
    hue : (N,) float64 ndarray
        Degrees in [0, 360); 0 where the colour is achromatic.
    saturation, value : (N,) float64 ndarray
        In [0, 1].
    chromatic : (N,) bool ndarray
        False where saturation is 0 (the hue is undefined).
    """
    r, g, b = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    mx = rgb.max(axis=1)
    mn = rgb.min(axis=1)
    delta = mx - mn
    chromatic = delta > 0
    safe = np.where(chromatic, delta, 1.0)
    sat = np.where(mx > 0, delta / np.where(mx > 0, mx, 1.0), 0.0)
    sector = np.where(mx == r, np.mod((g - b) / safe, 6.0),
                      np.where(mx == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0))
    hue = np.where(chromatic, sector * 60.0, 0.0)
    hue = np.where(hue >= 360.0, 0.0, hue)
    return hue, sat, mx, chromatic


def _hue_maps(hue, chromatic, hue_cut):
    """map1 (ccw angle from ``hue_cut``, [0, 360)) and map2 (angle to it, [0, 180])."""
    map1 = np.mod(hue - hue_cut, 360.0)
    map1 = np.where((map1 >= 360.0) | ~chromatic, 0.0, map1)
    map2 = np.minimum(map1, 360.0 - map1)
    return map1, map2


def _check_salience(salience, n):
    if salience is None:
        raise OrderingError("the salience ordering needs each stroke's salience: pass "
                            "salience= (see painter.order.ordering_salience)",
                            token="salience")
    values = np.asarray(salience)
    if values.shape != (n,) or values.dtype.kind not in "biuf":
        raise OrderingError(f"salience must be an (N,) numeric array matching colors "
                            f"(N = {n}), got shape {values.shape} dtype {values.dtype}",
                            token="salience")
    values = values.astype(np.float64)
    if not np.all(np.isfinite(values)):
        raise OrderingError("salience must be finite", token="salience")
    return values


def _sort_keys(colors, ordering, rng, salience=None):
    """Keys for :func:`numpy.lexsort`, primary key LAST, ascending = first in the
    thesis's sorted list."""
    rgb = _check_colors(colors)
    n = len(rgb)
    if ordering.method == "random":
        return [check_random_state(rng).random(n)]
    if ordering.method == "salience":
        # The sorted list is drawn backward: most salient first in it, last drawn.
        return [-_check_salience(salience, n) + 0.0]

    def signed(values, larger_first):
        # "+ 0.0" turns -0.0 into 0.0 so that equal magnitudes stay ties.
        return (-values + 0.0) if larger_first else values

    if ordering.method == "rgb":
        larger = ordering.rgb == "max"
        intensity = np.einsum("ij,ij->i", rgb, rgb)
        primary_first = [intensity, rgb[:, 1], rgb[:, 0], rgb[:, 2]]  # I, then G, R, B
        return [signed(k, larger) for k in reversed(primary_first)]

    hue, sat, val, chromatic = _rgb_to_hsv(rgb)
    map1, map2 = _hue_maps(hue, chromatic, ordering.hue_cut)
    component = {
        "H": {"min": map1, "max": -map1 + 0.0, "warm": map2, "cool": -map2 + 0.0}[ordering.hue],
        "S": signed(sat, ordering.saturation == "max"),
        "V": signed(val, ordering.value == "max"),
    }
    return [component[c] for c in reversed(ordering.order)]


def order_strokes(colors, ordering, *, rng, salience=None):
    """Drawing order of strokes under an ordering rule.

    Parameters
    ----------
    colors : (N, 3) or (N, 4) array_like of float
        Stroke colours, RGB(A) in [0, 1] (typically float32); alpha is ignored.
        Not modified.
    ordering : str or dict or Ordering
        Anything :func:`parse_ordering` accepts.
    rng : int, numpy.random.Generator or None
        Source of the random depths (see :func:`painter.rng.check_random_state`);
        only the ``random`` method draws from it (``N`` doubles) or checks it.
    salience : (N,) array_like of float, optional
        Each stroke's salience (:func:`stroke_salience` over the map of
        :func:`ordering_salience`); required by, and only read by, the
        ``salience`` method, which draws the least salient stroke first.

    Returns
    -------
    (N,) int64 ndarray
        A permutation of ``range(N)`` in **drawing order**: the first index is
        drawn first (bottom), the last is drawn last (on top).  It is the
        thesis's sorted list (whose first element is the one every evaluator
        prefers) rendered backward, so e.g. with ``rgb-min`` the darkest stroke
        comes last.  Strokes with equal keys keep their input order in the
        sorted list and therefore appear in reversed input order here.

    Raises
    ------
    OrderingError
        If ``ordering`` or ``colors`` is invalid.
    """
    ordering = parse_ordering(ordering)
    keys = _sort_keys(colors, ordering, rng, salience)
    sorted_list = np.lexsort(keys)
    return np.ascontiguousarray(sorted_list[::-1], dtype=np.int64)


def order_within_layers(layers, colors, ordering, *, rng, salience=None):
    """Drawing order that keeps layers bottom to top and orders each layer.

    Parameters
    ----------
    layers : (N,) array_like of int
        Layer of each stroke; smaller layers are drawn first.
    colors : (N, 3) or (N, 4) array_like of float
        Stroke colours, RGB(A) in [0, 1]; alpha is ignored.  Not modified.
    ordering : str or dict or Ordering
        Rule applied within each layer (see :func:`order_strokes`).
    rng : int, numpy.random.Generator or None
        Used by the ``random`` method only (``N`` doubles in one draw).
    salience : (N,) array_like of float, optional
        Each stroke's salience, for the ``salience`` method (see
        :func:`order_strokes`).

    Returns
    -------
    (N,) int64 ndarray
        Permutation of ``range(N)`` in drawing order: every stroke of layer
        ``k`` precedes every stroke of layer ``k + 1``; within a layer the order
        is exactly what :func:`order_strokes` gives for that layer's strokes
        (for the colour rules).

    Raises
    ------
    OrderingError
        If ``layers`` is not an (N,) integer array matching ``colors``, or
        ``ordering`` / ``colors`` is invalid.
    """
    ordering = parse_ordering(ordering)
    lay = np.asarray(layers)
    n_colors = len(np.asarray(colors)) if np.ndim(colors) else -1
    if lay.ndim != 1 or lay.dtype.kind not in "biu" or len(lay) != n_colors:
        raise OrderingError(f"layers must be an (N,) integer array matching colors "
                            f"(N = {n_colors}), got shape {lay.shape} dtype {lay.dtype}",
                            token="layers")
    keys = _sort_keys(colors, ordering, rng, salience)
    # The sorted list is rendered backward, so sort layers descending: after the
    # reversal they run bottom to top and each layer's sorted list is reversed.
    keys.append(-lay.astype(np.int64))
    sorted_list = np.lexsort(keys)
    return np.ascontiguousarray(sorted_list[::-1], dtype=np.int64)


def ordering_salience(image, ordering):
    """The salience map an ordering needs, measured once per painting.

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        The painter's working image, RGB in [0, 1].  Not modified.
    ordering : str or dict or Ordering
        Anything :func:`parse_ordering` accepts.

    Returns
    -------
    (H, W) float32 ndarray or None
        For the ``salience`` method, the salience map of ``image`` under the
        built-in ``"default"`` model (:func:`painter.salience.measure_salience`,
        seed 0, so the same image gives the same map); None for every other
        method, which needs no map.
    """
    if parse_ordering(ordering).method != "salience":
        return None
    from ..salience import measure_salience  # heavy; only this method needs it

    return np.asarray(measure_salience(image, model="default").salience, np.float32)


def stroke_salience(points, offsets, salience):
    """Mean salience under each stroke's control points (seed 000 §2.2.2).

    Parameters
    ----------
    points : (P, 2) float32 ndarray
        Control points ``(x, y)`` of all strokes (a :class:`StrokeSet`'s).
    offsets : (N + 1,) int ndarray
        Stroke ``i`` owns ``points[offsets[i]:offsets[i + 1]]``.
    salience : (H, W) float ndarray
        A salience map (:func:`painter.salience.measure_salience`); points
        are read at the nearest pixel, clamped to the canvas.

    Returns
    -------
    (N,) float64 ndarray
    """
    salience = np.asarray(salience)
    if salience.ndim != 2:
        raise ValueError(f"salience must have shape (H, W), got {salience.shape}")
    h, w = salience.shape
    points = np.asarray(points, np.float64).reshape(-1, 2)
    offsets = np.asarray(offsets, np.int64)
    if len(points) == 0:
        return np.zeros(len(offsets) - 1)
    cols = np.clip(np.rint(points[:, 0]), 0, w - 1).astype(np.int64)
    rows = np.clip(np.rint(points[:, 1]), 0, h - 1).astype(np.int64)
    values = salience[rows, cols].astype(np.float64)
    sums = np.add.reduceat(values, offsets[:-1]) if len(offsets) > 1 else np.zeros(0)
    return sums / np.diff(offsets)


def salience_order(points, offsets, salience):
    """Drawing order of strokes, least salient first (seed 000 §2.2.2).

    Strokes of non-salient regions are laid down first so that they do not
    encroach on salient areas painted later.  Ties keep their input order.

    Parameters
    ----------
    points, offsets, salience
        As for :func:`stroke_salience`.

    Returns
    -------
    (N,) int64 ndarray
        Permutation: ``order[0]`` is drawn first.
    """
    return np.argsort(stroke_salience(points, offsets, salience), kind="stable")
