"""The genetic operators of the interactive search (seed 000 §3.2).

:func:`fitness` is the user model M of eq. 15, :func:`select_display` picks
the candidates shown, :func:`next_generation` breeds, and
:func:`has_converged` is the stopping rule.  They work on plain arrays of
genomes, shape ``(P, D)`` float64 in [0, 1]; :mod:`painter.search` explains
where they depart from the paper.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np

from ..rng import check_random_state
from .checks import check_count, check_real

__all__ = ["fitness", "select_display", "next_generation", "has_converged", "SIGMA",
           "CONVERGENCE_WINDOW", "CONVERGENCE_THRESHOLD"]

#: Defaults of the stopping rule (:func:`has_converged`): generations in the
#: window, and the largest change of mean and best fitness counted as none.
CONVERGENCE_WINDOW = 5
CONVERGENCE_THRESHOLD = 0.02

#: Width of each rating's Gaussian in eq. 15 (seed 000: "sigma = 0.1 for
#: typical results"), in Euclidean genome units.
SIGMA = 0.1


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
    pop, fit = _population_and_fitness(population, fitness)
    k = check_count(k, "k")
    if k > pop.shape[0]:
        raise ValueError(f"cannot show k={k} of a population of {pop.shape[0]}")
    check_real(min_distance, "min_distance")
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
    pop, fit = _population_and_fitness(population, fitness)
    if not (np.all(np.isfinite(fit)) and np.all(fit >= 0)):
        raise ValueError("fitness must be finite and >= 0")
    check_real(mutation_sd, "mutation_sd")
    rng = check_random_state(rng)
    p, d = pop.shape
    if selection == "fitness":
        weights = fit
    elif selection == "rank":
        check_real(pressure, "pressure")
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


def _population_and_fitness(population, fitness):
    """``(P, D)`` and ``(P,)`` float64 arrays of a population and its fitness."""
    pop = np.asarray(population, dtype=np.float64)
    fit = np.asarray(fitness, dtype=np.float64)
    if pop.ndim != 2 or fit.shape != (pop.shape[0],):
        raise ValueError(f"population (P, D) and fitness (P,) do not match: "
                         f"{pop.shape} and {fit.shape}")
    return pop, fit


def _mean_ranks(values):
    """Ranks 0..P-1 of ``values`` (ascending), ties sharing their mean rank."""
    _, inverse, counts = np.unique(values, return_inverse=True, return_counts=True)
    first = np.cumsum(counts) - counts
    return (first + (counts - 1) / 2.0)[inverse.reshape(-1)]


def has_converged(history, *, window=CONVERGENCE_WINDOW, threshold=CONVERGENCE_THRESHOLD):
    """:meth:`~painter.search.InteractiveGA.converged`'s stopping rule, on fitness statistics.

    Parameters
    ----------
    history : sequence of GenerationStats or of mappings
        One entry per generation, oldest first, each with ``mean`` and
        ``best`` (:attr:`~painter.search.InteractiveGA.fitness_history`, or their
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
    window = check_count(window, "window")
    if len(history) < window + 1:
        return False
    recent = [(h["mean"], h["best"]) if isinstance(h, Mapping) else (h.mean, h.best)
              for h in history[-window - 1:]]
    means = [m for m, _ in recent]
    bests = [b for _, b in recent]
    return (max(means) - min(means) < threshold) and (max(bests) - min(bests) < threshold)
