import json
import math

import numpy as np
import pytest

from painter.errors import StyleError
from painter.search import (
    InteractiveGA,
    ParameterSpace,
    StaleCandidate,
    fitness,
    next_generation,
    select_display,
)
from painter.style import PRESETS, Style

SIGMA = 0.1


def _rms(a, b):
    return np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2, axis=-1))


def _simulated_user(target, d0=0.8):
    """Rates the candidate it feels most strongly about; score falls with distance."""
    def judge(candidates):
        genomes = np.stack([c.genome for c in candidates])
        scores = 1.0 - 2.0 * np.clip(_rms(genomes, target) / d0, 0.0, 1.0)
        j = int(np.argmax(np.abs(scores)))
        return candidates[j].id, float(scores[j])
    return judge


def _session(ga, judge, n):
    for _ in range(n):
        ga.rate(*judge(ga.candidates))
    return ga


# ------------------------------------------------------------------ eq 15
def test_eq15_one_rating_at_distance_zero_and_sigma():
    q = np.array([[0.3, 0.6, 0.2]])
    assert fitness(q, q, [1.0]) == pytest.approx([1.0])          # 0.5 + 1/2 * 1 * 1
    assert fitness(q, q, [-0.6]) == pytest.approx([0.2])         # 0.5 - 0.6/2
    along_axis = q + [[SIGMA, 0.0, 0.0]]
    diagonal = q + [[SIGMA / math.sqrt(2), SIGMA / math.sqrt(2), 0.0]]
    expected = 0.5 + 0.5 * math.exp(-0.5)                        # G = e^(-1/2) at sigma
    assert fitness(np.vstack([along_axis, diagonal]), q, [1.0], sigma=SIGMA) == \
        pytest.approx([expected, expected])


def test_eq15_two_ratings_of_opposite_sign():
    q = np.array([[0.4, 0.5], [0.4 + 2 * SIGMA, 0.5]])          # 2 sigma apart
    u = np.array([1.0, -1.0])
    mid = q.mean(axis=0, keepdims=True)
    f = fitness(np.vstack([q, mid]), q, u, sigma=SIGMA)
    g2 = math.exp(-2.0)                                          # G at distance 2 sigma
    assert f[0] == pytest.approx(0.5 + (1 - g2) / 4)             # 1/(2N) with N = 2
    assert f[1] == pytest.approx(0.5 - (1 - g2) / 4)
    assert f[2] == pytest.approx(0.5)                            # the two cancel


def test_eq15_no_ratings_and_range():
    rng = np.random.default_rng(0)
    pop = rng.random((50, 8))
    assert np.array_equal(fitness(pop, np.empty((0, 8)), []), np.full(50, 0.5))
    f = fitness(pop, pop[:10], np.ones(10))
    g = fitness(pop, pop[:10], -np.ones(10))
    assert f.shape == (50,) and f.dtype == np.float64
    assert np.all((f >= 0.5) & (f <= 1.0)) and np.all((g >= 0.0) & (g <= 0.5))
    with pytest.raises(ValueError):
        fitness(pop, pop[:2], [1.0])
    with pytest.raises(ValueError):
        fitness(pop, pop[:1], [1.0], sigma=0.0)


# -------------------------------------------------------------- breeding
def _parents_of(children):
    return np.rint(children[:, 0] * 999).astype(int)


def test_selection_prefers_fitter_individuals():
    pop = (np.arange(1000) / 999.0)[:, None]                     # D = 1: a child is a parent
    fit = np.where(np.arange(1000) >= 500, 0.75, 0.25)
    rng = np.random.default_rng(1)
    kids = np.concatenate([next_generation(pop, fit, rng=rng, mutation_sd=0.0)
                           for _ in range(20)])
    share = np.mean(_parents_of(kids) >= 500)
    assert share == pytest.approx(0.75, abs=0.02)                # roulette on M
    kids = np.concatenate([next_generation(pop, fit, rng=rng, mutation_sd=0.0,
                                           selection="rank", pressure=1.5)
                           for _ in range(20)])
    # mean ranks 249.5 and 749.5 -> weights 0.75 and 1.25
    assert np.mean(_parents_of(kids) >= 500) == pytest.approx(0.625, abs=0.02)


