"""Interactive search over painting parameters (seed 000 §3.2).

A non-expert reaches the look they want by rating paintings instead of moving
sliders.  Each individual of a population is a *genome*: a vector of ``D``
normalised values in [0, 1].  The user rates one (or several) of the nine
candidates shown per generation on a continuous scale from -1 (red, bad)
through 0 (amber) to +1 (green, excellent); a *user model* learnt from the
ratings scores the population, the next generation is bred by biased
selection, uniform crossover and Gaussian mutation, and the model chooses the
nine to show.

Two user models (``InteractiveGA(model=...)``):

* ``'gp'`` (default): :class:`~painter.search.preference.PreferenceModel`, a
  Gaussian-process regression of the scores over the whole rating history
  (prior mean 0, the neutral middle of the scale; length scale, noise, signal
  and the weight of a quadratic trend chosen by marginal likelihood at every
  fit).  A negative rating lowers the model near the rated genome and, against
  the others, tells which way is better, so harsh users and users who only
  rate the worst candidate steer the search too; the noise term absorbs
  inconsistent raters.  The nine shown are its best guess, then alternately
  a Thompson draw and an upper confidence bound, each kept at least
  ``min_distance`` (0.08 per-gene RMS) from the others and from every rated
  genome (:func:`~painter.search.preference.select_batch`), so the grid stays
  varied; the population is bred on the confidence bound, with 10 % fresh
  uniform genomes and 30 % drawn near the best guesses.
* ``'eq15'``: the paper's model M of eq. 15, with the departures below;
  ``InteractiveGA(model='eq15', sigma=0.1, selection='fitness')`` is the
  paper's literal algorithm.

Measured with the simulated users of :mod:`painter.search.simulated`
(``bench/bench_evolve.py --targets 40 --seed 9001``: ratings until a candidate
within 0.15 per-gene RMS of the hidden target is shown, 40 random targets in
the segmentation painter's 8-D space, seeds not used while developing, cap 30,
a target not reached counts 31; median, quartiles, worst, targets reached):

=================  ===========================  ===========================
user               ``gp``                       ``eq15``
=================  ===========================  ===========================
lenient            7.5 (5-12), 17, 40 of 40     4 (3-5), 9, 40 of 40
harsh              7.5 (5-11), 25, 40 of 40     18 (8-31), >30, 27 of 40
noisy (sd 0.25)    11 (8-22.5), >30, 35 of 40   9.5 (5-31), >30, 29 of 40
harsh and noisy    18 (11-26), >30, 32 of 40    24.5 (12-31), >30, 24 of 40
extreme (+-1)      9 (5-16.5), 27, 40 of 40     12.5 (6-18), >30, 38 of 40
best-only          5 (4-7), 16, 40 of 40        4 (3-6), 14, 40 of 40
worst-only         10.5 (6-13), 25, 40 of 40    31 (9-31), >30, 16 of 40
=================  ===========================  ===========================

(nine random genomes a round, no search: median 31, 17 of 40 within 30.)
``gp`` reaches every target of the harsh, extreme and worst-only users and
more of the noisy ones than eq. 15; eq. 15 is quicker for the lenient and
best-only users, whose ratings are mostly positive.  Users whose every
rating carries a random error of sd 0.25 remain the hardest, the harsh ones
most (median 18: their ratings are mostly the clipped -1 of far candidates,
which says little about where the target is).  The ``gp`` model's weak prior
on the noise ratio (:data:`~painter.search.preference.NOISE_PRIOR`) took the
noisy and harsh-noisy medians from 18 and 24 to 16 and 16 on development
targets.

The search knows nothing about painters: it works on a :class:`ParameterSpace`,
which maps genomes to parameters and back (:meth:`ParameterSpace.for_painter`
builds one over any registered painter's parameters; the spaces of the
segmentation painter's p1..p8, seed 000 §3.1, and of the layered painter's
:class:`painter.style.parameters.Style` predate the registry).

* ``spaces``: :class:`ParameterSpace`, genomes to parameters and back;
* ``preference``: :class:`PreferenceModel` and :func:`select_batch` (the
  ``gp`` model and its choice of candidates);
* ``operators``: :func:`fitness` (the model M of eq. 15, over a whole
  population), :func:`select_display` (the k fittest, kept visibly
  different), :func:`next_generation` (selection, uniform crossover,
  mutation) and :func:`has_converged` (the stopping rule);
* ``session``: :class:`InteractiveGA`, a rating session with explicit,
  serialisable state (ratings of several candidates per step with
  :meth:`~InteractiveGA.rate_many`, of settings typed literally with
  :meth:`~InteractiveGA.rate_genome`), and what it hands out
  (:class:`Candidate`, :class:`Rating`, :class:`GenerationStats`,
  :class:`StaleCandidate`);
* ``simulated``: simulated users (lenient, harsh, noisy, extreme, best-only,
  worst-only) for tests and benchmarks.

Where the ``eq15`` model departs from the paper, and why.  Numbers are from the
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

from .operators import (
    CONVERGENCE_THRESHOLD,
    CONVERGENCE_WINDOW,
    SIGMA,
    fitness,
    has_converged,
    next_generation,
    select_display,
)
from .preference import ACQUISITIONS, PreferenceModel, select_batch
from .session import (
    MODELS,
    Candidate,
    GenerationStats,
    InteractiveGA,
    Rating,
    StaleCandidate,
)
from .spaces import ParameterSpace

__all__ = ['ParameterSpace', 'fitness', 'select_display', 'next_generation', 'InteractiveGA',
           'Candidate', 'Rating', 'GenerationStats', 'StaleCandidate', 'has_converged', 'SIGMA',
           'CONVERGENCE_WINDOW', 'CONVERGENCE_THRESHOLD', 'PreferenceModel', 'select_batch',
           'MODELS', 'ACQUISITIONS']
