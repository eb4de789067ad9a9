"""A preference model over the whole rating history, and the choice of what to show next.

:class:`PreferenceModel` is Gaussian-process regression of the user's score
``U`` over the normalised gene space [0, 1]^D (numpy only).  Unlike eq. 15's
model, which adds one bump per rating around a flat 0.5, it regresses every
rating jointly: a negative rating lowers the model near the rated genome *and*
says, by contrast with the other ratings, which way is better, so a user whose
every rating is negative (a harsh one, or one who only ever rates the worst
candidate) still steers the search.  Its hyper-parameters (length scale,
noise, signal variance) are re-chosen at every fit by maximising the marginal
likelihood (with a weak prior on the length scale), so nothing is tuned to one
kind of rater; the noise term absorbs raters who are not consistent.

:func:`select_batch` picks the candidates to show from a pool of genomes: the
first is the one the model believes best, the others by the upper confidence
bound ``mu + beta * sd`` (or expected improvement), each pick lowering the
uncertainty around itself before the next ("kriging believer"), and never
closer than ``min_distance`` per-gene RMS to a pick or to a rated genome, so
the grid stays varied.
"""

from __future__ import annotations

import math

import numpy as np

from ..rng import check_random_state
from .checks import check_count, check_real

__all__ = ["PreferenceModel", "select_batch", "upper_confidence_bound",
           "expected_improvement", "ACQUISITIONS", "LENGTH_SCALES", "NOISE_RATIOS",
           "TREND_WEIGHTS", "NOISE_PRIOR", "check_noise_prior"]

#: How :func:`select_batch` ranks the candidates after its best guess:
#: ``'mixed'`` (Thompson draws and upper confidence bounds in turn), upper
#: confidence bound, expected improvement, or Thompson sampling alone.
ACQUISITIONS = ("mixed", "ucb", "ei", "ts")

#: Length scales tried at each fit, in per-gene RMS units (a genome this far
#: from a rated one is correlated with it at exp(-1/2)).
LENGTH_SCALES = (0.08, 0.12, 0.18, 0.26, 0.38, 0.55)
#: Noise variances tried, as fractions of the signal variance.
NOISE_RATIOS = (0.02, 0.08, 0.25, 0.6, 1.5)
#: Weights tried for the kernel's quadratic part, relative to its local part.
TREND_WEIGHTS = (0.0, 0.3, 1.0, 3.0, 10.0)
#: Log-normal prior on the length scale (median, sd of its log): keeps a model
#: fitted to two or three ratings from locking onto an extreme scale.
_SCALE_PRIOR = (0.22, 0.6)
#: Default log-normal prior on the noise ratio (median, sd of its log), the
#: ``noise_prior`` of :class:`PreferenceModel`: a rater is seldom perfectly
#: consistent, and with a few ratings the marginal likelihood alone often
#: picks the smallest noise and then interpolates a noisy rater's errors
#: (the model chases one lucky +0.9 and the grid collapses around it).  The prior is weak: a consistent rater's history
#: still drives the ratio down within a few ratings.  Over 40 hidden targets
#: (seeds not those of the bench) it took the noisy and harsh-noisy users'
#: median from 18 and 24 ratings to 16 and 16 (harsh, lenient within +-1).
NOISE_PRIOR = (0.25, 1.0)
#: Log marginal likelihoods (from one eigendecomposition) this close to the
#: best are re-scored by Cholesky before one is chosen.
_SHORTLIST = 1e-6
#: Smallest signal variance, in score units squared (scores lie in [-1, 1]).
_MIN_SIGNAL = 0.02