@pytest.mark.parametrize("selection", ["fitness", "rank"])
@pytest.mark.parametrize("value", [0.5, 0.0])
def test_equal_fitness_selects_uniformly(selection, value):
    pop = (np.arange(1000) / 999.0)[:, None]
    rng = np.random.default_rng(2)
    kids = np.concatenate([next_generation(pop, np.full(1000, value), rng=rng,
                                           mutation_sd=0.0, selection=selection)
                           for _ in range(20)])
    counts = np.bincount(_parents_of(kids), minlength=1000)
    assert np.mean(_parents_of(kids) >= 500) == pytest.approx(0.5, abs=0.02)
    assert counts.max() < 60                                     # expected 20 each


def test_uniform_crossover_takes_each_gene_from_either_parent():
    pop = np.vstack([np.zeros(8), np.ones(8)])                   # parents differ in all genes
    rng = np.random.default_rng(3)
    kids = np.concatenate([next_generation(pop, np.ones(2), rng=rng, mutation_sd=0.0)
                           for _ in range(10000)])
    assert set(np.unique(kids)) == {0.0, 1.0}
    ones = kids.sum(axis=1)
    mixed = kids[(ones > 0) & (ones < 8)]
    # parents differ with probability 1/2; then every gene is a fair coin
    assert len(mixed) / len(kids) == pytest.approx(0.5 * (1 - 2 / 256), abs=0.01)
    assert mixed.mean(axis=0) == pytest.approx(np.full(8, 0.5), abs=0.015)
    corr = np.corrcoef(mixed[:, 0], mixed[:, 1])[0, 1]
    assert abs(corr) < 0.03                                      # genes drawn independently


def test_mutation_sd_and_clipping():
    rng = np.random.default_rng(4)
    kids = next_generation(np.full((20000, 8), 0.5), np.ones(20000), rng=rng)
    delta = kids - 0.5
    assert delta.std() == pytest.approx(0.1, rel=0.01)
    assert abs(delta.mean()) < 0.002
    kids = next_generation(np.full((20000, 8), 0.95), np.ones(20000), rng=rng)
    assert kids.min() >= 0.0 and kids.max() <= 1.0
    assert np.mean(kids == 1.0) == pytest.approx(0.3085, abs=0.01)   # P(N(0,1) > 0.5)
    same = next_generation(np.full((5, 3), 0.2), np.ones(5), rng=rng, mutation_sd=0.0)
    assert np.array_equal(same, np.full((5, 3), 0.2))


def test_next_generation_is_reproducible_and_leaves_inputs_alone():
    pop = np.random.default_rng(5).random((100, 8))
    fit = np.linspace(0, 1, 100)
    before = pop.copy()
    a = next_generation(pop, fit, rng=np.random.default_rng(9))
    b = next_generation(pop, fit, rng=np.random.default_rng(9))
    assert np.array_equal(a, b) and a.shape == (100, 8) and a.dtype == np.float64
    assert np.array_equal(pop, before)
    with pytest.raises(ValueError):
        next_generation(pop, fit[:5], rng=np.random.default_rng(0))
    with pytest.raises(ValueError):
        next_generation(pop, fit, rng=np.random.default_rng(0), selection="tournament")
    with pytest.raises(ValueError):
        next_generation(pop, -fit, rng=np.random.default_rng(0))


# --------------------------------------------------------------- display
def test_select_display_takes_the_fittest_and_keeps_them_apart():
    rng = np.random.default_rng(6)
    centres = rng.random((12, 8))
    pop = np.repeat(centres, 10, axis=0) + rng.normal(0, 0.003, (120, 8))
    fit = rng.random(120)
    idx = select_display(pop, fit, k=9, min_distance=0.05)
    assert idx.dtype == np.int64 and len(set(idx.tolist())) == 9
    assert idx[0] == np.argmax(fit)
    assert np.all(np.diff(fit[idx]) <= 0)                        # fittest first
    clusters = idx // 10
    assert len(set(clusters.tolist())) == 9                      # one per cluster
    # each shown individual is the fittest of its cluster
    for i in idx:
        c = i // 10
        assert fit[i] == fit[c * 10:(c + 1) * 10].max()


