"""An interactive search session: :class:`InteractiveGA` and what it hands out.

A session shows candidates, takes the user's ratings and breeds the next
generation with :mod:`painter.search.operators` over a
:class:`~painter.search.spaces.ParameterSpace`; its state is the seed and
the ratings, so :meth:`InteractiveGA.to_dict` / :meth:`InteractiveGA.from_dict`
continue it identically.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import PainterError
from ..parameters import ParameterSet
from ..rng import check_seed
from .checks import check_count, check_real
from .operators import (
    CONVERGENCE_THRESHOLD,
    CONVERGENCE_WINDOW,
    SIGMA,
    fitness,
    has_converged,
    next_generation,
    select_display,
)
from .preference import (
    ACQUISITIONS,
    NOISE_PRIOR,
    PreferenceModel,
    check_noise_prior,
    select_batch,
    upper_confidence_bound,
)
from .spaces import ParameterSpace

__all__ = ["InteractiveGA", "Candidate", "Rating", "GenerationStats", "StaleCandidate",
           "MODELS", "ACQUISITIONS"]

_FORMAT_VERSION = 2
#: Formats :meth:`InteractiveGA.from_dict` reads (1: sessions of eq. 15's model only).
_FORMATS = (1, 2)
#: The user models a session can search with: the Gaussian-process preference
#: model over every rating (:mod:`painter.search.preference`), or eq. 15's.
MODELS = ("gp", "eq15")
#: Of each ``gp`` generation: the share of fresh uniform genomes, and of genomes
#: drawn near the model's best guesses (at per-gene sds ``_LOCAL_SDS``).
_FRESH, _LOCAL = 0.1, 0.3
_LOCAL_SDS = (0.03, 0.06, 0.12)


class StaleCandidate(PainterError, ValueError):
    """A rating names a candidate that is not in the current generation.

    Raised when the candidate belongs to an earlier (or later) generation, as
    happens when two ratings of one generation race, or when the id is not a
    candidate id at all.
    """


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
    """A user's rating: which candidate (None for settings given literally, see
    :meth:`InteractiveGA.rate_genome`), its genome, the score, the generation."""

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
    """An interactive search session (seed 000 §3.2, with a choice of user model).

    Generation 0 is a random population (or a cloud around ``around``); the
    user sees :attr:`candidates`, rates one with :meth:`rate` (or several
    with :meth:`rate_many`, or settings typed literally with
    :meth:`rate_genome`), and the next generation is bred under the updated
    model.  Everything is determined by the session seed and the sequence of
    ratings: generation ``g`` is bred with
    ``numpy.random.default_rng(SeedSequence([seed, g]))``.

    Parameters
    ----------
    space : ParameterSpace
        What the genomes mean.
    seed : int
        Session seed, >= 0 (a :class:`~painter.errors.SeedError` otherwise).
    model : {'gp', 'eq15'}
        The user model.  ``'gp'`` (default): Gaussian-process regression of
        the scores over every rating (:class:`~painter.search.preference.PreferenceModel`);
        the population is bred on its acquisition and the candidates are
        chosen by :func:`~painter.search.preference.select_batch` (the best
        guess, then the most promising-or-uncertain, kept apart).
        ``'eq15'``: the paper's model M of eq. 15, bred on M and shown the
        fittest (:func:`~painter.search.operators.select_display`).
    population_size : int
        Individuals per generation (seed 000: 1000).
    around : (D,) array_like, or dict or ParameterSet (e.g. a Style), optional
        Seed the population as a Gaussian cloud around this genome (or
        parameters, encoded with ``space``); the centre itself is
        individual 0, so it is among the first candidates.  Default:
        uniform random.
    spread : float
        Per-gene sd of that cloud.
    sigma : float, optional
        ``'eq15'``: width of each rating's Gaussian, Euclidean (see
        :func:`~painter.search.operators.fitness`).  Default ``0.1 * sqrt(D)``:
        the paper's 0.1 read per gene (see :mod:`painter.search`); pass 0.1
        for the literal value.  Ignored by ``'gp'``, which fits its own scale.
    display_size : int
        Candidates per generation (seed 000: 9).
    min_distance : float, optional
        Smallest per-gene RMS distance between two candidates, and between
        a candidate and a rated genome.  Default 0.05 for ``'eq15'`` and
        0.08 for ``'gp'``.
    mutation_sd : float
        Mutation sd (seed 000: 0.1).
    selection : {'rank', 'fitness'}
        Roulette on linear ranks (default) or on the fitness itself (the
        paper's literal reading, ``'eq15'`` only); see
        :func:`~painter.search.operators.next_generation` and
        :mod:`painter.search`.
    pressure : float
        Ranking pressure, in [1, 2].
    acquisition : {'mixed', 'ucb', 'ei', 'ts'}
        ``'gp'``: how candidates after the best guess are chosen (see
        :func:`~painter.search.preference.select_batch`).
    beta : float
        ``'gp'``: exploration weight of the upper confidence bound, >= 0.
    noise_prior : (median, log_sd) or None
        ``'gp'``: the prior on how inconsistent the rater is (see
        :class:`~painter.search.preference.PreferenceModel`); default
        :data:`~painter.search.preference.NOISE_PRIOR`.  State written before
        this option replays with None, the model it was searched with.

    Notes
    -----
    State: :meth:`to_dict` stores the seed, the options and the rating
    history (each rating with the genome it rated), plus the current
    generation's candidates for checking; the populations are *not* stored
    but regenerated by :meth:`from_dict`, which replays the ratings and fails
    if the replay does not reproduce the stored genomes.

    The ``'gp'`` model's figures over the simulated users of
    :mod:`painter.search.simulated` are printed by ``bench/bench_evolve.py``.
    """

    def __init__(self, space, *, seed, model="gp", population_size=1000, around=None,
                 spread=0.15, sigma=None, display_size=9, min_distance=None, mutation_sd=0.1,
                 selection="rank", pressure=1.5, acquisition="mixed", beta=2.0,
                 noise_prior=NOISE_PRIOR):
        if not isinstance(space, ParameterSpace):
            raise ValueError(f"space must be a ParameterSpace, got {type(space).__name__}")
        if model not in MODELS:
            raise ValueError(f"model must be one of {', '.join(map(repr, MODELS))}, "
                             f"got {model!r}")
        if acquisition not in ACQUISITIONS:
            raise ValueError(f"acquisition must be one of {', '.join(map(repr, ACQUISITIONS))}"
                             f", got {acquisition!r}")
        self._space = space
        self._model = model
        self._seed = check_seed(seed)
        self._size = check_count(population_size, "population_size")
        self._display = check_count(display_size, "display_size")
        if self._display > self._size:
            raise ValueError(f"display_size {display_size} exceeds population_size "
                             f"{population_size}")
        if isinstance(around, (dict, ParameterSet)):
            around = space.encode(around)
        self._around = None if around is None else space._check_genome(around)
        if sigma is None:
            sigma = SIGMA * math.sqrt(space.dim)
        if min_distance is None:
            min_distance = 0.08 if model == "gp" else 0.05
        for name, value in (("spread", spread), ("sigma", sigma), ("beta", beta),
                            ("min_distance", min_distance), ("mutation_sd", mutation_sd)):
            check_real(value, name)
        if sigma == 0:
            raise ValueError("sigma must be > 0, got 0")
        if selection not in ("rank", "fitness"):
            raise ValueError(f"selection must be 'rank' or 'fitness', got {selection!r}")
        if not (check_real(pressure, "pressure") and 1.0 <= pressure <= 2.0):
            raise ValueError(f"pressure must lie in [1, 2], got {pressure!r}")
        self._selection = selection
        self._pressure = float(pressure)
        self._spread = float(spread)
        self._sigma = float(sigma)
        self._min_distance = float(min_distance)
        self._mutation_sd = float(mutation_sd)
        self._acquisition = acquisition
        self._beta = float(beta)
        self._noise_prior = check_noise_prior(noise_prior)
        self._ratings = []
        self._steps = []                  # ratings per generation step, for undo
        self._fitted = None               # (number of ratings, PreferenceModel)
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
    def model_name(self):
        """The user model searched with: ``'gp'`` or ``'eq15'``."""
        return self._model

    @property
    def options(self):
        """The session's options (everything but the space and seed), JSON-compatible."""
        return {
            "model": self._model, "population_size": self._size,
            "around": None if self._around is None else self._around.tolist(),
            "spread": self._spread, "sigma": self._sigma,
            "display_size": self._display, "min_distance": self._min_distance,
            "mutation_sd": self._mutation_sd, "selection": self._selection,
            "pressure": self._pressure, "acquisition": self._acquisition,
            "beta": self._beta, "noise_prior": self._noise_prior,
        }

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
        """The current generation's candidates, the model's favourite first.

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
        """Fitness of ``genomes``, (M, D), under the current ratings; (M,) float64 in [0, 1].

        For ``'eq15'`` eq. 15's M; for ``'gp'`` the posterior mean score
        mapped from [-1, 1] to [0, 1] (0.5: neutral).
        """
        genomes = np.atleast_2d(np.asarray(genomes, dtype=np.float64))
        if genomes.ndim != 2 or genomes.shape[1] != self._space.dim:
            raise ValueError(f"genomes must have shape (M, {self._space.dim}), "
                             f"got {genomes.shape}")
        if self._model == "gp":
            return _unit(self._preference().predict(genomes)[0])
        rated, scores = self._rated()
        return fitness(genomes, rated, scores, sigma=self._sigma)

    def preference(self):
        """The fitted :class:`~painter.search.preference.PreferenceModel` of every rating
        (whatever ``model`` the session breeds with, for comparison)."""
        return self._preference()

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
        return self.rate_many([(candidate_id, score)])

    def rate_genome(self, genome, score):
        """Rate settings that are not a candidate (an expert's, typed literally) and evolve.

        Parameters
        ----------
        genome : (D,) array_like, or dict or ParameterSet
            A genome of the space, or parameters (encoded with the space).
        score : float
            In [-1, 1].

        Returns
        -------
        tuple of Candidate
            The new generation's candidates.
        """
        return self.rate_many([(genome, score)])

    def rate_many(self, ratings):
        """Record several ratings of the current generation, then evolve once.

        Parameters
        ----------
        ratings : sequence of (key, score)
            ``key``: a current candidate's id, or a genome / parameters as
            :meth:`rate_genome` takes; each candidate at most once.

        Returns
        -------
        tuple of Candidate
            The new generation's candidates.

        Raises
        ------
        ValueError, StaleCandidate
            As :meth:`rate`; for an empty list or a candidate named twice.
            Nothing is recorded then.
        """
        items = list(ratings)
        if not items:
            raise ValueError("give at least one rating")
        new, seen = [], set()
        for item in items:
            try:
                key, score = item
            except (TypeError, ValueError):
                raise ValueError(f"a rating is a (candidate id or genome, score) pair, got "
                                 f"{item!r:.80}") from None
            score = _check_score(score)
            if isinstance(key, str):
                if key in seen:
                    raise ValueError(f"candidate {key!r} is rated twice")
                seen.add(key)
                genome, cid = self._lookup(key), key
            else:
                if isinstance(key, (dict, ParameterSet)):
                    key = self._space.encode(key)
                genome, cid = self._space._check_genome(key), None
            new.append(Rating(candidate_id=cid, genome=_frozen(genome), score=score,
                              generation=self.generation))
        self._ratings.extend(new)
        self._steps.append(len(new))
        self._generations.append(self._breed())
        return self.candidates

    def undo(self):
        """Revert the last step (its ratings), restoring the previous generation exactly.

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
        del self._ratings[len(self._ratings) - self._steps.pop():]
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
        generations).  For ``'gp'`` the statistics are those of the
        posterior mean; a rating that moves the user's favourite, or shows
        that a region is not yet known, moves them.  Over 8 random 8-D
        targets the lenient simulated user is told to stop after 15 to 20
        ratings, when :meth:`best` lies 0.02 to 0.05 RMS from the target, a
        harsh one after 17 to 28; a noisy one often never within 30 (its
        ratings keep moving the model), which is the honest answer.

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
        """
        return has_converged(self.fitness_history, window=window, threshold=threshold)

    # ---------------------------------------------------- serialisation
    def to_dict(self):
        """JSON-compatible state; :meth:`from_dict` continues identically.

        Returns
        -------
        dict
            ``format``, ``space``, ``seed``, ``options``, ``ratings`` (each
            with the genome it rated and its generation: ratings of one
            generation were one step), ``generation`` and ``candidates``.
            Populations are regenerated from the seed and the ratings.
        """
        return {
            "format": _FORMAT_VERSION,
            "space": self._space.to_dict(),
            "seed": self._seed,
            "options": self.options,
            "ratings": [r.to_dict() for r in self._ratings],
            "generation": self.generation,
            "candidates": [c.to_dict() for c in self.candidates],
        }

    @classmethod
    def from_dict(cls, data):
        """Rebuild a session from :meth:`to_dict` by replaying its ratings.

        State of format 1 (written before the ``model`` option) is a session
        of eq. 15's model and replays as one.

        Raises
        ------
        ValueError
            If ``data`` is malformed, or the replay does not reproduce the
            stored genomes (e.g. state written by an incompatible version).
        """
        if not isinstance(data, dict) or data.get("format") not in _FORMATS:
            raise ValueError(f"not an evolution state of format {_FORMAT_VERSION}")
        try:
            space = ParameterSpace.from_dict(data["space"])
            options = dict(data["options"])
            if data["format"] == 1:
                options["model"] = "eq15"
            # Searched before the noise prior existed: replay the model it was searched with.
            options.setdefault("noise_prior", None)
            ga = cls(space, seed=data["seed"], **options)
            ratings = list(data["ratings"])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"malformed evolution state: {exc}") from None
        step, step_generation = [], None
        for i, r in enumerate([*ratings, None]):
            if r is not None:
                try:
                    cid, stored, score, generation = (r["candidate_id"], r["genome"],
                                                      r["score"], r["generation"])
                except (KeyError, TypeError):
                    raise ValueError(f"malformed rating {i}: {r!r}") from None
            if step and (r is None or generation != step_generation):
                ga.rate_many(step)
                step = []
            if r is None:
                break
            step_generation = generation
            if generation != ga.generation:
                raise ValueError(f"rating {i} says generation {generation}, replay is at "
                                 f"{ga.generation}")
            if cid is None:
                step.append((stored, score))
                continue
            try:
                genome = ga._lookup(cid)
            except StaleCandidate:
                raise ValueError(f"rating {i} ({cid!r}) does not replay") from None
            if not np.array_equal(genome, np.asarray(stored, dtype=np.float64)):
                raise ValueError(f"rating {i} ({cid!r}) does not replay: the genome differs")
            step.append((cid, score))
        if "generation" in data and data["generation"] != ga.generation:
            raise ValueError(f"state says generation {data['generation']}, replay gives "
                             f"{ga.generation}")
        if "candidates" in data:
            stored = [c["genome"] for c in data["candidates"]]
            if stored != [c.genome.tolist() for c in ga.candidates]:
                raise ValueError("the replayed candidates differ from the stored ones")
        return ga

    # ---------------------------------------------------------- helpers
    def _rng(self, generation, *stream):
        return np.random.default_rng(np.random.SeedSequence([self._seed, generation, *stream]))

    def _rated(self):
        if not self._ratings:
            return np.empty((0, self._space.dim)), np.empty(0)
        return (np.stack([r.genome for r in self._ratings]),
                np.array([r.score for r in self._ratings]))

    def _preference(self):
        last = self._ratings[-1] if self._ratings else None
        if self._fitted is None or self._fitted[0] != len(self._ratings) \
                or self._fitted[1] is not last:
            rated, scores = self._rated()
            self._fitted = (len(self._ratings), last,
                            PreferenceModel(rated, scores, noise_prior=self._noise_prior))
        return self._fitted[2]

    def _first_generation(self):
        pop = self._space.seed_population(self._rng(0), self._size, around=self._around,
                                          spread=self._spread)
        if self._around is not None:
            pop[0] = self._around
        return self._finish(pop, 0)

    def _breed(self):
        current = self._generations[-1].population
        rng = self._rng(self.generation + 1)
        if self._model == "eq15":
            rated, scores = self._rated()
            fit = fitness(current, rated, scores, sigma=self._sigma)
            pop = next_generation(current, fit, rng=rng, mutation_sd=self._mutation_sd,
                                  selection=self._selection, pressure=self._pressure)
            return self._finish(pop, self.generation + 1)
        pref = self._preference()
        mean, sd = pref.predict(current)
        acq = upper_confidence_bound(mean, sd, beta=self._beta)
        pop = next_generation(current, acq - acq.min(), rng=rng, mutation_sd=self._mutation_sd,
                              selection=self._selection, pressure=self._pressure)
        # Fresh genomes keep the far corners reachable; genomes near the best guesses
        # (the rated and bred genomes of largest posterior mean) refine them.
        p, d = pop.shape
        n_fresh, n_local = int(round(_FRESH * p)), int(round(_LOCAL * p))
        pop[:n_fresh] = rng.random((n_fresh, d))
        rated, _ = self._rated()
        pool = np.concatenate([rated, current])
        pool_mean = np.concatenate([pref.predict(rated)[0], mean])
        top = pool[np.argsort(-pool_mean, kind="stable")[:3]]
        centres = top[rng.integers(0, len(top), n_local)]
        sds = np.asarray(_LOCAL_SDS)[rng.integers(0, len(_LOCAL_SDS), n_local)]
        local = centres + sds[:, None] * rng.standard_normal((n_local, d))
        pop[n_fresh:n_fresh + n_local] = np.clip(local, 0.0, 1.0)
        return self._finish(pop, self.generation + 1)

    def _finish(self, pop, generation):
        rated, scores = self._rated()
        exclude = rated if len(rated) else None
        if self._model == "gp":
            pref = self._preference()
            fit = _unit(pref.predict(pop)[0])
            shown = select_batch(pop, pref, k=self._display, acquisition=self._acquisition,
                                 beta=self._beta, min_distance=self._min_distance,
                                 exclude=exclude, rng=self._rng(generation, 1))
            best = float(fit.max())
            if len(rated):
                best = max(best, float(_unit(pref.predict(rated)[0]).max()))
        else:
            fit = fitness(pop, rated, scores, sigma=self._sigma)
            shown = select_display(pop, fit, k=self._display, min_distance=self._min_distance,
                                   exclude=exclude)
            best = float(fit.max())
        stats = GenerationStats(generation=generation, mean=float(fit.mean()),
                                best=best, diversity=float(fit.std()),
                                spread=float(pop.std(axis=0).mean()))
        return _Generation(population=pop, shown=shown, fitness=fit[shown], stats=stats)

    def _lookup(self, candidate_id):
        ids = [f"g{self.generation}c{i}" for i in range(self._display)]
        if candidate_id not in ids:
            raise StaleCandidate(
                f"candidate {candidate_id!r:.60} is not in the current generation "
                f"{self.generation} (candidates g{self.generation}c0..c{self._display - 1})")
        gen = self._generations[-1]
        return gen.population[gen.shown[ids.index(candidate_id)]]


def _check_score(score):
    if isinstance(score, bool) or not isinstance(score, numbers.Real) \
            or not math.isfinite(score) or not -1.0 <= score <= 1.0:
        raise ValueError(f"score must be a finite number in [-1, 1], got {score!r:.40}")
    return float(score)


def _unit(scores):
    """Scores in [-1, 1] as fitness in [0, 1]."""
    return np.clip(0.5 * (np.asarray(scores, dtype=np.float64) + 1.0), 0.0, 1.0)


def _frozen(genome):
    out = np.array(genome, dtype=np.float64)
    out.flags.writeable = False
    return out
