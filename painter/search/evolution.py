"""Interactive genetic search over painting parameters (seed 000 §3.2).

A non-expert reaches the look they want by rating paintings instead of moving
sliders.  Each individual of a population is a *genome*: a vector of ``D``
normalised values in [0, 1].  The user rates one of the nine candidates shown
per generation on a continuous scale from -1 (red, bad) through 0 (amber) to
+1 (green, excellent); the ratings build the fitness model ``M`` of eq. 15,
which scores the whole population by extrapolation, and the next generation
is bred by fitness-biased selection, uniform crossover and Gaussian mutation.

The search knows nothing about painters: it works on a :class:`ParameterSpace`,
which maps genomes to parameters and back.  Two spaces exist:

* :meth:`ParameterSpace.segmentation` -- the eight parameters p1..p8 of the
  segmentation-based painter (seed 000 §3.1), identity mapping;
* :meth:`ParameterSpace.for_style` -- fields of :class:`painter.style.parameters.Style`,
  mapped linearly over each field's declared ``ga_range``, so the same search
  evolves the Hertzmann and Kagaya presets.

=========================  ==================================================
:func:`fitness`            the model M of eq. 15, over a whole population
:func:`select_display`     the k fittest, kept visibly different
:func:`next_generation`    selection, uniform crossover, mutation
:class:`InteractiveGA`     a rating session with explicit, serialisable state
=========================  ==================================================

Where this module departs from the paper, and why.  Numbers are from the
simulated user of ``tests/test_evolution.py`` over 20 random targets in the
8-D space: each generation it rates the candidate it feels most strongly
about (largest ``|score|``) with ``score = 1 - 2 * clip(rms / d0, 0, 1)``,
``rms`` its per-gene RMS distance to the target; ``d0 = 0.8`` rates a random
painting about neutral, ``d0 = 0.6`` is a harsh user who dislikes most first
candidates.  "Reached 0.10" means a shown candidate within 0.10 RMS of the
target within 25 ratings.

1. *Gaussian normalisation.*  The text calls G "a Gaussian distribution" and
   assumes "the integral under the Gaussian ... well approximated by unity",
   yet calls M "a normalised fitness score".  A density with sigma = 0.1 in
   eight dimensions peaks at (2 pi sigma^2)^-4, about 6.4e4, which would put M
   far outside [0, 1]; :func:`fitness` uses the unnormalised Gaussian
   (peak 1), so that M lies in [0, 1] exactly (|U| <= 1 and the 1/2N factor).
2. *Ranked roulette.*  Roulette on M itself barely selects: M is 0.5 almost
   everywhere and at most 1 near a good rating, so the population stays a
   uniform cloud (mean fitness flat at 0.503 after 25 ratings, unlike seed
   000 Fig. 10) and only the display's ranking by M does the searching.
   :class:`InteractiveGA` spins the roulette on linear ranks of M (pressure
   1.5: the fittest individual has 1.5 times an average one's chance, the
   least 0.5 times), still a stochastic selection with replacement biased
   toward fitter individuals; the mean fitness then climbs steadily as in
   Fig. 10.  Reached 0.10: 19 of 20 targets (median 8 ratings) against 12 of
   20 (median 21.5); reaching 0.15 is unchanged (20 of 20, median 3).
   ``selection='fitness'`` keeps the literal rule.
3. *Sigma per gene.*  :func:`fitness` takes sigma as the paper defines it (the
   standard deviation of an isotropic Gaussian, Euclidean distance), but
   :class:`InteractiveGA` reads the paper's 0.1 per gene, i.e. Euclidean
   ``0.1 * sqrt(D)``.  With the literal 0.1 a rating reaches almost no other
   individual (1000 uniform 8-D genomes hold on average 0.01 within 0.1 of
   a point), so a negative rating teaches nothing: with the harsh user the
   literal algorithm reached 0.15 for 8 of 20 targets, ranked selection with
   the literal sigma for 20 of 20 in a median of 13 ratings, with both
   changes in 8.5.  For the 21 style fields the literal sigma is worse still:
   M rounds to exactly 0.5 beyond an RMS distance of 0.19, which leaves the
   display in arbitrary order (1 of 10 random targets within 0.2 RMS in 25
   ratings, against 10 of 10 per gene).  ``sigma=0.1`` keeps the literal
   value.
4. *Display.*  Genomes within ``min_distance`` of one already rated are not
   shown again, so a click never rates a painting twice (no measurable
   effect on the simulated user, whose candidates are distinct anyway).

Tried and rejected: windowing the roulette (spinning on M minus the least
fitness) collapsed the population onto the first well-rated genome (median
7 ratings instead of 3 to reach 0.15); keeping the fittest 5 % unchanged
(elitism, as in §2.2.3's salience GA) showed the same unrated neighbours
again and again (16 of 20 targets instead of 20 of 20).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import PainterError, StyleError
from ..parameters import ParameterSet, parameters_of
from ..rng import check_random_state, check_seed
from ..style.parameters import Style

__all__ = [
    "ParameterSpace", "fitness", "select_display", "next_generation",
    "InteractiveGA", "Candidate", "Rating", "GenerationStats", "StaleCandidate",
    "has_converged", "SIGMA", "CONVERGENCE_WINDOW", "CONVERGENCE_THRESHOLD",
]

_FORMAT_VERSION = 1

#: Defaults of the stopping rule (:func:`has_converged`): generations in the
#: window, and the largest change of mean and best fitness counted as none.
CONVERGENCE_WINDOW = 5
CONVERGENCE_THRESHOLD = 0.02

#: Width of each rating's Gaussian in eq. 15 (seed 000: "sigma = 0.1 for
#: typical results"), in Euclidean genome units.
SIGMA = 0.1

# Style fields never evolved by default: the light direction changes how a
# painting is lit, not its style, and is the viewer's choice.
_STYLE_EXCLUDED = ("light_azimuth",)


class StaleCandidate(PainterError, ValueError):
    """A rating names a candidate that is not in the current generation.

    Raised when the candidate belongs to an earlier (or later) generation, as
    happens when two ratings of one generation race, or when the id is not a
    candidate id at all.
    """


# --------------------------------------------------------------------------
# parameter spaces
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class ParameterSpace:
    """A map between genomes, shape ``(D,)`` float64 in [0, 1], and parameters.

    Build one with :meth:`for_painter` (or :meth:`segmentation`,
    :meth:`for_style`); the search only
    uses :attr:`names` (the genome's length and meaning), :meth:`encode` and
    :meth:`decode`.

    Attributes
    ----------
    kind : str
        Which painter the parameters belong to: ``'style'`` (the layered
        painter), ``'segmentation'``, or another registered painter's name.
    names : tuple of str
        Parameter names, one per gene.
    low, high : tuple of float
        Parameter values at gene 0 and gene 1 (linear in between).
    integer : tuple of bool
        Whether each parameter is rounded to an integer on decode.
    bounds : tuple of (float, float)
        Valid range of each parameter; decoded values are clipped to it.
    base : ParameterSet or None
        The parameters supplying every field not evolved (None for the
        segmentation space, which evolves all eight).
    """

    kind: str
    names: tuple
    low: tuple
    high: tuple
    integer: tuple
    bounds: tuple
    base: Style | None = None

    # ------------------------------------------------------ constructors
    @classmethod
    def segmentation(cls):
        """The eight parameters p1..p8 of seed 000 §3.1, each in [0, 1].

        The mapping is the identity: gene i is parameter p(i+1).

        Returns
        -------
        ParameterSpace
            With ``names == painter.painters.segmentation.PARAMETER_NAMES``, the fields of
            :class:`~painter.painters.segmentation.SegmentationParams`.
        """
        from ..painters.segmentation.painter import PARAMETER_NAMES

        d = len(PARAMETER_NAMES)
        return cls(kind="segmentation", names=PARAMETER_NAMES,
                   low=(0.0,) * d, high=(1.0,) * d, integer=(False,) * d,
                   bounds=((0.0, 1.0),) * d)

    @classmethod
    def for_style(cls, base, *, names=None):
        """Fields of a :class:`~painter.style.parameters.Style`, over their ``ga_range``.

        Parameters
        ----------
        base : Style
            The style to start from (typically a preset's); it supplies the
            fields that are not evolved, and its own values are always
            representable (see Notes).
        names : sequence of str, optional
            Fields to evolve.  Default: every field whose ``ga_range`` has
            ``lo < hi``, except ``light_azimuth``, in declaration order.

        Returns
        -------
        ParameterSpace
            Whose :meth:`decode` returns a valid :class:`Style`.

        Raises
        ------
        StyleError
            If ``base`` is not a Style, or a name is unknown, repeated, or
            has an empty search range.

        Notes
        -----
        Gene ``g`` maps to ``lo + g * (hi - lo)``, where ``[lo, hi]`` is the
        field's ``ga_range`` widened to contain ``base``'s value (several
        presets lie outside the declared ranges, e.g. van-gogh's
        ``threshold = 0``); integer fields are rounded and every value is
        clipped to the field's valid ``range`` on decode.
        """
        if not isinstance(base, Style):
            raise StyleError(f"base must be a Style, got {type(base).__name__}")
        return cls._over(Style, base, names, kind="style", excluded=_STYLE_EXCLUDED)

    @classmethod
    def for_painter(cls, painter, *, base=None, names=None):
        """The space of a registered painter's parameters, over their GA ranges.

        Parameters
        ----------
        painter : str or PainterSpec
            A painter of :mod:`painter.painters.registry`.
        base : ParameterSet, optional
            Its parameters to start from (a preset's); default its defaults.
        names : sequence of str, optional
            Parameters to evolve; default every one with a search range.

        Returns
        -------
        ParameterSpace
            ``segmentation()`` and ``for_style()`` for the two painters whose
            sessions predate the registry (their stored form is unchanged);
            for any other painter, a space whose :meth:`decode` returns an
            instance of the painter's parameter class.
        """
        from ..painters.registry import get_painter

        spec = get_painter(painter)
        base = spec.make_params(base)
        if spec.name == "layered":
            return cls.for_style(base, names=names)
        if spec.name == "segmentation" and names is None and base == spec.params():
            return cls.segmentation()
        return cls._over(spec.params, base, names, kind=spec.name)

    @classmethod
    def _over(cls, params_cls, base, names, *, kind, excluded=()):
        meta = {p.name: p for p in parameters_of(params_cls)}
        if names is None:
            names = tuple(n for n, p in meta.items()
                          if p.ga_min < p.ga_max and n not in excluded)
        else:
            if isinstance(names, str):
                raise StyleError(f"names must be a sequence of field names, got {names!r}")
            names = tuple(names)
            if not names:
                raise StyleError("names must name at least one parameter")
        low, high, integer, bounds = [], [], [], []
        for name in names:
            if name not in meta:
                raise StyleError(f"unknown {params_cls.kind} {name!r}", field=name)
            if names.count(name) > 1:
                raise StyleError(f"{params_cls.kind} {name!r} is named twice", field=name)
            p = meta[name]
            value = getattr(base, name)
            lo = min(float(p.ga_min), float(value))
            hi = max(float(p.ga_max), float(value))
            if not lo < hi:
                raise StyleError(f"{params_cls.kind} {name!r} has an empty search range "
                                 f"[{lo}, {hi}]", field=name)
            low.append(lo)
            high.append(hi)
            integer.append(bool(p.integer))
            bounds.append((float(p.min), float(p.max)))
        return cls(kind=kind, names=names, low=tuple(low), high=tuple(high),
                   integer=tuple(integer), bounds=tuple(bounds), base=base)

    # ------------------------------------------------------------- API
    @property
    def dim(self):
        """Number of genes ``D``."""
        return len(self.names)

    def decode(self, genome):
        """Map a genome to parameters.

        Parameters
        ----------
        genome : (D,) array_like of float
            Finite values; values outside [0, 1] are clipped.

        Returns
        -------
        dict or Style
            ``{name: float}`` for the segmentation space; a valid
            :class:`Style` (``base.replace(...)``) for a style space, after
            rounding integer fields, clipping to each field's range and
            projecting onto the style's joint constraints (``min_length`` is
            lowered to ``max_length``; ``layers`` is lowered until the finest
            brush radius is at least 0.5 px).

        Raises
        ------
        ValueError
            If the genome has the wrong length or non-finite values.
        """
        g = self._check_genome(genome)
        raw = np.asarray(self.low) + g * (np.asarray(self.high) - np.asarray(self.low))
        values = {}
        for name, v, is_int, (lo, hi) in zip(self.names, raw.tolist(), self.integer,
                                             self.bounds):
            v = min(max(v, lo), hi)
            values[name] = int(round(v)) if is_int else float(v)
        if self.base is None:          # the full segmentation space: plain values
            return values
        if self.kind == "style":
            return self.base.replace(**self._repair(values))
        return self.base.replace(**values)

    def encode(self, params):
        """Map parameters to a genome.

        Parameters
        ----------
        params : dict or Style
            For the segmentation space, a dict with every name.  For a style
            space, a Style or a dict of style fields (fields of ``names``
            that it omits take ``base``'s values).

        Returns
        -------
        (D,) ndarray of float64
            In [0, 1]; values outside the mapped range are clipped.

        Raises
        ------
        ValueError
            If a parameter is missing, unknown or not a finite number.
        """
        if isinstance(params, ParameterSet):
            params = params.to_dict()
        if not isinstance(params, dict):
            raise ValueError(f"parameters must be a dict or a Style, got "
                             f"{type(params).__name__}")
        if self.base is not None:
            known = set(self.base.to_dict())
            unknown = sorted(set(params) - known)
            if unknown:
                raise StyleError(f"unknown {self.base.kind} {unknown[0]!r}",
                                 field=unknown[0])
            params = {**self.base.to_dict(), **params}
        else:
            unknown = sorted(set(params) - set(self.names))
            if unknown:
                raise ValueError(f"unknown parameter {unknown[0]!r}; expected "
                                 f"{', '.join(self.names)}")
        out = np.empty(self.dim, dtype=np.float64)
        for i, name in enumerate(self.names):
            if name not in params:
                raise ValueError(f"parameter {name!r} is missing")
            v = params[name]
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"parameter {name!r} must be a finite number, got {v!r}")
            out[i] = (float(v) - self.low[i]) / (self.high[i] - self.low[i])
        return np.clip(out, 0.0, 1.0)

    def seed_population(self, rng, size, *, around=None, spread=0.15):
        """Draw a starting population.

        Parameters
        ----------
        rng : int, numpy.random.Generator or None
            Random source (see :func:`painter.rng.check_random_state`).
        size : int
            Number of individuals ``P`` (>= 1).
        around : (D,) array_like, optional
            Centre of a Gaussian cloud (e.g. ``space.encode(preset.style)``).
            Without it, genomes are uniform in [0, 1]^D.
        spread : float
            Standard deviation of the cloud per gene.

        Returns
        -------
        (P, D) ndarray of float64
            In [0, 1].
        """
        size = _check_count(size, "size")
        rng = check_random_state(rng)
        if around is None:
            return rng.random((size, self.dim))
        centre = self._check_genome(around)
        _check_real(spread, "spread")
        cloud = centre + spread * rng.standard_normal((size, self.dim))
        return np.clip(cloud, 0.0, 1.0)

    def to_dict(self):
        """JSON-compatible description, inverse of :meth:`from_dict`."""
        if self.base is None:
            return {"kind": "segmentation"}
        return {"kind": self.kind, "base": self.base.to_dict(), "names": list(self.names)}

    @classmethod
    def from_dict(cls, data):
        """Rebuild a space from :meth:`to_dict`'s output.

        Raises
        ------
        ValueError
            If ``data`` does not describe a space.
        """
        if not isinstance(data, dict) or not isinstance(data.get("kind"), str):
            raise ValueError(f"not a parameter space description: {data!r}")
        if data["kind"] == "segmentation" and "base" not in data:
            return cls.segmentation()
        if data["kind"] == "style":
            return cls.for_style(Style.from_dict(data["base"]), names=data["names"])
        from ..painters.registry import get_painter

        try:
            spec = get_painter(data["kind"])
            return cls._over(spec.params, spec.params.from_dict(data["base"]),
                             data["names"], kind=spec.name)
        except (KeyError, StyleError) as exc:
            raise ValueError(f"not a parameter space description: {exc}") from None

    # --------------------------------------------------------- helpers
    def _check_genome(self, genome):
        g = np.asarray(genome, dtype=np.float64)
        if g.shape != (self.dim,):
            raise ValueError(f"a genome of this space has shape ({self.dim},), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError(f"a genome must be finite, got {g.tolist()}")
        return np.clip(g, 0.0, 1.0)

    def _repair(self, values):
        """Project decoded style values onto the Style's joint constraints."""
        base = self.base
        get = lambda n: values.get(n, getattr(base, n))  # noqa: E731
        if get("min_length") > get("max_length"):
            if "min_length" in values:
                values["min_length"] = get("max_length")
            else:
                values["max_length"] = get("min_length")
        size, layers = get("stroke_size"), get("layers")
        if size / 2 ** layers < 0.5:
            if "layers" in values:
                values["layers"] = max(1, int(math.floor(math.log2(2.0 * size))))
                layers = values["layers"]
            if size / 2 ** layers < 0.5:
                values["stroke_size"] = 0.5 * 2 ** layers
        return values


# --------------------------------------------------------------------------
# the model, display and breeding
# --------------------------------------------------------------------------
def fitness(population, rated, scores, *, sigma=SIGMA):
    """Fitness of every individual under the user model M of eq. 15.

    ``M(p) = 0.5 + 1/(2N) * sum_i U(q_i) * G(p, q_i, sigma)`` with
    ``G(p, q, sigma) = exp(-|p - q|^2 / (2 sigma^2))`` (peak 1, Euclidean
    distance over all genes), and ``M = 0.5`` when there are no ratings.

    The extracted text of seed 000 writes ``U(q) = [-1, 1]`` for ``U(q) in
    [-1, 1]`` and ``R^8 in [0, 1]`` for ``[0, 1]^8``; the equation itself is
    intact.  It calls G "a Gaussian distribution" whose integral over the
    unit cube is "approximated by unity", but also calls M a normalised
    score; a normalised density of sigma 0.1 in 8-D peaks near 6.4e4, so we
    use the unnormalised Gaussian, for which M lies in [0, 1].

    Parameters
    ----------
    population : (P, D) array_like of float
        Genomes to evaluate.
    rated : (N, D) array_like of float
        Genomes the user rated (N may be 0).
    scores : (N,) array_like of float
        The user's scores U, in [-1, 1].
    sigma : float
        Width of each rating's Gaussian, > 0.

    Returns
    -------
    (P,) ndarray of float64
        In [0, 1].

    Examples
    --------
    >>> fitness([[0.5, 0.5]], [[0.5, 0.5]], [1.0])
    array([1.])
    """
    pop = np.asarray(population, dtype=np.float64)
    if pop.ndim != 2:
        raise ValueError(f"population must have shape (P, D), got {pop.shape}")
    q = np.asarray(rated, dtype=np.float64).reshape(-1, pop.shape[1]) if np.size(rated) \
        else np.empty((0, pop.shape[1]))
    u = np.asarray(scores, dtype=np.float64).reshape(-1)
    if q.shape[0] != u.shape[0]:
        raise ValueError(f"{q.shape[0]} rated genomes but {u.shape[0]} scores")
    if not (isinstance(sigma, numbers.Real) and math.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma must be a finite number > 0, got {sigma!r}")
    n = q.shape[0]
    if n == 0:
        return np.full(pop.shape[0], 0.5)
    d2 = ((pop[:, None, :] - q[None, :, :]) ** 2).sum(axis=2)
    g = np.exp(-d2 / (2.0 * sigma * sigma))
    return 0.5 + (g @ u) / (2.0 * n)


def select_display(population, fitness, *, k=9, min_distance=0.05, exclude=None):
    """Indices of the ``k`` fittest individuals, kept visibly different.

    Greedy: walk the population from fittest to least fit (ties in index
    order), take an individual unless it lies within ``min_distance`` of one
    already taken (or of an ``exclude`` genome).  If fewer than ``k`` can be
    taken, the distance is halved and the walk resumes, down to requiring
    only that genomes differ; if the population has fewer than ``k``
    distinct genomes left, the fittest remaining individuals fill the rest.

    Parameters
    ----------
    population : (P, D) array_like of float
        Genomes, P >= k.
    fitness : (P,) array_like of float
        Their fitness.
    k : int
        Number of individuals to show.
    min_distance : float
        Smallest per-gene RMS distance ``sqrt(mean((a - b)^2))`` between two
        shown genomes, >= 0.
    exclude : (M, D) array_like of float, optional
        Genomes not to show again, nor anything within ``min_distance`` of
        them (e.g. those already rated); relaxed like ``min_distance``.

    Returns
    -------
    (k,) ndarray of int64
        Indices into ``population``, fittest first.
    """
    pop = np.asarray(population, dtype=np.float64)
    fit = np.asarray(fitness, dtype=np.float64)
    if pop.ndim != 2 or fit.shape != (pop.shape[0],):
        raise ValueError(f"population (P, D) and fitness (P,) do not match: "
                         f"{pop.shape} and {fit.shape}")
    k = _check_count(k, "k")
    if k > pop.shape[0]:
        raise ValueError(f"cannot show k={k} of a population of {pop.shape[0]}")
    _check_real(min_distance, "min_distance")
    p, d = pop.shape
    order = np.argsort(-fit, kind="stable")
    ranked = pop[order]
    blockers = [] if exclude is None else list(
        np.asarray(exclude, dtype=np.float64).reshape(-1, d))
    taken = []                                    # positions in `ranked`
    free = np.ones(p, dtype=bool)
    dist = float(min_distance)
    while len(taken) < k:
        # mask everything too close to a blocker or to what is taken
        limit = d * dist * dist                   # squared Euclidean threshold
        anchors = blockers + [ranked[t] for t in taken]
        if anchors:
            a = np.asarray(anchors)
            d2 = ((ranked[:, None, :] - a[None, :, :]) ** 2).sum(axis=2)
            near = (d2 <= limit) if dist > 0 else (d2 == 0)
            free &= ~near.any(axis=1)
        while len(taken) < k and free.any():
            t = int(np.argmax(free))              # fittest free individual
            taken.append(t)
            d2 = ((ranked - ranked[t]) ** 2).sum(axis=1)
            free &= ~((d2 <= limit) if dist > 0 else (d2 == 0))
        if len(taken) >= k:
            break
        if dist == 0.0:
            rest = np.setdiff1d(np.arange(p), taken, assume_unique=True)
            taken.extend(rest[:k - len(taken)].tolist())
            break
        dist = dist / 2 if dist > 1e-6 else 0.0
        free = np.ones(p, dtype=bool)
        free[taken] = False
    return order[np.sort(np.asarray(taken[:k], dtype=np.int64))].astype(np.int64)


def next_generation(population, fitness, *, rng, mutation_sd=0.1, selection="fitness",
                    pressure=1.5):
    """Breed a new population of the same size (seed 000 §3.2).

    Each child has two parents drawn with replacement by roulette wheel,
    biased toward fitter individuals; each gene comes from either parent
    with probability 0.5 (uniform crossover); every gene then gets a normal
    variate of sd ``mutation_sd`` added, and the result is clipped to
    [0, 1].

    Parameters
    ----------
    population : (P, D) array_like of float
        Current genomes in [0, 1].
    fitness : (P,) array_like of float
        Their fitness, finite and >= 0 (M lies in [0, 1]).
    rng : int, numpy.random.Generator or None
        Random source (see :func:`painter.rng.check_random_state`); the draws
        are made in a fixed order, so equal inputs and equal generator states
        give equal outputs.
    mutation_sd : float
        Standard deviation of the mutation, >= 0 (seed 000: 0.1).
    selection : {'fitness', 'rank'}
        What the roulette wheel is spun on.  ``'fitness'``: the fitness
        itself (fitness-proportionate, the paper's literal reading; uniform
        when all fitness is zero).  ``'rank'``: linear ranking, weight
        ``(2 - pressure) + 2 (pressure - 1) r / (P - 1)`` for the
        individual of rank ``r`` (0 = least fit; tied individuals share
        their mean rank, so equal fitness gives equal chances).
    pressure : float
        For ``'rank'``: expected number of children of the fittest
        individual per child of an average one, in [1, 2].

    Returns
    -------
    (P, D) ndarray of float64
        The new population, in [0, 1].

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> next_generation(np.full((4, 2), 0.5), np.ones(4), rng=rng, mutation_sd=0).tolist()
    [[0.5, 0.5], [0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]
    """
    pop = np.asarray(population, dtype=np.float64)
    fit = np.asarray(fitness, dtype=np.float64)
    if pop.ndim != 2 or fit.shape != (pop.shape[0],):
        raise ValueError(f"population (P, D) and fitness (P,) do not match: "
                         f"{pop.shape} and {fit.shape}")
    if not (np.all(np.isfinite(fit)) and np.all(fit >= 0)):
        raise ValueError("fitness must be finite and >= 0")
    _check_real(mutation_sd, "mutation_sd")
    rng = check_random_state(rng)
    p, d = pop.shape
    if selection == "fitness":
        weights = fit
    elif selection == "rank":
        _check_real(pressure, "pressure")
        if not 1.0 <= pressure <= 2.0:
            raise ValueError(f"pressure must lie in [1, 2], got {pressure!r}")
        weights = (2.0 - pressure) + 2.0 * (pressure - 1.0) * _mean_ranks(fit) / max(p - 1, 1)
    else:
        raise ValueError(f"selection must be 'fitness' or 'rank', got {selection!r}")
    cdf = np.cumsum(weights)
    if cdf[-1] > 0:
        draws = rng.random((2, p)) * cdf[-1]
        parents = np.minimum(np.searchsorted(cdf, draws, side="right"), p - 1)
    else:
        parents = rng.integers(0, p, size=(2, p))
    from_first = rng.random((p, d)) < 0.5
    children = np.where(from_first, pop[parents[0]], pop[parents[1]])
    children += rng.normal(0.0, float(mutation_sd), size=(p, d))
    return np.clip(children, 0.0, 1.0, out=children)


def _mean_ranks(values):
    """Ranks 0..P-1 of ``values`` (ascending), ties sharing their mean rank."""
    _, inverse, counts = np.unique(values, return_inverse=True, return_counts=True)
    first = np.cumsum(counts) - counts
    return (first + (counts - 1) / 2.0)[inverse.reshape(-1)]


# --------------------------------------------------------------------------
# a session
# --------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Candidate:
    """One of the genomes shown to the user.

    Attributes
    ----------
    id : str
        ``f"g{generation}c{index}"``, stable for the session.
    genome : (D,) ndarray of float64
        Read-only.
    fitness : float
        Its fitness under the model when it was shown.
    """

    id: str
    genome: np.ndarray
    fitness: float

    def to_dict(self):
        return {"id": self.id, "genome": self.genome.tolist(), "fitness": self.fitness}


@dataclass(frozen=True, eq=False)
class Rating:
    """A user's rating: which candidate, its genome, the score, the generation."""

    candidate_id: str
    genome: np.ndarray
    score: float
    generation: int

    def to_dict(self):
        return {"candidate_id": self.candidate_id, "genome": self.genome.tolist(),
                "score": self.score, "generation": self.generation}


@dataclass(frozen=True)
class GenerationStats:
    """Population statistics of one generation (like seed 000 Fig. 10).

    Attributes
    ----------
    generation : int
    mean, best : float
        Mean and largest fitness of the population under the model at the
        time the generation was bred.
    diversity : float
        Standard deviation of that fitness over the population.
    spread : float
        Mean over genes of the population's standard deviation (genome
        spread; 0.29 for a uniform population).
    """

    generation: int
    mean: float
    best: float
    diversity: float
    spread: float

    def to_dict(self):
        return {"generation": self.generation, "mean": self.mean, "best": self.best,
                "diversity": self.diversity, "spread": self.spread}


@dataclass
class _Generation:
    population: np.ndarray        # (P, D) float64
    shown: np.ndarray             # (k,) int64 indices into population
    fitness: np.ndarray           # (k,) fitness of the shown individuals
    stats: GenerationStats


class InteractiveGA:
    """An interactive genetic search session (seed 000 §3.2).

    Generation 0 is a random population (or a cloud around ``around``); the
    user sees :attr:`candidates`, rates one with :meth:`rate`, and the next
    generation is bred under the updated model.  Everything is determined by
    the session seed and the sequence of ratings: generation ``g`` is bred
    with ``numpy.random.default_rng(SeedSequence([seed, g]))``.

    Parameters
    ----------
    space : ParameterSpace
        What the genomes mean.
    seed : int
        Session seed, >= 0 (a :class:`~painter.errors.SeedError` otherwise).
    population_size : int
        Individuals per generation (seed 000: 1000).
    around : (D,) array_like, or dict or Style, optional
        Seed the population as a Gaussian cloud around this genome (or
        parameters, encoded with ``space``); the centre itself is
        individual 0, so it is among the first candidates.  Default:
        uniform random.
    spread : float
        Per-gene sd of that cloud.
    sigma : float, optional
        Width of each rating's Gaussian in the model, Euclidean (see
        :func:`fitness`).  Default ``0.1 * sqrt(D)``: the paper's 0.1 read
        per gene (see the module docstring); pass 0.1 for the literal value.
    display_size : int
        Candidates per generation (seed 000: 9).
    min_distance : float
        Smallest per-gene RMS distance between two candidates, and between
        a candidate and a rated genome.
    mutation_sd : float
        Mutation sd (seed 000: 0.1).
    selection : {'rank', 'fitness'}
        Roulette on linear ranks of M (default) or on M itself (the paper's
        literal reading); see :func:`next_generation` and the module
        docstring.
    pressure : float
        Ranking pressure, in [1, 2].

    Notes
    -----
    State: :meth:`to_dict` stores the seed, the options and the rating
    history (each rating with the genome it rated), plus the current
    generation's candidates for checking; the populations are *not* stored
    but regenerated by :meth:`from_dict`, which replays the ratings (a few
    ms per generation) and fails if the replay does not reproduce the stored
    genomes.

    The defaults differ from the paper in the ways listed in the module
    docstring.  With them, a simulated user (rating, each generation, the
    candidate it feels most strongly about, with a score falling linearly
    with distance to a hidden target) is shown a candidate within 0.15
    per-gene RMS of the target after a median of 3 ratings (20 of 20 random
    8-D targets within 25), and within 0.10 after a median of 8.
    """

    def __init__(self, space, *, seed, population_size=1000, around=None, spread=0.15,
                 sigma=None, display_size=9, min_distance=0.05, mutation_sd=0.1,
                 selection="rank", pressure=1.5):
        if not isinstance(space, ParameterSpace):
            raise ValueError(f"space must be a ParameterSpace, got {type(space).__name__}")
        self._space = space
        self._seed = check_seed(seed)
        self._size = _check_count(population_size, "population_size")
        self._display = _check_count(display_size, "display_size")
        if self._display > self._size:
            raise ValueError(f"display_size {display_size} exceeds population_size "
                             f"{population_size}")
        if isinstance(around, (dict, Style)):
            around = space.encode(around)
        self._around = None if around is None else space._check_genome(around)
        if sigma is None:
            sigma = SIGMA * math.sqrt(space.dim)
        for name, value in (("spread", spread), ("sigma", sigma),
                            ("min_distance", min_distance), ("mutation_sd", mutation_sd)):
            if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                    or not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if sigma == 0:
            raise ValueError("sigma must be > 0, got 0")
        if selection not in ("rank", "fitness"):
            raise ValueError(f"selection must be 'rank' or 'fitness', got {selection!r}")
        if not (_check_real(pressure, "pressure") and 1.0 <= pressure <= 2.0):
            raise ValueError(f"pressure must lie in [1, 2], got {pressure!r}")
        self._selection = selection
        self._pressure = float(pressure)
        self._spread = float(spread)
        self._sigma = float(sigma)
        self._min_distance = float(min_distance)
        self._mutation_sd = float(mutation_sd)
        self._ratings = []
        self._generations = [self._first_generation()]

    # ------------------------------------------------------------ state
    @property
    def space(self):
        """The :class:`ParameterSpace` searched."""
        return self._space

    @property
    def seed(self):
        """The session seed."""
        return self._seed

    @property
    def generation(self):
        """Number of the current generation (0 before the first rating)."""
        return len(self._generations) - 1

    @property
    def population(self):
        """The current population, (P, D) float64 (a copy)."""
        return self._generations[-1].population.copy()

    @property
    def candidates(self):
        """The current generation's candidates, fittest first.

        Returns
        -------
        tuple of Candidate
            ``display_size`` of them, ids ``f"g{generation}c{i}"``.
        """
        gen = self._generations[-1]
        g = self.generation
        return tuple(
            Candidate(id=f"g{g}c{i}", genome=_frozen(gen.population[j]),
                      fitness=float(f))
            for i, (j, f) in enumerate(zip(gen.shown.tolist(), gen.fitness.tolist())))

    @property
    def ratings(self):
        """Every rating so far, oldest first (tuple of :class:`Rating`)."""
        return tuple(self._ratings)

    @property
    def fitness_history(self):
        """Statistics per generation, oldest first (tuple of :class:`GenerationStats`)."""
        return tuple(gen.stats for gen in self._generations)

    def model(self, genomes):
        """Fitness of ``genomes``, (M, D), under the current ratings; (M,) float64."""
        genomes = np.atleast_2d(np.asarray(genomes, dtype=np.float64))
        if genomes.ndim != 2 or genomes.shape[1] != self._space.dim:
            raise ValueError(f"genomes must have shape (M, {self._space.dim}), "
                             f"got {genomes.shape}")
        rated, scores = self._rated()
        return fitness(genomes, rated, scores, sigma=self._sigma)

    # ---------------------------------------------------------- actions
    def rate(self, candidate_id, score):
        """Record the user's score for a current candidate and evolve.

        Parameters
        ----------
        candidate_id : str
            Id of one of :attr:`candidates`.
        score : float
            The user's rating, finite, in [-1, 1].

        Returns
        -------
        tuple of Candidate
            The new generation's candidates.

        Raises
        ------
        ValueError
            If ``score`` is not a finite number in [-1, 1].
        StaleCandidate
            If ``candidate_id`` is not a candidate of the current generation.
        """
        if isinstance(score, bool) or not isinstance(score, numbers.Real) \
                or not math.isfinite(score) or not -1.0 <= score <= 1.0:
            raise ValueError(f"score must be a finite number in [-1, 1], got {score!r}")
        genome = self._lookup(candidate_id)
        self._ratings.append(Rating(candidate_id=candidate_id, genome=_frozen(genome),
                                    score=float(score), generation=self.generation))
        self._generations.append(self._breed())
        return self.candidates

    def undo(self):
        """Revert the last rating, restoring the previous generation exactly.

        Returns
        -------
        tuple of Candidate
            The restored candidates.

        Raises
        ------
        ValueError
            If nothing has been rated.
        """
        if not self._ratings:
            raise ValueError("there is no rating to undo")
        self._ratings.pop()
        self._generations.pop()
        return self.candidates

    def best(self):
        """The genome the model rates highest, (D,) float64.

        Searched over the current population and every rated genome.
        """
        pool = self._generations[-1].population
        if self._ratings:
            pool = np.concatenate([np.stack([r.genome for r in self._ratings]), pool])
        return pool[int(np.argmax(self.model(pool)))].copy()

    def converged(self, window=CONVERGENCE_WINDOW, threshold=CONVERGENCE_THRESHOLD):
        """Whether the search has stopped improving (seed 000 §2.2.3, §3.2).

        True when, over the last ``window`` generations, both the mean and
        the best fitness of the population changed by less than
        ``threshold`` (range of each over the ``window + 1`` most recent
        generations).

        Parameters
        ----------
        window : int
            Generations in the sliding window, >= 1.
        threshold : float
            Largest change counted as no improvement.

        Returns
        -------
        bool
            False while fewer than ``window + 1`` generations exist.

        Notes
        -----
        The best fitness moves by a few hundredths from one generation to
        the next even late in a session (the model changes with each
        rating), so the threshold is set above that noise.  With the
        defaults, the simulated user of the tests (20 random 8-D targets)
        is told to stop after a median of 26 ratings (14 to 48 for 19 of
        them), when :meth:`best` lies a median 0.07 RMS from the target;
        seed 000 reports 20 to 25 iterations.
        """
        return has_converged(self.fitness_history, window=window, threshold=threshold)

    # ---------------------------------------------------- serialisation
    def to_dict(self):
        """JSON-compatible state; :meth:`from_dict` continues identically.

        Returns
        -------
        dict
            ``format``, ``space``, ``seed``, ``options``, ``ratings`` (each
            with the genome it rated), ``generation`` and ``candidates``.
            Populations are regenerated from the seed and the ratings.
        """
        return {
            "format": _FORMAT_VERSION,
            "space": self._space.to_dict(),
            "seed": self._seed,
            "options": {
                "population_size": self._size,
                "around": None if self._around is None else self._around.tolist(),
                "spread": self._spread, "sigma": self._sigma,
                "display_size": self._display, "min_distance": self._min_distance,
                "mutation_sd": self._mutation_sd, "selection": self._selection,
                "pressure": self._pressure,
            },
            "ratings": [r.to_dict() for r in self._ratings],
            "generation": self.generation,
            "candidates": [c.to_dict() for c in self.candidates],
        }

    @classmethod
    def from_dict(cls, data):
        """Rebuild a session from :meth:`to_dict` by replaying its ratings.

        Raises
        ------
        ValueError
            If ``data`` is malformed, or the replay does not reproduce the
            stored genomes (e.g. state written by an incompatible version).
        """
        if not isinstance(data, dict) or data.get("format") != _FORMAT_VERSION:
            raise ValueError(f"not an evolution state of format {_FORMAT_VERSION}")
        try:
            space = ParameterSpace.from_dict(data["space"])
            ga = cls(space, seed=data["seed"], **data["options"])
            ratings = list(data["ratings"])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"malformed evolution state: {exc}") from None
        for i, r in enumerate(ratings):
            try:
                cid, stored, score = r["candidate_id"], r["genome"], r["score"]
            except (KeyError, TypeError):
                raise ValueError(f"malformed rating {i}: {r!r}") from None
            try:
                genome = ga._lookup(cid)
            except StaleCandidate:
                raise ValueError(f"rating {i} ({cid!r}) does not replay") from None
            if not np.array_equal(genome, np.asarray(stored, dtype=np.float64)):
                raise ValueError(f"rating {i} ({cid!r}) does not replay: the genome differs")
            ga.rate(cid, score)
        if "generation" in data and data["generation"] != ga.generation:
            raise ValueError(f"state says generation {data['generation']}, replay gives "
                             f"{ga.generation}")
        if "candidates" in data:
            stored = [c["genome"] for c in data["candidates"]]
            if stored != [c.genome.tolist() for c in ga.candidates]:
                raise ValueError("the replayed candidates differ from the stored ones")
        return ga

    # ---------------------------------------------------------- helpers
    def _rng(self, generation):
        return np.random.default_rng(np.random.SeedSequence([self._seed, generation]))

    def _rated(self):
        if not self._ratings:
            return np.empty((0, self._space.dim)), np.empty(0)
        return (np.stack([r.genome for r in self._ratings]),
                np.array([r.score for r in self._ratings]))

    def _first_generation(self):
        pop = self._space.seed_population(self._rng(0), self._size, around=self._around,
                                          spread=self._spread)
        if self._around is not None:
            pop[0] = self._around
        return self._finish(pop, 0)

    def _breed(self):
        rated, scores = self._rated()
        current = self._generations[-1].population
        fit = fitness(current, rated, scores, sigma=self._sigma)
        pop = next_generation(current, fit, rng=self._rng(self.generation + 1),
                              mutation_sd=self._mutation_sd, selection=self._selection,
                              pressure=self._pressure)
        return self._finish(pop, self.generation + 1)

    def _finish(self, pop, generation):
        rated, scores = self._rated()
        fit = fitness(pop, rated, scores, sigma=self._sigma)
        shown = select_display(pop, fit, k=self._display, min_distance=self._min_distance,
                               exclude=rated if len(rated) else None)
        stats = GenerationStats(generation=generation, mean=float(fit.mean()),
                                best=float(fit.max()), diversity=float(fit.std()),
                                spread=float(pop.std(axis=0).mean()))
        return _Generation(population=pop, shown=shown, fitness=fit[shown], stats=stats)

    def _lookup(self, candidate_id):
        ids = [f"g{self.generation}c{i}" for i in range(self._display)]
        if candidate_id not in ids:
            raise StaleCandidate(
                f"candidate {candidate_id!r} is not in the current generation "
                f"{self.generation} (candidates g{self.generation}c0..c{self._display - 1})")
        gen = self._generations[-1]
        return gen.population[gen.shown[ids.index(candidate_id)]]


def has_converged(history, *, window=CONVERGENCE_WINDOW, threshold=CONVERGENCE_THRESHOLD):
    """The stopping rule of :meth:`InteractiveGA.converged`, on fitness statistics.

    Parameters
    ----------
    history : sequence of GenerationStats or of mappings
        One entry per generation, oldest first, each with ``mean`` and
        ``best`` (:attr:`InteractiveGA.fitness_history`, or their
        ``to_dict()`` as a server stores them).
    window : int
        Generations in the sliding window, >= 1.
    threshold : float
        Largest change counted as no improvement.

    Returns
    -------
    bool
        True when both the mean and the best fitness ranged over less than
        ``threshold`` in the ``window + 1`` most recent generations; False
        while fewer exist.
    """
    window = _check_count(window, "window")
    if len(history) < window + 1:
        return False
    recent = [(h["mean"], h["best"]) if isinstance(h, Mapping) else (h.mean, h.best)
              for h in history[-window - 1:]]
    means = [m for m, _ in recent]
    bests = [b for _, b in recent]
    return (max(means) - min(means) < threshold) and (max(bests) - min(bests) < threshold)


def _frozen(genome):
    out = np.array(genome, dtype=np.float64)
    out.flags.writeable = False
    return out


def _check_real(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return float(value)


def _check_count(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)