def test_select_display_relaxes_and_still_returns_distinct_genomes():
    rng = np.random.default_rng(7)
    pop = np.repeat(rng.random((3, 8)), 5, axis=0) + rng.normal(0, 1e-3, (15, 8))
    idx = select_display(pop, rng.random(15), k=9, min_distance=0.2)
    assert len(set(idx.tolist())) == 9
    assert len(set(map(tuple, pop[idx].tolist()))) == 9
    # identical genomes: still k indices, no crash
    idx = select_display(np.zeros((12, 4)), np.zeros(12), k=9)
    assert len(set(idx.tolist())) == 9
    with pytest.raises(ValueError):
        select_display(np.zeros((5, 4)), np.zeros(5), k=9)


def test_select_display_skips_excluded_genomes():
    pop = np.array([[0.5, 0.5], [0.51, 0.5], [0.9, 0.1], [0.1, 0.9]])
    fit = np.array([1.0, 0.9, 0.5, 0.4])
    idx = select_display(pop, fit, k=2, min_distance=0.05, exclude=pop[:1])
    assert idx.tolist() == [2, 3]


def test_candidates_are_distinct_and_apart():
    space = ParameterSpace.segmentation()
    ga = InteractiveGA(space, seed=11)
    judge = _simulated_user(np.full(8, 0.3))
    for _ in range(10):
        genomes = np.stack([c.genome for c in ga.candidates])
        assert len(genomes) == 9
        assert len({c.id for c in ga.candidates}) == 9
        d = _rms(genomes[:, None, :], genomes[None, :, :])
        off = d[~np.eye(9, dtype=bool)]
        assert off.min() >= 0.05
        ga.rate(*judge(ga.candidates))


# ---------------------------------------------------------- the session
def _ratings(ga, n, seed=0):
    """Rate n times with a fixed, arbitrary rater; returns the (id, score) list."""
    rng = np.random.default_rng(seed)
    done = []
    for _ in range(n):
        c = ga.candidates[int(rng.integers(len(ga.candidates)))]
        score = float(np.round(rng.uniform(-1, 1), 3))
        ga.rate(c.id, score)
        done.append((c.id, score))
    return done


def _genomes(ga):
    return np.stack([c.genome for c in ga.candidates])


def test_candidate_ids_and_generation():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=1, population_size=200)
    assert ga.generation == 0
    assert [c.id for c in ga.candidates] == [f"g0c{i}" for i in range(9)]
    new = ga.rate("g0c4", 0.5)
    assert ga.generation == 1 and [c.id for c in new] == [f"g1c{i}" for i in range(9)]
    r = ga.ratings[-1]
    assert (r.candidate_id, r.score, r.generation) == ("g0c4", 0.5, 0)
    assert r.genome.shape == (8,) and r.genome.dtype == np.float64
    hist = ga.fitness_history
    assert [h.generation for h in hist] == [0, 1]
    assert hist[0].mean == hist[0].best == 0.5
    assert 0.5 <= hist[1].mean <= hist[1].best <= 1.0


def test_determinism():
    space = ParameterSpace.segmentation()
    a = InteractiveGA(space, seed=42)
    b = InteractiveGA(space, seed=42)
    assert np.array_equal(_genomes(a), _genomes(b))
    ratings = _ratings(a, 6)
    for cid, score in ratings:
        b.rate(cid, score)
    assert np.array_equal(_genomes(a), _genomes(b))
    assert np.array_equal(a.population, b.population)
    c = InteractiveGA(space, seed=43)
    assert not np.array_equal(_genomes(a.__class__(space, seed=42)), _genomes(c))
    for cid, score in ratings:
        c.rate(cid, score)
    assert not np.array_equal(_genomes(a), _genomes(c))


