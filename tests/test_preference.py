"""The Gaussian-process preference model, its batch choice, and the simulated users (issue 15)."""

import json

import numpy as np
import pytest

from painter.search import InteractiveGA, ParameterSpace, fitness, select_display
from painter.search.preference import (
    PreferenceModel,
    expected_improvement,
    select_batch,
)
from painter.search.simulated import (
    USER_TYPES,
    SimulatedUser,
    make_user,
    rms_distance,
    run_session,
)
from painter.style import PRESETS

SEG = ParameterSpace.segmentation()


def _pairwise_rms(genomes):
    g = np.asarray(genomes)
    d = np.sqrt(np.mean((g[:, None, :] - g[None, :, :]) ** 2, axis=2))
    return d[~np.eye(len(g), dtype=bool)]


# ------------------------------------------------------------- the model
def test_prior_without_ratings():
    m = PreferenceModel(np.empty((0, 3)), [])
    mean, sd = m.predict(np.random.default_rng(0).random((5, 3)))
    assert np.all(mean == 0.0) and np.all(sd == pytest.approx(0.5))


def test_a_negative_rating_lowers_the_model_near_the_rated_genome():
    rng = np.random.default_rng(1)
    q = rng.random((1, 8))
    m = PreferenceModel(q, [-0.8])
    near = np.clip(q + 0.03 * rng.standard_normal((20, 8)), 0, 1)
    far = rng.random((200, 8))
    far = far[rms_distance(far, q[0]) > 0.45]
    mean_near, _ = m.predict(near)
    mean_far, _ = m.predict(far)
    assert mean_near.max() < -0.5                   # close to the rating
    assert mean_far.mean() > mean_near.max() + 0.3  # elsewhere stays nearer neutral
    # and the same for eq 15, for comparison
    assert fitness(near, q, [-0.8]).max() < fitness(far, q, [-0.8]).min()


def test_negative_ratings_alone_say_which_way_is_better():
    """Two bad ratings, one less bad: the model prefers the side of the less bad one."""
    a, b = np.full((1, 4), 0.2), np.full((1, 4), 0.6)
    m = PreferenceModel(np.vstack([a, b]), [-0.9, -0.3])
    mean, _ = m.predict(np.vstack([np.full(4, 0.1), np.full(4, 0.7)]))
    assert mean[1] > mean[0]


def test_noise_is_learnt_from_inconsistent_ratings():
    rng = np.random.default_rng(2)
    x = rng.random((40, 3))
    clean = 1 - 2 * rms_distance(x, np.full(3, 0.5))
    calm = PreferenceModel(x, np.clip(clean, -1, 1))
    shaky = PreferenceModel(x, np.clip(clean + rng.normal(0, 0.4, 40), -1, 1))
    assert shaky.noise > calm.noise


def test_the_noise_prior_keeps_a_few_noisy_ratings_from_being_read_as_exact():
    """Six ratings of a rater with sd 0.25 of error, 30 times: the marginal likelihood alone
    often calls them noiseless (and the model then bends through every error); with the prior
    it hardly ever does, and predicts the rater's true opinion no worse."""
    rng = np.random.default_rng(11)
    exact = {"plain": 0, "prior": 0}
    error = {"plain": 0.0, "prior": 0.0}
    for _ in range(30):
        target, x, z = rng.random(8), rng.random((6, 8)), rng.random((100, 8))
        truth = 1 - 2 * np.clip(rms_distance(z, target) / 0.8, 0, 1)
        y = np.clip(1 - 2 * rms_distance(x, target) / 0.8 + rng.normal(0, 0.25, 6), -1, 1)
        for name, model in (("plain", PreferenceModel(x, y, noise_prior=None)),
                            ("prior", PreferenceModel(x, y))):
            exact[name] += model.noise / model.signal < 0.05
            error[name] += float(np.mean((model.predict(z)[0] - truth) ** 2))
    assert exact["plain"] >= 5 and exact["prior"] <= 1, exact
    assert error["prior"] <= 1.1 * error["plain"], error
    with pytest.raises(ValueError, match="noise_prior"):
        PreferenceModel(np.empty((0, 8)), [], noise_prior=(0.0, 1.0))
    with pytest.raises(ValueError, match="noise_prior"):
        InteractiveGA(SEG, seed=1, noise_prior="wide")


