"""Simulated users, to measure a search against raters of every temperament.

A simulated user has a hidden *target*, a genome of the space searched (the
look it wants), and judges a candidate by a perceptual distance ``d`` to it:
by default the per-gene RMS distance between the genomes (the parameters),
or any function the caller gives, e.g. a colour distance between the
candidate's rendered painting and the target's (``bench/bench_evolve.py``).
Its true opinion falls linearly with distance,

    score = 1 - 2 * clip(d / d0, 0, 1),

so a candidate at ``d0 / 2`` is neutral and one at ``d0`` or further is
rated -1.  With the RMS distance a random genome of [0, 1]^D lies about 0.41
from a random target: ``d0 = 0.8`` rates it about neutral (a lenient user),
``d0 = 0.5`` about -0.6 (a harsh user, to whom most first candidates look
wrong).  Each generation the user rates one candidate: the one it feels most
strongly about (largest ``|score|``, as seed 000 prescribes), or always its
favourite, or always the one it likes least; a noisy user perceives every
score with Gaussian error before choosing and rating; an extreme user only
ever clicks the ends of the bar.

:data:`USER_TYPES` is the family the tests and the benchmark use;
:func:`run_session` runs one session and reports when a candidate within
``reach`` of the target was first shown ("0.15 RMS of the hidden look").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..rng import check_random_state

__all__ = ["SimulatedUser", "USER_TYPES", "make_user", "run_session", "rms_distance",
           "PICKS"]

#: Which candidate a user rates each generation.
PICKS = ("strongest", "best", "worst")


def rms_distance(genomes, target):
    """Per-gene RMS distance of each genome to ``target``: (k, D), (D,) -> (k,)."""
    g = np.atleast_2d(np.asarray(genomes, dtype=np.float64))
    return np.sqrt(np.mean((g - np.asarray(target, dtype=np.float64)) ** 2, axis=1))


@dataclass(frozen=True)
class SimulatedUser:
    """A rater with a hidden target.

    Attributes
    ----------
    kind : str
        A name for reports (a key of :data:`USER_TYPES`, or anything).
    target : (D,) ndarray of float64
        The hidden look, a genome.
    d0 : float
        Distance rated -1 (half of it is neutral), > 0.
    noise : float
        Sd of the error added to every score the user perceives, >= 0.
    pick : {'strongest', 'best', 'worst'}
        Which candidate it rates.
    extreme : bool
        Rate only -1 or +1 (the sign of the perceived score; +1 at 0).
    distance : callable or None
        ``distance(genomes (k, D)) -> (k,)`` distances to the target; default
        :func:`rms_distance` to ``target``.
    """

    kind: str
    target: np.ndarray
    d0: float = 0.8
    noise: float = 0.0
    pick: str = "strongest"
    extreme: bool = False
    distance: object = None

    def __post_init__(self):
        if self.pick not in PICKS:
            raise ValueError(f"pick must be one of {PICKS}, got {self.pick!r}")
        if not self.d0 > 0 or not self.noise >= 0:
            raise ValueError(f"d0 must be > 0 and noise >= 0, got {self.d0!r}, {self.noise!r}")

    def distances(self, genomes):
        """Perceptual distances of ``genomes`` (k, D) to the target, (k,)."""
        if self.distance is not None:
            return np.asarray(self.distance(np.atleast_2d(genomes)), dtype=np.float64)
        return rms_distance(genomes, self.target)

    def true_scores(self, genomes):
        """The user's noise-free opinion of ``genomes``, (k,) in [-1, 1]."""
        return 1.0 - 2.0 * np.clip(self.distances(genomes) / self.d0, 0.0, 1.0)

    def judge(self, candidates, rng=None):
        """``(candidate id, score)``: the rating this user gives to one of ``candidates``.

        Parameters
        ----------
        candidates : sequence of Candidate
        rng : int, Generator or None
            Source of the noise (unused by a noise-free user).
        """
        genomes = np.stack([c.genome for c in candidates])
        scores = self.true_scores(genomes)
        if self.noise:
            rng = check_random_state(rng)
            scores = np.clip(scores + rng.normal(0.0, self.noise, len(scores)), -1.0, 1.0)
        if self.pick == "best":
            j = int(np.argmax(scores))
        elif self.pick == "worst":
            j = int(np.argmin(scores))
        else:
            j = int(np.argmax(np.abs(scores)))
        score = float(scores[j])
        if self.extreme:
            score = 1.0 if score >= 0 else -1.0
        return candidates[j].id, round(score, 3)


#: The family of users: name -> (d0, noise, pick, extreme).
USER_TYPES = {
    "lenient": dict(d0=0.8),
    "harsh": dict(d0=0.5),
    "noisy": dict(d0=0.8, noise=0.25),
    "harsh-noisy": dict(d0=0.5, noise=0.25),
    "extreme": dict(d0=0.6, extreme=True),
    "best-only": dict(d0=0.8, pick="best"),
    "worst-only": dict(d0=0.8, pick="worst"),
}


def make_user(kind, target, *, distance=None):
    """The user of :data:`USER_TYPES` named ``kind`` with hidden ``target``."""
    if kind not in USER_TYPES:
        raise ValueError(f"unknown user type {kind!r}; expected one of {', '.join(USER_TYPES)}")
    return SimulatedUser(kind=kind, target=np.asarray(target, dtype=np.float64),
                         distance=distance, **USER_TYPES[kind])


def run_session(ga, user, *, max_ratings=30, reach=0.15, rng=None, stop_on_reach=True):
    """Let ``user`` rate ``ga``'s candidates until one within ``reach`` is shown.

    Parameters
    ----------
    ga : InteractiveGA
        A fresh session (it is advanced in place).
    user : SimulatedUser
    max_ratings : int
        Ratings given at most.
    reach : float
        Per-gene RMS distance (genomes, whatever the user's own distance) at
        which the hidden look counts as found.
    rng : int, Generator or None
        The user's noise.
    stop_on_reach : bool
        Stop at the first candidate within ``reach`` (else rate all
        ``max_ratings``).

    Returns
    -------
    dict
        ``ratings``: ratings given before a candidate within ``reach`` was
        shown (0: in the first grid), or None if none was within
        ``max_ratings``; ``closest``: the smallest RMS distance of a shown
        candidate after each rating (index 0: the first grid);
        ``best_rms``: that of :meth:`InteractiveGA.best` at the end;
        ``converged_at``: the rating after which the session first said it
        had converged (None if never).
    """
    rng = check_random_state(rng)
    closest = [float(rms_distance([c.genome for c in ga.candidates], user.target).min())]
    reached = 0 if closest[0] <= reach else None
    converged_at = None
    for n in range(1, max_ratings + 1):
        if reached is not None and stop_on_reach:
            break
        ga.rate(*user.judge(ga.candidates, rng))
        closest.append(min(closest[-1], float(
            rms_distance([c.genome for c in ga.candidates], user.target).min())))
        if reached is None and closest[-1] <= reach:
            reached = n
        if converged_at is None and ga.converged():
            converged_at = n
    return {"ratings": reached, "closest": closest,
            "best_rms": float(rms_distance(ga.best(), user.target)[0]),
            "converged_at": converged_at}