def test_undo_restores_exactly():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=5)
    _ratings(ga, 4)
    before = (ga.generation, _genomes(ga), ga.population, [c.id for c in ga.candidates],
              [h.to_dict() for h in ga.fitness_history], len(ga.ratings), ga.to_dict())
    nxt = ga.rate(ga.candidates[2].id, 0.8)
    after_first = np.stack([c.genome for c in nxt])
    ga.undo()
    assert ga.generation == before[0]
    assert np.array_equal(_genomes(ga), before[1])
    assert np.array_equal(ga.population, before[2])
    assert [c.id for c in ga.candidates] == before[3]
    assert [h.to_dict() for h in ga.fitness_history] == before[4]
    assert len(ga.ratings) == before[5] and ga.to_dict() == before[6]
    ga.rate(ga.candidates[2].id, 0.8)                            # same rating, same result
    assert np.array_equal(_genomes(ga), after_first)
    fresh = InteractiveGA(ParameterSpace.segmentation(), seed=1, population_size=50)
    with pytest.raises(ValueError):
        fresh.undo()


def test_to_dict_from_dict_continues_identically():
    space = ParameterSpace.for_style(PRESETS["expressionist"].style)
    ga = InteractiveGA(space, seed=7, population_size=300, around=PRESETS["expressionist"].style)
    _ratings(ga, 5)
    state = json.loads(json.dumps(ga.to_dict()))
    assert "population" not in state                             # regenerated by replay
    again = InteractiveGA.from_dict(state)
    assert again.generation == ga.generation == 5
    assert np.array_equal(_genomes(again), _genomes(ga))
    assert np.array_equal(again.population, ga.population)
    assert [h.to_dict() for h in again.fitness_history] == \
        [h.to_dict() for h in ga.fitness_history]
    for cid, score in _ratings(ga, 3, seed=1):
        again.rate(cid, score)
    assert np.array_equal(_genomes(again), _genomes(ga))
    assert again.to_dict() == ga.to_dict()
    assert space.decode(again.best()) == space.decode(ga.best())


def test_from_dict_rejects_tampered_state():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=3, population_size=100)
    _ratings(ga, 2)
    state = json.loads(json.dumps(ga.to_dict()))
    state["ratings"][0]["genome"][0] += 1e-9
    with pytest.raises(ValueError, match="replay"):
        InteractiveGA.from_dict(state)
    state = json.loads(json.dumps(ga.to_dict()))
    state["seed"] = 4
    with pytest.raises(ValueError):
        InteractiveGA.from_dict(state)
    with pytest.raises(ValueError):
        InteractiveGA.from_dict({"format": 99})


def test_stale_candidate():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=2, population_size=100)
    ga.rate("g0c0", 0.3)
    for bad in ("g0c1", "g2c0", "g1c9", "nonsense"):
        with pytest.raises(StaleCandidate):
            ga.rate(bad, 0.3)
    assert issubclass(StaleCandidate, ValueError)
    assert ga.generation == 1 and len(ga.ratings) == 1


@pytest.mark.parametrize("score", [float("nan"), 1.5, -1.01, float("inf"), True, "0.5", None])
def test_bad_scores_are_rejected(score):
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=2, population_size=100)
    with pytest.raises(ValueError):
        ga.rate("g0c0", score)
    assert ga.generation == 0 and ga.ratings == ()


def test_scores_at_the_ends_are_accepted():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=2, population_size=100)
    ga.rate("g0c0", -1)
    ga.rate("g1c0", 1.0)
    assert [r.score for r in ga.ratings] == [-1.0, 1.0]


def test_converged():
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=0)
    assert not ga.converged()
    judge = _simulated_user(np.full(8, 0.7))
    _session(ga, judge, 4)
    assert not ga.converged(window=5, threshold=1.0)             # too few generations
    _session(ga, judge, 1)
    assert ga.converged(window=5, threshold=1.0)
    assert not ga.converged(window=5, threshold=0.0)
    with pytest.raises(ValueError):
        ga.converged(window=0)