def test_the_fast_hyper_parameter_choice_is_that_of_scoring_every_triple_by_cholesky():
    """Stored sessions replay only if every fit chooses as before: the eigendecomposition
    shortlist must pick the very triple the exhaustive Cholesky loop picks, ties (one rating)
    included, and so give the same predictions bit for bit."""
    import math

    from painter.search import preference as pm

    def exhaustive(x, y, noise_prior, prior_mean):
        d2, trend, dim = pm._sq_dist(x, x), pm._trend(x, x), x.shape[1]
        noise = pm._log_prior(noise_prior, pm.NOISE_RATIOS)
        best = None
        for scale in pm.LENGTH_SCALES:
            local = np.exp(-d2 / (2.0 * dim * scale * scale))
            prior = -0.5 * (math.log(scale / pm._SCALE_PRIOR[0]) / pm._SCALE_PRIOR[1]) ** 2
            for weight in pm.TREND_WEIGHTS:
                for ratio in pm.NOISE_RATIOS:
                    fit = pm._fit(local + weight * trend, y, ratio, prior_mean)
                    if fit is not None and (best is None or fit[0] + prior + noise[ratio] > best[0]):
                        best = (fit[0] + prior + noise[ratio], scale, weight, ratio, fit[2], fit[4])
        return best[1:]

    rng = np.random.default_rng(8)
    for n in (1, 1, 2, 3, 7, 15, 28):
        x = rng.random((n, 8))
        y = np.clip(rng.normal(0, 0.6, n), -1, 1)
        for noise_prior, prior_mean in ((None, 0.0), (pm.NOISE_PRIOR, 0.0), (pm.NOISE_PRIOR, None)):
            m = PreferenceModel(x, y, noise_prior=noise_prior, prior_mean=prior_mean)
            scale, weight, ratio, signal, alpha = exhaustive(x, y, noise_prior, prior_mean)
            assert (m.length_scale, m.trend_weight, m.noise, m.signal) == \
                (scale, weight, ratio * signal, signal)
            assert np.array_equal(m._alpha, alpha)


def test_sessions_searched_before_the_noise_prior_replay_without_it():
    ga = InteractiveGA(SEG, seed=6, population_size=120, noise_prior=None)
    for cid, score in (("g0c2", 0.6), ("g1c4", -0.4), ("g2c0", 0.3)):
        ga.rate(cid, score)
    state = json.loads(json.dumps(ga.to_dict()))
    del state["options"]["noise_prior"]                 # as written before the option
    again = InteractiveGA.from_dict(state)
    assert again.options["noise_prior"] is None
    assert [c.genome.tolist() for c in again.candidates] == \
        [c.genome.tolist() for c in ga.candidates]
    # a new session has the prior, and its state keeps it
    fresh = InteractiveGA(SEG, seed=6, population_size=120)
    assert InteractiveGA.from_dict(fresh.to_dict()).options["noise_prior"] == [0.25, 1.0]


def test_expected_improvement():
    ei = expected_improvement(np.array([0.0, 0.5, 0.5]), np.array([0.0, 0.0, 0.2]),
                              incumbent=0.2)
    assert ei[0] == 0.0 and ei[1] == pytest.approx(0.3) and ei[2] > 0.3