class PreferenceModel:
    """Gaussian-process regression of ratings over genomes.

    Parameters
    ----------
    rated : (N, D) array_like of float
        Rated genomes in [0, 1] (N may be 0: the prior).
    scores : (N,) array_like of float
        Their scores in [-1, 1].
    prior_mean : float or None
        The score expected of a genome far from every rating.  Default 0, the
        middle of the scale (amber, neutral): a negative rating then lowers
        the model below what unexplored genomes are believed, so the search
        moves away from it even when every rating is negative.  None: the
        generalised least-squares mean of the scores.
    noise_prior : (median, log_sd) or None
        Log-normal prior on the noise ratio (noise over signal variance),
        default :data:`NOISE_PRIOR`; None: the marginal likelihood alone
        (the model of sessions written before the prior existed).

    Attributes
    ----------
    length_scale : float
        Chosen length scale, per-gene RMS units.
    noise : float
        Chosen noise variance (score units squared).
    signal : float
        Chosen signal variance.
    prior_mean : float
        Constant prior mean.
    trend_weight : float
        Chosen weight of the kernel's quadratic part.

    Notes
    -----
    Kernel ``k(a, b) = signal * exp(-|a - b|^2 / (2 D length_scale^2))``.
    For each (length scale, noise ratio) pair of :data:`LENGTH_SCALES` x
    :data:`NOISE_RATIOS` the constant mean and the signal variance have closed
    forms; the pair of largest marginal likelihood (times the priors on the
    length scale and on the noise ratio) is kept.  Without ratings the model
    is the prior: mean 0, sd 0.5.
    """

    def __init__(self, rated, scores, *, prior_mean=0.0, noise_prior=NOISE_PRIOR):
        x = np.asarray(rated, dtype=np.float64)
        y = np.asarray(scores, dtype=np.float64).reshape(-1)
        if x.ndim != 2 or x.shape[0] != y.shape[0]:
            raise ValueError(f"rated (N, D) and scores (N,) do not match: {x.shape} and "
                             f"{y.shape}")
        self._x, self._y = x, y
        self.dim = x.shape[1]
        noise_log_prior = _log_prior(noise_prior, NOISE_RATIOS)
        if len(y) == 0:
            self.length_scale, self.trend_weight, self.noise, self.signal, self.prior_mean = \
                _SCALE_PRIOR[0], 0.0, 0.0, 0.25, float(prior_mean or 0.0)
            self._chol = None
            return
        d2 = _sq_dist(x, x)
        trend = _trend(x, x)
        # One eigendecomposition per (length scale, trend weight) scores every
        # noise ratio (the correlation + ratio I shares its eigenvectors).  The
        # triples within _SHORTLIST of the best are then scored by Cholesky as
        # they always were, in the same order, so the choice (and a stored
        # session's replay) is that of scoring all 150 by Cholesky, even on ties.
        scored, ratios = [], np.asarray(NOISE_RATIOS) + 1e-9
        for scale in LENGTH_SCALES:
            local = np.exp(-d2 / (2.0 * self.dim * scale * scale))
            prior = -0.5 * ((math.log(scale / _SCALE_PRIOR[0])) / _SCALE_PRIOR[1]) ** 2
            for weight in TREND_WEIGHTS:
                corr = local + weight * trend
                lml = _lml_per_ratio(corr, y, ratios, prior_mean)
                for ratio, value in zip(NOISE_RATIOS, lml.tolist()):
                    scored.append((value + prior + noise_log_prior[ratio], prior, scale,
                                   weight, ratio, corr))
        top = max(v[0] for v in scored)
        best = None
        for value, prior, scale, weight, ratio, corr in scored:
            if math.isfinite(top) and not value >= top - _SHORTLIST:
                continue
            fit = _fit(corr, y, ratio, prior_mean)
            if fit is None:
                continue
            score = fit[0] + prior + noise_log_prior[ratio]
            if best is None or score > best[0]:
                best = (score, scale, weight, ratio, fit)
        _, scale, weight, ratio, fit = best
        _, mean, signal, chol, alpha = fit
        self.length_scale, self.trend_weight, self.noise, self.signal, self.prior_mean = \
            scale, weight, ratio * signal, signal, mean
        self._chol, self._alpha = chol, alpha      # of the correlation matrix + ratio I

    def _corr(self, a, b):
        local = np.exp(-_sq_dist(a, b) / (2.0 * self.dim * self.length_scale ** 2))
        return local + self.trend_weight * _trend(a, b) if self.trend_weight else local

    def predict(self, genomes):
        """Posterior mean and standard deviation of the score at ``genomes``.

        Parameters
        ----------
        genomes : (M, D) array_like of float

        Returns
        -------
        mean, sd : (M,) ndarray of float64
            ``sd`` is that of the noise-free utility.
        """
        z = self._check(genomes)
        if self._chol is None:
            return np.full(len(z), self.prior_mean), np.full(len(z), math.sqrt(self.signal))
        kz = self._corr(z, self._x)                                   # (M, N)
        mean = self.prior_mean + kz @ self._alpha
        v = _solve_lower(self._chol, kz.T)                            # (N, M)
        var = self.signal * np.clip(1.0 - (v * v).sum(axis=0), 0.0, None)
        return mean, np.sqrt(var)

    def posterior_covariance(self, genomes):
        """Posterior covariance of the utility between ``genomes`` (M, D): (M, M)."""
        z = self._check(genomes)
        prior = self._corr(z, z)
        if self._chol is None:
            return self.signal * prior
        v = _solve_lower(self._chol, self._corr(z, self._x).T)
        return self.signal * (prior - v.T @ v)

    def covariance_factor(self, genomes):
        """``(mean, sd, cross)`` for batch selection: ``cross(i, j)`` gives the posterior
        covariance between ``genomes[i]`` and the genomes ``j`` (index array)."""
        z = self._check(genomes)
        mean, sd = self.predict(z)
        if self._chol is None:
            def cross(i, j):
                return self.signal * self._corr(z[[i]], z[j])[0]
            return mean, sd, cross
        v = _solve_lower(self._chol, self._corr(z, self._x).T)       # (N, M)

        def cross(i, j):
            prior = self._corr(z[[i]], z[j])[0]
            return self.signal * (prior - v[:, i] @ v[:, j])
        return mean, sd, cross

    def _check(self, genomes):
        z = np.asarray(genomes, dtype=np.float64)
        if z.ndim != 2 or z.shape[1] != self.dim:
            raise ValueError(f"genomes must have shape (M, {self.dim}), got {z.shape}")
        return z