def test_converged_is_has_converged_of_the_fitness_history():
    """One stopping rule: the GA's and the one a server applies to stored statistics."""
    from painter.search import has_converged

    ga = InteractiveGA(ParameterSpace.segmentation(), seed=4, population_size=100)
    judge = _simulated_user(np.full(8, 0.3))
    for _ in range(8):
        stored = [s.to_dict() for s in ga.fitness_history]
        for window, threshold in ((5, 0.02), (3, 1.0), (1, 0.5)):
            assert has_converged(stored, window=window, threshold=threshold) \
                == ga.converged(window=window, threshold=threshold)
        assert has_converged(ga.fitness_history) == ga.converged()
        _session(ga, judge, 1)

def test_mean_fitness_rises_like_fig10():
    target = np.random.default_rng(8).random(8)
    ga = _session(InteractiveGA(ParameterSpace.segmentation(), seed=8),
                  _simulated_user(target), 25)
    hist = ga.fitness_history
    assert len(hist) == 26
    assert hist[25].mean > hist[1].mean + 0.01
    assert all(0 <= h.mean <= h.best <= 1 for h in hist)


def test_simulated_non_expert_reaches_the_target():
    rng = np.random.default_rng(2024)
    targets = rng.random((10, 8))
    shown_hits = best_hits = 0
    for i, target in enumerate(targets):
        ga = InteractiveGA(ParameterSpace.segmentation(), seed=100 + i)
        judge = _simulated_user(target)
        closest = _rms(_genomes(ga), target).min()
        for _ in range(25):
            ga.rate(*judge(ga.candidates))
            closest = min(closest, _rms(_genomes(ga), target).min())
        shown_hits += closest <= 0.15
        best_hits += _rms(ga.best(), target) <= 0.15
    assert shown_hits >= 7
    assert best_hits >= 7


def test_a_rating_fits_the_model_once(monkeypatch):
    """Speed without a wall clock (bench/bench_evolve.py times it): each rating fits the
    preference model once, however often the session reads it while breeding and showing."""
    import painter.search.session as session

    fits = []
    real = session.PreferenceModel

    def counting(*args, **kwargs):
        fits.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(session, "PreferenceModel", counting)
    ga = InteractiveGA(ParameterSpace.segmentation(), seed=1)
    judge = _simulated_user(np.full(8, 0.4))
    assert len(fits) == 1                                        # the prior
    _session(ga, judge, 10)
    ga.best(), ga.model(ga.population), ga.candidates
    assert len(fits) == 11
    ga.undo()
    ga.best()
    assert len(fits) == 12                                       # refitted after the undo


# ------------------------------------------------------ parameter spaces
def test_segmentation_space():
    space = ParameterSpace.segmentation()
    # p1..p8 in the order of seed 000 §3.1.
    assert space.names == (
        "colour_jitter", "max_bend", "turbulence", "pleasure", "arousal", "jaggedness",
        "undulation", "dampening")
    g = np.linspace(0, 1, 8)
    params = space.decode(g)
    assert params == dict(zip(space.names, g.tolist()))
    assert np.array_equal(space.encode(params), g)
    with pytest.raises(ValueError):
        space.encode({"pleasure": 0.5})
    with pytest.raises(ValueError):
        space.decode(np.zeros(7))
    with pytest.raises(ValueError):
        space.decode(np.full(8, np.nan))
    assert ParameterSpace.from_dict(space.to_dict()) == space


def test_seed_population():
    space = ParameterSpace.segmentation()
    rng = np.random.default_rng(0)
    pop = space.seed_population(rng, 1000)
    assert pop.shape == (1000, 8) and pop.dtype == np.float64
    assert pop.min() >= 0 and pop.max() <= 1 and pop.std() == pytest.approx(0.2887, abs=0.01)
    centre = np.full(8, 0.5)
    cloud = space.seed_population(rng, 5000, around=centre, spread=0.15)
    assert cloud.mean(axis=0) == pytest.approx(centre, abs=0.01)
    assert cloud.std(axis=0) == pytest.approx(np.full(8, 0.15), rel=0.05)
    edge = space.seed_population(rng, 100, around=np.zeros(8))
    assert edge.min() == 0.0 and edge.max() <= 1.0


