"""The genetic search for salient paintings (seed 000 §2.2.3-2.2.4).

A population of paintings (:class:`~.painter.Genome`: stroke seeds and
noise keys) is rendered and scored by eq. 14, ``F = 1 - mean |S - E|²``
(``S`` the salience map, ``E`` the painting's Gaussian-derivative edge map).
Each generation:

* the population is ranked; the best 10 % pass unchanged (their fitness is
  kept, they are not rendered again), the worst 10 % are culled;
* the rest of the next generation is bred from pairs drawn by roulette wheel
  (probability in proportion to ``F - F_min + ε`` over the middle 80 %);
* **crossover** (:func:`crossover`): the difference images ``A = |S - E_a|``,
  ``B = |S - E_b|``; ``B > A`` marks where parent ``a`` is fitter, ``A > B``
  where ``b`` is; both masks are dilated (``dilations`` times by a 3 x 3
  square, scaled with the canvas); where both (or neither) hold, a
  chequerboard of random cell size (8-32 px at 512) and phase decides; the
  child clones the strokes of each parent whose seed lies in that parent's
  mask;
* **mutation** (:func:`mutate`): a few discs (2-6, random centres and radii)
  covering about ``mutation`` (4 %) of the canvas; the child's strokes seeded
  in them are replaced by the strokes of a fresh temporary painting seeded
  there.

The search stops when the best and the mean fitness each changed by less
than ``tolerance`` over the last ``window`` generations ("converged"), at the
generation cap ("generations"), or when ``progress`` raises (cancelled,
:class:`~painter.errors.PaintingCancelled`).

Parallel evaluation (§2.2.4): :class:`SalienceGA` never renders by itself; it
hands each generation's new genomes to ``evaluate(genomes) -> [(fitness,
edges), ...]`` (default :func:`local_evaluator`, in this process; ``edges``
an array or :func:`pack_edges` bytes).  A genome
is plain arrays (:meth:`Genome.to_dict`), and the work of one is
:func:`~.painter.evaluate_genome` on an analysis that any process can rebuild
from the image and the parameters (:func:`~.painter.analyse` is
deterministic), so ``evaluate`` can be a Celery group over workers.  The
state after each generation (:class:`GAState`) serialises to bytes (an
``.npz`` without pickled objects); :meth:`SalienceGA.from_state` resumes from
it and gives the same result as an uninterrupted run with the same seed (the
edge maps are not stored: the resumed search renders its population once
more).
"""

from __future__ import annotations

import io
import json
import math
import time
import zlib
from dataclasses import dataclass

import cv2
import numpy as np

from ...errors import StyleError
from ...rng import check_seed
from ...salience import SalienceError
from ..result import Progress
from .painter import (
    Genome,
    _check_params,
    analyse,
    evaluate_genome,
    random_genome,
    render_genome,
)
from .params import SalienceParams

__all__ = ["SalienceGA", "GAState", "GenerationStats", "EvolutionResult", "evolve",
           "local_evaluator", "crossover", "mutate", "pack_edges", "unpack_edges",
           "STATE_FORMAT", "STATE_VERSION"]

STATE_FORMAT = "painterly.salience-ga"
STATE_VERSION = 1
ELITE, CULL = 0.1, 0.1


@dataclass(frozen=True)
class GenerationStats:
    """Fitness of one generation: ``generation`` (0 = the first population),
    ``best``, ``mean``, ``worst``."""

    generation: int
    best: float
    mean: float
    worst: float

    def to_dict(self):
        return {"generation": self.generation, "best": self.best, "mean": self.mean,
                "worst": self.worst}


def local_evaluator(analysis, params, *, map=map):
    """The default ``evaluate``: render and score genomes in this process.

    Parameters
    ----------
    analysis : SalienceAnalysis
    params : SalienceParams
    map : callable, optional
        ``map(fn, genomes)``; the builtin (sequential) by default, or e.g. a
        ``ThreadPoolExecutor``'s ``map`` (numba's threading layer must then
        be thread safe: ``tbb`` or ``omp``).

    Returns
    -------
    callable
        ``evaluate(genomes) -> list of (fitness, edges)``.
    """
    def one(genome):
        return evaluate_genome(analysis, params, genome)

    def evaluate(genomes):
        return list(map(one, genomes))

    return evaluate