@pytest.mark.parametrize("acquisition", ["mixed", "ucb", "ei", "ts"])
def test_select_batch_keeps_picks_apart_and_starts_with_the_best_guess(acquisition):
    rng = np.random.default_rng(3)
    rated = rng.random((6, 8))
    model = PreferenceModel(rated, rng.uniform(-1, 1, 6))
    pool = rng.random((500, 8))
    idx = select_batch(pool, model, k=9, acquisition=acquisition, min_distance=0.1,
                       exclude=rated, rng=0)
    assert idx.dtype == np.int64 and len(set(idx.tolist())) == 9
    assert idx[0] == np.argmax(model.predict(pool)[0])
    assert _pairwise_rms(pool[idx]).min() >= 0.1
    assert rms_distance(pool[idx][:, None, :].repeat(6, 1).reshape(-1, 8),
                        np.zeros(8)).size == 54
    d_rated = np.sqrt(np.mean((pool[idx][:, None] - rated[None]) ** 2, axis=2))
    assert d_rated.min() >= 0.1
    with pytest.raises(ValueError):
        select_batch(pool, model, acquisition="greedy")


# --------------------------------------------------------- the sessions
def _median_reach(kind, *, n, model="gp", budget=25, random_display=False, **options):
    targets = np.random.default_rng(2024).random((n, 8))
    counts = []
    for i, target in enumerate(targets):
        user = make_user(kind, target)
        if random_display:
            counts.append(_random_display(user, budget, seed=i))
            continue
        ga = InteractiveGA(SEG, seed=100 + i, model=model, population_size=400, **options)
        r = run_session(ga, user, max_ratings=budget, rng=i)
        counts.append(budget + 1 if r["ratings"] is None else r["ratings"])
    return float(np.median(counts))


def _random_display(user, budget, seed):
    """Ratings until one of nine uniform random genomes lies within 0.15 (no search)."""
    rng = np.random.default_rng(seed)
    for n in range(budget + 1):
        if rms_distance(rng.random((9, 8)), user.target).min() <= 0.15:
            return n
    return budget + 1


def test_a_harsh_user_does_better_than_random_display():
    searched = _median_reach("harsh", n=6)
    assert searched <= 20
    assert searched < _median_reach("harsh", n=6, random_display=True)


def test_a_worst_only_rater_still_converges():
    """Only ever the candidate it likes least, so nearly every rating is negative."""
    assert _median_reach("worst-only", n=6) <= 20


def test_a_noisy_rater_converges():
    assert _median_reach("noisy", n=6) <= 20


def test_the_grid_stays_varied_over_15_rounds():
    for kind in ("lenient", "noisy", "best-only"):
        user = make_user(kind, np.random.default_rng(5).random(8))
        ga = InteractiveGA(SEG, seed=5)
        rng = np.random.default_rng(0)
        for _ in range(15):
            assert _pairwise_rms([c.genome for c in ga.candidates]).min() >= 0.08
            ga.rate(*user.judge(ga.candidates, rng))
        assert _pairwise_rms([c.genome for c in ga.candidates]).min() >= 0.08


def test_eq15_remains_selectable_and_is_the_papers_model():
    ga = InteractiveGA(SEG, seed=9, model="eq15", population_size=300)
    assert ga.model_name == "eq15" and ga.options["model"] == "eq15"
    ga.rate("g0c3", -0.5)
    rated = np.stack([r.genome for r in ga.ratings])
    pop = ga.population
    fit = fitness(pop, rated, [-0.5], sigma=0.1 * np.sqrt(8))
    shown = select_display(pop, fit, k=9, min_distance=0.05, exclude=rated)
    assert np.array_equal(np.stack([c.genome for c in ga.candidates]), pop[shown])
    assert np.allclose(ga.model(pop), fit)
    gp = InteractiveGA(SEG, seed=9, population_size=300)
    assert gp.model_name == "gp"
    with pytest.raises(ValueError, match="model"):
        InteractiveGA(SEG, seed=9, model="bayes")
    with pytest.raises(ValueError, match="acquisition"):
        InteractiveGA(SEG, seed=9, acquisition="greedy")