def test_style_space_defaults():
    space = ParameterSpace.for_style(Style())
    info = {i["name"]: i for i in Style.parameter_info()}
    expected = tuple(n for n, i in info.items()
                     if i["ga_min"] < i["ga_max"] and n != "light_azimuth")
    assert space.names == expected and "light_azimuth" not in space.names
    assert space.dim == len(expected) == 28
    sub = ParameterSpace.for_style(Style(), names=["opacity", "layers"])
    assert sub.names == ("opacity", "layers") and sub.integer == (False, True)
    with pytest.raises(StyleError):
        ParameterSpace.for_style(Style(), names=["no_such_field"])
    with pytest.raises(StyleError):
        ParameterSpace.for_style({"opacity": 1.0})
    assert ParameterSpace.from_dict(json.loads(json.dumps(space.to_dict()))) == space


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_style_space_round_trips_presets(name):
    style = PRESETS[name].style
    space = ParameterSpace.for_style(style)
    genome = space.encode(style)
    assert genome.shape == (space.dim,) and genome.min() >= 0 and genome.max() <= 1
    back = space.decode(genome)
    assert isinstance(back, Style)
    for field in space.names:
        a, b = getattr(back, field), getattr(style, field)
        if isinstance(b, int):
            assert a == b
        else:
            assert a == pytest.approx(b, rel=1e-9, abs=1e-9)
    # another preset's values, read in this preset's space, land nearby too
    other = PRESETS["impressionist"].style
    again = space.decode(space.encode(other))
    for i, field in enumerate(space.names):
        lo, hi = space.low[i], space.high[i]
        expected = min(max(getattr(other, field), lo), hi)
        assert getattr(again, field) == pytest.approx(expected, abs=0.5 if space.integer[i]
                                                      else 1e-9)


def test_style_decode_always_valid():
    rng = np.random.default_rng(10)
    for name in ("impressionist", "van-gogh", "pointillist"):
        space = ParameterSpace.for_style(PRESETS[name].style)
        genomes = np.vstack([rng.random((300, space.dim)), np.zeros(space.dim),
                             np.ones(space.dim), rng.integers(0, 2, (50, space.dim))])
        for g in genomes:
            style = space.decode(g)
            assert isinstance(style, Style)
            assert style.min_length <= style.max_length
            assert style.stroke_size / 2 ** style.layers >= 0.5
            for i, field in enumerate(space.names):
                lo, hi = space.bounds[i]
                assert lo <= getattr(style, field) <= hi
    # the corner that breaks both joint constraints
    space = ParameterSpace.for_style(Style(), names=["stroke_size", "layers", "min_length",
                                                     "max_length"])
    style = space.decode([0.0, 1.0, 1.0, 0.0])
    assert (style.stroke_size, style.layers, style.min_length, style.max_length) == (2.0, 2, 0, 0)


def test_evolution_around_a_preset_starts_from_it():
    style = PRESETS["van-gogh"].style
    space = ParameterSpace.for_style(style)
    ga = InteractiveGA(space, seed=3, population_size=400, around=style)
    first = ga.candidates[0]
    assert first.id == "g0c0" and np.array_equal(first.genome, space.encode(style))
    assert space.decode(first.genome) == space.decode(space.encode(style))
    pop = ga.population
    assert _rms(pop, space.encode(style)).mean() < 0.2          # a cloud, not uniform
    _ratings(ga, 3)
    assert all(isinstance(space.decode(c.genome), Style) for c in ga.candidates)


def test_select_display_orders_by_fitness_after_relaxing():
    pop = np.array([[0.5, 0.5], [0.52, 0.5], [0.9, 0.9]])
    idx = select_display(pop, np.array([1.0, 0.9, 0.1]), k=3, min_distance=0.1)
    assert idx.tolist() == [0, 1, 2]                             # 1 joined in the relaxed pass