def upper_confidence_bound(mean, sd, *, beta):
    """``mean + beta * sd`` (arrays of equal shape)."""
    return np.asarray(mean) + float(beta) * np.asarray(sd)


def expected_improvement(mean, sd, *, incumbent, xi=0.0):
    """Expected improvement over ``incumbent`` of a Gaussian belief ``(mean, sd)``.

    ``EI = (mu - f* - xi) Phi(z) + sd phi(z)`` with ``z = (mu - f* - xi) / sd``;
    ``max(mu - f* - xi, 0)`` where ``sd == 0``.
    """
    mean, sd = np.asarray(mean, dtype=np.float64), np.asarray(sd, dtype=np.float64)
    gain = mean - float(incumbent) - float(xi)
    safe = np.where(sd > 1e-12, sd, 1.0)
    z = gain / safe
    cdf = 0.5 * (1.0 + _erf(z / math.sqrt(2.0)))
    pdf = np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)
    return np.where(sd > 1e-12, gain * cdf + sd * pdf, np.maximum(gain, 0.0))


def select_batch(pool, model, *, k=9, acquisition="mixed", beta=2.0, min_distance=0.05,
                 exclude=None, rng=None):
    """Indices of ``k`` genomes of ``pool`` to show, most believed-in first.

    Pick 0 is the genome of largest posterior mean (what the model thinks the
    user likes best).  Each further pick maximises the acquisition: the upper
    confidence bound ``mu + beta_j * sd`` with ``beta_j`` rising from 0 to
    ``beta`` over the picks, under the posterior *after* the earlier picks
    were observed at their mean (their neighbourhoods lose uncertainty, so the
    picks spread); or expected improvement over the best mean of the rated
    genomes; or the argmax of a posterior draw (Thompson sampling, over the
    160 genomes of largest ``mu + beta * sd``); ``'mixed'`` alternates
    Thompson draws (odd picks) and UCB (even picks), which held up best over
    the simulated users of :mod:`painter.search.simulated` (noisy raters need
    the draws, harsh and extreme ones the bounds).  No pick lies within
    ``min_distance`` per-gene RMS of another pick or of an ``exclude`` genome;
    where the pool runs out, the distance is halved.

    Parameters
    ----------
    pool : (P, D) array_like of float
        Genomes to choose from, P >= k.
    model : PreferenceModel
    k : int
    acquisition : {'mixed', 'ucb', 'ei', 'ts'}
    beta : float
        Exploration weight of UCB (>= 0).
    min_distance : float
        Diversity floor, per-gene RMS.
    exclude : (M, D) array_like, optional
        Genomes not to show again (those rated).
    rng : int, Generator or None
        Source of the Thompson draws.

    Returns
    -------
    (k,) ndarray of int64
    """
    pool = np.asarray(pool, dtype=np.float64)
    k = check_count(k, "k")
    if pool.ndim != 2 or pool.shape[0] < k:
        raise ValueError(f"cannot show k={k} of a pool of shape {pool.shape}")
    check_real(beta, "beta")
    check_real(min_distance, "min_distance")
    if acquisition not in ACQUISITIONS:
        raise ValueError(f"acquisition must be one of {ACQUISITIONS}, got {acquisition!r}")
    p, d = pool.shape
    mean, sd, cross = model.covariance_factor(pool)
    var = sd * sd
    if acquisition in ("ts", "mixed"):
        draws = _thompson_draws(pool, model, mean, sd, k - 1, beta, check_random_state(rng))
    noise = max(model.noise, 1e-6 * model.signal)
    incumbent = float(model.predict(model._x)[0].max()) if len(model._y) else model.prior_mean
    blocked = np.zeros(p, dtype=bool)
    if exclude is not None and np.size(exclude):
        ex = np.asarray(exclude, dtype=np.float64).reshape(-1, d)
        near_rated = _sq_dist(pool, ex).min(axis=1)
    else:
        near_rated = np.full(p, np.inf)
    chosen, basis = [], []
    dist = float(min_distance)
    while len(chosen) < k:
        limit = d * dist * dist
        free = ~blocked & (near_rated > limit if dist > 0 else near_rated > 0)
        for c in chosen:
            sq = ((pool - pool[c]) ** 2).sum(axis=1)
            free &= (sq > limit) if dist > 0 else (sq > 0)
        while len(chosen) < k and free.any():
            if not chosen:
                score = mean
            elif acquisition == "ts" or (acquisition == "mixed" and len(chosen) % 2):
                score = draws[len(chosen) - 1]
            elif acquisition == "ucb":
                slot_beta = beta * len(chosen) / max(k - 1, 1)
                score = upper_confidence_bound(mean, np.sqrt(np.clip(var, 0, None)),
                                               beta=slot_beta)
            else:
                score = expected_improvement(mean, np.sqrt(np.clip(var, 0, None)),
                                             incumbent=incumbent)
            masked = np.where(free, score, -np.inf)
            if not np.isfinite(masked.max()):     # no free genome among the drawn ones
                masked = np.where(free, upper_confidence_bound(
                    mean, np.sqrt(np.clip(var, 0, None)), beta=beta), -np.inf)
            i = int(np.argmax(masked))
            chosen.append(i)
            blocked[i] = True
            # condition on a fantasy observation at i: residual covariance column
            r = cross(i, np.arange(p))
            for b in basis:
                r = r - b * b[i]
            scale = math.sqrt(max(r[i] + noise, 1e-12))
            b = r / scale
            basis.append(b)
            var = var - b * b
            sq = ((pool - pool[i]) ** 2).sum(axis=1)
            free &= (sq > limit) if dist > 0 else (sq > 0)
        if len(chosen) >= k:
            break
        if dist == 0.0:
            rest = np.flatnonzero(~blocked)[:k - len(chosen)]
            chosen.extend(rest.tolist())
            break
        dist = dist / 2 if dist > 1e-6 else 0.0
    return np.asarray(chosen[:k], dtype=np.int64)