def test_state_of_format_1_replays_as_eq15():
    ga = InteractiveGA(SEG, seed=4, model="eq15", population_size=100)
    for cid, score in (("g0c1", 0.4), ("g1c7", -0.2)):
        ga.rate(cid, score)
    state = json.loads(json.dumps(ga.to_dict()))
    state["format"] = 1
    for key in ("model", "acquisition", "beta", "noise_prior"):
        del state["options"][key]
    again = InteractiveGA.from_dict(state)
    assert again.model_name == "eq15"
    assert [c.genome.tolist() for c in again.candidates] == \
        [c.genome.tolist() for c in ga.candidates]


def test_several_ratings_at_once_literal_settings_undo_and_replay():
    space = ParameterSpace.for_style(PRESETS["impressionist"].style)
    ga = InteractiveGA(space, seed=3, population_size=200)
    ga.rate_many([("g0c0", 0.5), ("g0c4", -0.7), ("g0c8", 0.1)])
    assert ga.generation == 1 and len(ga.ratings) == 3
    assert {r.generation for r in ga.ratings} == {0}
    expert = PRESETS["impressionist"].style.replace(opacity=0.5)
    ga.rate_genome(expert, 0.9)                       # settings typed literally
    assert ga.ratings[-1].candidate_id is None
    assert np.array_equal(ga.ratings[-1].genome, space.encode(expert))
    ga.rate("g2c1", 0.2)
    state = json.loads(json.dumps(ga.to_dict()))
    again = InteractiveGA.from_dict(state)
    assert again.to_dict() == ga.to_dict()
    ga.undo()
    ga.undo()
    assert ga.generation == 1 and len(ga.ratings) == 3   # one step: all three ratings
    ga.undo()
    assert ga.generation == 0 and ga.ratings == ()
    with pytest.raises(ValueError, match="twice"):
        ga.rate_many([("g0c0", 0.5), ("g0c0", -0.5)])
    with pytest.raises(ValueError):
        ga.rate_many([])
    assert ga.generation == 0 and ga.ratings == ()


def test_any_registered_painter_can_be_searched():
    from painter.painters.registry import available_painters

    for name, spec in available_painters().items():
        space = ParameterSpace.for_painter(name)
        target = np.random.default_rng(7).random(space.dim)
        ga = InteractiveGA(space, seed=1, population_size=200)
        user = make_user("harsh", target)
        rng = np.random.default_rng(0)
        start = rms_distance(ga.best(), target)[0]
        for _ in range(12):
            ga.rate(*user.judge(ga.candidates, rng))
        assert isinstance(space.decode(ga.best()), (dict, spec.params))
        assert rms_distance([c.genome for c in ga.candidates], target).min() < start


def test_simulated_users():
    target = np.full(4, 0.5)
    genomes = np.array([[0.5] * 4, [0.7] * 4, [0.9] * 4, [1.0] * 4])
    cands = [type("C", (), {"id": f"c{i}", "genome": g}) for i, g in enumerate(genomes)]
    lenient = make_user("lenient", target)
    assert lenient.true_scores(genomes).tolist() == pytest.approx([1.0, 0.5, 0.0, -0.25])
    assert lenient.judge(cands) == ("c0", 1.0)                 # strongest feeling
    assert make_user("worst-only", target).judge(cands)[0] == "c3"
    assert make_user("best-only", target).judge(cands)[0] == "c0"
    harsh = make_user("harsh", target)
    assert harsh.true_scores(genomes)[2:].tolist() == pytest.approx([-0.6, -1.0])  # clipped
    extreme = make_user("extreme", target)
    assert extreme.judge(cands)[1] in (-1.0, 1.0)
    noisy = make_user("noisy", target)
    scores = {noisy.judge(cands, rng)[1] for rng in range(20)}
    assert len(scores) > 1
    custom = SimulatedUser(kind="painting", target=target, distance=lambda g: g[:, 0])
    assert custom.distances(genomes).tolist() == genomes[:, 0].tolist()
    assert set(USER_TYPES) >= {"lenient", "harsh", "noisy", "best-only", "worst-only"}
    with pytest.raises(ValueError):
        make_user("grumpy", target)
    with pytest.raises(ValueError):
        SimulatedUser(kind="x", target=target, pick="median")