def pack_edges(edges):
    """An edge map as compact lossless bytes (zlib-compressed float32 ``.npy``).

    For an ``evaluate`` that runs in other processes: its workers may return
    ``(fitness, pack_edges(edges))``, which :class:`SalienceGA` unpacks.
    """
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(edges, np.float32), allow_pickle=False)
    return zlib.compress(buf.getvalue(), 1)


def unpack_edges(data):
    """The ``(H, W)`` float32 edge map of :func:`pack_edges` bytes."""
    try:
        return np.load(io.BytesIO(zlib.decompress(bytes(data))), allow_pickle=False)
    except Exception as exc:
        raise SalienceError(f"not packed edges: {exc}", field="edges") from None


def _check_int(value, name, lo):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise SalienceError(f"{name} must be an integer >= {lo}, got {value!r}", field=name)
    return int(value)


def _check_fraction(value, name, lo=0.0, hi=1.0, *, open_lo=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not math.isfinite(value) or value > hi or value < lo \
            or (open_lo and value <= lo):
        raise SalienceError(f"{name} must be a number in {'(' if open_lo else '['}{lo}, {hi}], "
                            f"got {value!r}", field=name)
    return float(value)


# ================================================================ operators
def _dilate(mask, iterations, scale):
    k = max(1, int(round(iterations * scale)))
    if k <= 0:
        return mask
    return cv2.dilate(mask.astype(np.uint8), np.ones((2 * k + 1, 2 * k + 1), np.uint8)) > 0


def _seed_in(genome, mask):
    h, w = mask.shape
    cols = np.clip(np.rint(genome.seeds[:, 0]), 0, w - 1).astype(np.int64)
    rows = np.clip(np.rint(genome.seeds[:, 1]), 0, h - 1).astype(np.int64)
    return mask[rows, cols]


def crossover(a, b, edges_a, edges_b, salience, *, rng, dilations=2, scale=1.0):
    """Breed one child from two parents by their difference masks.

    Parameters
    ----------
    a, b : Genome
    edges_a, edges_b : (H, W) float32 ndarray
        The parents' edge maps.
    salience : (H, W) float32 ndarray
    rng : numpy.random.Generator
        Draws the chequerboard's cell size and phase.
    dilations : int, optional
        Dilation radius in pixels at 512 px (times ``scale``).
    scale : float, optional
        Longest side / 512.

    Returns
    -------
    child : Genome
        ``a``'s strokes seeded in ``mask_a``, then ``b``'s seeded outside it.
    mask_a : (H, W) bool ndarray
        Where the child takes ``a``'s strokes.
    """
    da = np.abs(salience - edges_a)
    db = np.abs(salience - edges_b)
    pref_a = _dilate(db > da, dilations, scale)
    pref_b = _dilate(da > db, dilations, scale)
    h, w = salience.shape
    cell = rng.uniform(8.0, 32.0) * scale
    phase = rng.uniform(0.0, 2.0 * cell, size=2)
    cols = ((np.arange(w) + phase[0]) // cell).astype(np.int64)
    rows = ((np.arange(h) + phase[1]) // cell).astype(np.int64)
    chequer = ((rows[:, None] + cols[None, :]) % 2) == 0
    undecided = pref_a == pref_b                  # both preferred, or neither
    mask_a = np.where(undecided, chequer, pref_a)
    child = Genome.concatenate([a.take(_seed_in(a, mask_a)), b.take(~_seed_in(b, mask_a))])
    return child, mask_a


def mutate(genome, analysis, params, *, rng, amount=0.04):
    """Replace the strokes seeded in a few random discs by fresh ones.

    Parameters
    ----------
    genome : Genome
    analysis : SalienceAnalysis
    params : SalienceParams
    rng : numpy.random.Generator
    amount : float, optional
        Share of the canvas the discs cover (about; they may overlap).

    Returns
    -------
    child : Genome
    mask : (H, W) bool ndarray
        The discs.
    """
    h, w = analysis.shape
    mask = np.zeros((h, w), np.uint8)
    count = int(rng.integers(2, 7))
    areas = amount * h * w / count * rng.uniform(0.5, 1.5, size=count)
    for area in areas:
        r = max(1, int(round(math.sqrt(area / math.pi))))
        cx, cy = int(rng.integers(0, w)), int(rng.integers(0, h))
        cv2.circle(mask, (cx, cy), r, 1, thickness=-1)
    mask = mask > 0
    fresh = random_genome(analysis, params, rng=rng)
    kept = genome.take(~_seed_in(genome, mask))
    return Genome.concatenate([kept, fresh.take(_seed_in(fresh, mask))]), mask


# ================================================================ state
@dataclass(eq=False)
class GAState:
    """Everything needed to resume a search after a generation.

    Attributes
    ----------
    generation : int
        The generation of :attr:`population` (0 = the first one).
    population : list of Genome
    fitness : (P,) float64 ndarray or None
        Fitness of :attr:`population`; None before the first population is
        evaluated.
    history : list of GenerationStats
        One entry per generation so far.
    best : Genome or None
        The fittest painting seen so far (None before any evaluation), and
        :attr:`best_fitness`.
    best_fitness : float
    rng_state : dict
        The state of the search's random generator (``PCG64``), as JSON.
    params : dict
        The painter's parameters.
    settings : dict
        ``population``, ``generations``, ``window``, ``tolerance``,
        ``dilations``, ``mutation``, ``seed``, ``shape`` (H, W), ``model``
        (the salience model's name).
    stopped : str or None
        Why the search ended: ``"converged"``, ``"generations"``, or None.
    """

    generation: int
    population: list
    fitness: np.ndarray
    history: list
    best: Genome
    best_fitness: float
    rng_state: dict
    params: dict
    settings: dict
    stopped: str | None = None

    def to_bytes(self):
        """The state as ``.npz`` bytes (no pickled objects)."""
        meta = {"format": STATE_FORMAT, "version": STATE_VERSION,
                "generation": self.generation, "best_fitness": self.best_fitness,
                "history": [s.to_dict() for s in self.history], "rng_state": self.rng_state,
                "params": self.params, "settings": self.settings, "stopped": self.stopped}
        sizes = np.array([len(g) for g in self.population], np.int64)
        pop = Genome.concatenate(self.population)
        best = self.best if self.best is not None else Genome(np.zeros((0, 2)), np.zeros(0))
        meta["scored"] = self.fitness is not None
        meta["best_fitness"] = None if self.best is None else self.best_fitness
        fitness = np.zeros(0) if self.fitness is None else self.fitness
        buf = io.BytesIO()
        np.savez_compressed(buf, meta=np.frombuffer(json.dumps(meta).encode("utf-8"), np.uint8),
                            sizes=sizes, seeds=pop.seeds, keys=pop.keys,
                            fitness=np.asarray(fitness, np.float64),
                            best_seeds=best.seeds, best_keys=best.keys)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data):
        """Read :meth:`to_bytes` output; a :class:`SalienceError` if it is not one."""
        try:
            with np.load(io.BytesIO(bytes(data)), allow_pickle=False) as z:
                meta = json.loads(bytes(z["meta"]).decode("utf-8"))
                sizes, seeds, keys = z["sizes"], z["seeds"], z["keys"]
                fitness = z["fitness"]
                best = Genome(z["best_seeds"], z["best_keys"])
        except Exception as exc:
            raise SalienceError(f"not a salience GA state: {exc}", field="state") from None
        if not isinstance(meta, dict) or meta.get("format") != STATE_FORMAT \
                or meta.get("version") != STATE_VERSION:
            raise SalienceError("not a salience GA state (format or version)", field="state")
        bounds = np.concatenate([[0], np.cumsum(sizes)])
        population = [Genome(seeds[a:b], keys[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]
        scored = bool(meta.get("scored", True))
        has_best = meta.get("best_fitness") is not None
        return cls(generation=int(meta["generation"]), population=population,
                   fitness=np.asarray(fitness, np.float64) if scored else None,
                   history=[GenerationStats(**s) for s in meta["history"]],
                   best=best if has_best else None,
                   best_fitness=float(meta["best_fitness"]) if has_best else -math.inf,
                   rng_state=meta["rng_state"],
                   params=meta["params"], settings=meta["settings"], stopped=meta["stopped"])


@dataclass(eq=False)
class EvolutionResult:
    """What :func:`evolve` returns: the best ``painting``, the final ``state``
    and its ``history`` (list of GenerationStats)."""

    painting: object
    state: GAState
    history: list


# ================================================================ the search
class SalienceGA:
    """The generational search of §2.2.3 over one analysed photo.

    Parameters
    ----------
    analysis : SalienceAnalysis
        From :func:`~.painter.analyse` (computed once, shared by every
        individual).
    params : SalienceParams or dict, optional
    population : int, optional
        Individuals per generation (>= 4; 50 in the source).
    generations : int, optional
        Generation cap (>= 1): the search breeds at most this many
        generations after the first.
    window : int, optional
        Generations of the convergence window (>= 1).
    tolerance : float, optional
        Largest change of best and mean fitness over the window that counts
        as converged (>= 0).
    seed : int, optional
        Seeds every random choice of the search.
    evaluate : callable, optional
        ``evaluate(genomes) -> [(fitness, edges), ...]``; default
        :func:`local_evaluator`.
    dilations : int, optional
        Dilation radius of the crossover masks (px at 512).
    mutation : float, optional
        Share of the canvas a mutation renews (0.04).

    Raises
    ------
    SalienceError
        Naming the value: a population under 4, 0 generations, a bad window,
        tolerance or mutation.
    """

    def __init__(self, analysis, params=None, *, population=50, generations=100, window=10,
                 tolerance=1e-4, seed=0, evaluate=None, dilations=2, mutation=0.04,
                 _state=None):
        self.analysis = analysis
        self.params = _check_params(params)
        if not analysis.matches(self.params):
            raise StyleError("the analysis was made with another gradient_sigma, jnd or "
                             "jnd_spread than params", field="params")
        self.population_size = _check_int(population, "population", 4)
        self.generations = _check_int(generations, "generations", 1)
        self.window = _check_int(window, "window", 1)
        self.tolerance = _check_fraction(tolerance, "tolerance", 0.0, 1.0)
        self.dilations = _check_int(dilations, "dilations", 0)
        self.mutation = _check_fraction(mutation, "mutation", 0.0, 0.5)
        self.seed = check_seed(seed)
        self.evaluate = evaluate or local_evaluator(analysis, self.params)
        self._edges = None            # edge maps of the current population (not stored)
        if _state is not None:
            self.state = _state
            return
        rng = np.random.default_rng(self.seed)
        pop = [random_genome(analysis, self.params, rng=rng)
               for _ in range(self.population_size)]
        self.state = GAState(generation=0, population=pop, fitness=None, history=[],
                             best=None, best_fitness=-math.inf,
                             rng_state=rng.bit_generator.state,
                             params=self.params.to_dict(), settings=self._settings())

    # ------------------------------------------------------------ resume
    @classmethod
    def from_state(cls, analysis, state, *, evaluate=None, generations=None):
        """Resume from a :class:`GAState` (or its bytes).

        ``generations`` replaces the stored generation cap (e.g. to search
        further); the generations already run stay as they were.

        Raises
        ------
        SalienceError
            If the state is not one, or was made for another canvas size.
        """
        if isinstance(state, (bytes, bytearray, memoryview)):
            state = GAState.from_bytes(state)
        if not isinstance(state, GAState):
            raise SalienceError(f"state must be a GAState or its bytes, got "
                                f"{type(state).__name__}", field="state")
        s = state.settings
        if tuple(s["shape"]) != tuple(analysis.shape):
            raise SalienceError(f"the state is for a {tuple(s['shape'])} canvas, the analysis "
                                f"for {tuple(analysis.shape)}", field="state")
        if s.get("model", analysis.salience.model) != analysis.salience.model:
            raise SalienceError(f"the state was searched with the salience model "
                                f"{s['model']!r}, the analysis uses "
                                f"{analysis.salience.model!r}", field="state")
        return cls(analysis, SalienceParams.from_dict(state.params),
                   population=s["population"],
                   generations=s["generations"] if generations is None else generations,
                   window=s["window"], tolerance=s["tolerance"], seed=s["seed"],
                   evaluate=evaluate, dilations=s["dilations"], mutation=s["mutation"],
                   _state=state)._resumed()

    def _resumed(self):
        self.state.settings = self._settings()
        self.state.stopped = None
        return self

    # ------------------------------------------------------------ internals
    def _score(self, genomes):
        results = list(self.evaluate(genomes))
        if len(results) != len(genomes):
            raise SalienceError(f"evaluate returned {len(results)} results for "
                                f"{len(genomes)} genomes", field="evaluate")
        fit = np.array([float(f) for f, _ in results], np.float64)
        edges = [unpack_edges(e) if isinstance(e, (bytes, bytearray, memoryview))
                 else np.asarray(e, np.float32) for _, e in results]
        for e in edges:
            if e.shape != tuple(self.analysis.shape):
                raise SalienceError(f"evaluate returned an edge map of shape {e.shape}, the "
                                    f"canvas is {tuple(self.analysis.shape)}", field="evaluate")
        if not np.all(np.isfinite(fit)):
            raise SalienceError("evaluate returned a fitness that is not finite",
                                field="evaluate")
        return fit, edges

    def _settings(self):
        return {"population": self.population_size, "generations": self.generations,
                "window": self.window, "tolerance": self.tolerance,
                "dilations": self.dilations, "mutation": self.mutation,
                "seed": self.seed, "shape": list(self.analysis.shape),
                "model": self.analysis.salience.model}

    def _new_state(self, generation, pop, fit, history, best, best_fitness, rng_state):
        stats = GenerationStats(generation, float(fit.max()), float(fit.mean()),
                                float(fit.min()))
        i = int(np.argmax(fit))
        if best is None or fit[i] > best_fitness:
            best, best_fitness = pop[i], float(fit[i])
        return GAState(generation=generation, population=list(pop), fitness=fit,
                       history=list(history) + [stats], best=best, best_fitness=best_fitness,
                       rng_state=rng_state, params=self.params.to_dict(),
                       settings=self._settings())

    def _score_first(self):
        """Evaluate a population that has not been (the first one)."""
        st = self.state
        fit, self._edges = self._score(st.population)
        self.state = self._new_state(st.generation, st.population, fit, st.history, st.best,
                                     st.best_fitness, st.rng_state)
        return self.state.history[-1]

    def _stop_reason(self):
        st = self.state
        if st.fitness is None:
            return None
        if st.generation >= self.generations:
            return "generations"
        hist = st.history
        if len(hist) > self.window:
            old, new = hist[-1 - self.window], hist[-1]
            if abs(new.best - old.best) < self.tolerance and \
                    abs(new.mean - old.mean) < self.tolerance:
                return "converged"
        return None

    # ------------------------------------------------------------ public
    @property
    def done(self):
        """Whether the search has stopped (converged or at the cap)."""
        return self._stop_reason() is not None

    def step(self):
        """Evaluate the first population, or breed, mutate and evaluate the next.

        Returns
        -------
        GenerationStats
            Of the generation just evaluated (the state is updated).
        """
        if self.state.fitness is None:
            return self._score_first()
        st = self.state
        rng = np.random.default_rng()
        rng.bit_generator.state = st.rng_state
        if self._edges is None:                    # resumed: render the population again
            fit, self._edges = self._score(st.population)
        p = self.population_size
        rank = np.argsort(-st.fitness, kind="stable")
        n_elite = max(1, int(round(ELITE * p)))
        n_cull = max(1, int(round(CULL * p)))
        elite = rank[:n_elite]
        middle = rank[n_elite:p - n_cull]
        if len(middle) < 2:
            middle = rank[:max(2, p - n_cull)]
        f = st.fitness[middle]
        weights = f - f.min() + 1e-6 + 0.01 * (f.max() - f.min())
        weights = weights / weights.sum()
        sal = self.analysis.salience.salience
        children = []
        for _ in range(p - n_elite):
            i, j = rng.choice(len(middle), size=2, replace=False, p=weights)
            a, b = middle[i], middle[j]
            child, _ = crossover(st.population[a], st.population[b], self._edges[a],
                                 self._edges[b], sal, rng=rng, dilations=self.dilations,
                                 scale=self.analysis.scale)
            child, _ = mutate(child, self.analysis, self.params, rng=rng,
                              amount=self.mutation)
            children.append(child)
        child_fit, child_edges = self._score(children)
        pop = [st.population[k] for k in elite] + children
        fit = np.concatenate([st.fitness[elite], child_fit])
        self._edges = [self._edges[k] for k in elite] + child_edges
        self.state = self._new_state(st.generation + 1, pop, fit, st.history, st.best,
                                     st.best_fitness, rng.bit_generator.state)
        return self.state.history[-1]

    def run(self, *, progress=None, on_generation=None):
        """Step until the search stops.

        Parameters
        ----------
        progress : callable, optional
            ``progress(fraction, stage)`` after each generation (``stage``
            names the generation with its best and mean fitness); raising
            cancels (:class:`~painter.errors.PaintingCancelled`).
        on_generation : callable, optional
            ``on_generation(state)`` after each generation, e.g. to store
            ``state.to_bytes()``.

        Returns
        -------
        GAState
        """
        report = Progress(progress, self.generations + 1)
        report.done = self.state.generation + (self.state.fitness is not None)
        while True:
            reason = self._stop_reason()
            if reason is not None:
                self.state.stopped = reason
                return self.state
            stats = self.step()
            if on_generation is not None:
                on_generation(self.state)
            report(f"generation {stats.generation}: best {stats.best:.5f}, "
                   f"mean {stats.mean:.5f}")

    def best_painting(self, *, lighting=True):
        """The :class:`~painter.painters.result.Painting` of the fittest genome so far."""
        if self.state.best is None:
            self._score_first()
        return render_genome(self.analysis, self.params, self.state.best, seed=self.seed,
                             lighting=lighting)


def evolve(image, params=None, *, generations, population=50, seed=0, model="default",
           evaluate=None, state=None, window=10, tolerance=1e-4, lighting=True,
           progress=None, on_generation=None):
    """Search for the salience-adaptive painting of a photo (§2.2.3).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
    params : SalienceParams or dict, optional
    generations : int
        Generation cap (>= 1).
    population : int, optional
        >= 4 (50 in the source).
    seed : int, optional
    model : str, path or SalienceModel, optional
        Salience classifier.
    evaluate : callable, optional
        See :class:`SalienceGA`.
    state : GAState or bytes, optional
        Resume from it: its own settings and parameters apply, except the
        cap, which is ``generations``.
    window, tolerance : optional
        The convergence rule.
    lighting : bool, optional
        Light the returned painting.
    progress, on_generation : callable, optional
        See :meth:`SalienceGA.run`.

    Returns
    -------
    EvolutionResult
    """
    params = _check_params(params)
    _check_int(generations, "generations", 1)
    _check_int(population, "population", 4)
    t0 = time.perf_counter()
    if state is not None:
        state = GAState.from_bytes(state) if isinstance(state, (bytes, bytearray)) else state
        params = SalienceParams.from_dict(state.params) if isinstance(state, GAState) else params
    analysis = analyse(image, params, model=model)
    t1 = time.perf_counter()
    if state is not None:
        ga = SalienceGA.from_state(analysis, state, evaluate=evaluate, generations=generations)
    else:
        ga = SalienceGA(analysis, params, population=population, generations=generations,
                        window=window, tolerance=tolerance, seed=seed, evaluate=evaluate)
    final = ga.run(progress=progress, on_generation=on_generation)
    t2 = time.perf_counter()
    painting = ga.best_painting(lighting=lighting)
    painting.timings = {"salience": t1 - t0, "search": t2 - t1, **painting.timings}
    painting.timings["total"] = time.perf_counter() - t0
    return EvolutionResult(painting=painting, state=final, history=list(final.history))