# ------------------------------------------------------------------ helpers
_TS_SUBSET = 160


def _thompson_draws(pool, model, mean, sd, n, beta, rng):
    """``n`` joint posterior draws of the utility over the pool's most promising
    genomes (the ``_TS_SUBSET`` of largest UCB), -inf elsewhere: (n, P)."""
    p = len(pool)
    subset = np.argsort(-(mean + beta * sd), kind="stable")[:min(_TS_SUBSET, p)]
    cov = model.posterior_covariance(pool[subset])
    cov = 0.5 * (cov + cov.T)
    for jitter in (1e-6, 1e-4, 1e-2):
        try:
            factor = np.linalg.cholesky(cov + jitter * model.signal * np.eye(len(subset)))
            break
        except np.linalg.LinAlgError:
            continue
    else:
        factor = np.diag(np.sqrt(np.clip(np.diag(cov), 0.0, None)))
    out = np.full((n, p), -np.inf)
    out[:, subset] = mean[subset] + rng.standard_normal((n, len(subset))) @ factor.T
    return out


def check_noise_prior(prior):
    """``prior`` as ``[median, log_sd]`` (floats > 0), or None.

    Raises
    ------
    ValueError
        Naming ``noise_prior`` and the bad value.
    """
    if prior is None:
        return None
    try:
        values = [] if isinstance(prior, (str, bytes)) else [float(v) for v in prior]
    except (TypeError, ValueError):
        values = []
    if len(values) != 2:
        raise ValueError(f"noise_prior must be (median, log_sd) or None, got {prior!r:.40}")
    median, log_sd = values
    if not (median > 0 and log_sd > 0 and math.isfinite(median) and math.isfinite(log_sd)):
        raise ValueError(f"noise_prior must have a median and log_sd > 0, got {prior!r}")
    return [median, log_sd]


def _log_prior(prior, values):
    """Log-normal log density (up to a constant) of each of ``values`` under ``prior``
    ``(median, sd of the log)``, or 0 for all if ``prior`` is None."""
    prior = check_noise_prior(prior)
    if prior is None:
        return dict.fromkeys(values, 0.0)
    median, log_sd = prior
    return {v: -0.5 * (math.log(v / median) / log_sd) ** 2 for v in values}


def _trend(a, b):
    """Correlation of the kernel's quadratic part: a Bayesian regression on the
    features ``u_i`` and ``u_i^2`` of ``u = 2 x - 1``, each weight of variance 1/(2D)
    (so its prior variance is at most 1, like the local part's)."""
    ua, ub = 2.0 * a - 1.0, 2.0 * b - 1.0
    return (ua @ ub.T + (ua * ua) @ (ub * ub).T) / (2.0 * a.shape[1])


def _sq_dist(a, b):
    d2 = (a * a).sum(axis=1)[:, None] + (b * b).sum(axis=1)[None, :] - 2.0 * a @ b.T
    return np.maximum(d2, 0.0)


def _fit(corr, y, ratio, mean):
    """Log marginal likelihood, mean, signal, Cholesky factor, weights (or None)."""
    n = len(y)
    try:
        chol = np.linalg.cholesky(corr + (ratio + 1e-9) * np.eye(n))
    except np.linalg.LinAlgError:
        return None
    if mean is None:
        ones = np.ones(n)
        mean = float(ones @ _cho_solve(chol, y) / (ones @ _cho_solve(chol, ones)))
    resid = y - mean
    alpha_unit = _cho_solve(chol, resid)
    signal = max(float(resid @ alpha_unit) / n, _MIN_SIGNAL)
    logdet = 2.0 * np.log(np.diag(chol)).sum() + n * math.log(signal)
    lml = -0.5 * float(resid @ alpha_unit) / signal - 0.5 * logdet
    return lml, mean, signal, chol, alpha_unit


def _lml_per_ratio(corr, y, ratios, mean):
    """:func:`_fit`'s log marginal likelihood for each of ``ratios`` (-inf where the matrix
    is not positive definite), from one eigendecomposition of ``corr``."""
    n = len(y)
    evals, vecs = np.linalg.eigh(corr)
    d = evals[None, :] + ratios[:, None]                           # (R, N)
    ok = (d > 0).all(axis=1)
    d = np.where(d > 0, d, 1.0)
    qy = vecs.T @ y
    if mean is None:
        q1 = vecs.T @ np.ones(n)
        means = ((q1 * qy) / d).sum(axis=1) / ((q1 * q1) / d).sum(axis=1)
        qr = qy[None, :] - means[:, None] * q1[None, :]
    else:
        qr = np.broadcast_to(qy - float(mean) * vecs.T @ np.ones(n), d.shape)
    quad = (qr * qr / d).sum(axis=1)
    signal = np.maximum(quad / n, _MIN_SIGNAL)
    logdet = np.log(d).sum(axis=1) + n * np.log(signal)
    return np.where(ok, -0.5 * quad / signal - 0.5 * logdet, -np.inf)


def _solve_lower(chol, b):
    # numpy has no triangular solver; the general one is fast for N <= a few hundred
    return np.linalg.solve(chol, b)


def _cho_solve(chol, b):
    return np.linalg.solve(chol.T, np.linalg.solve(chol, b))


def _erf(x):
    """Vectorised error function (Abramowitz-Stegun 7.1.26, |error| < 1.5e-7)."""
    x = np.asarray(x, dtype=np.float64)
    s = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027
                                                                      + t * 1.061405429))))
    return s * (1.0 - poly * np.exp(-a * a))
