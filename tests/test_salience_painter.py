"""The salience-adaptive painter and its genetic search (seed 000 §2.2.2-2.2.4)."""

import json

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, shape_id

from painter.errors import PaintingCancelled, StyleError
from painter.order import salience_order, stroke_salience
from painter.painters.registry import get_painter, paint_with
from painter.painters.salience import (
    GAState,
    Genome,
    SalienceGA,
    SalienceParams,
    analyse,
    evaluate_genome,
    evolve,
    fitness,
    grow_strokes,
    local_evaluator,
    pack_edges,
    plan_strokes,
    random_genome,
)
from painter.painters.salience.evolve import crossover, mutate
from painter.salience import SalienceError, measure_salience

SMALL = SalienceParams(strokes=1500)


@pytest.fixture(scope="module")
def coffee_analysis():
    from skimage import data, transform

    img = transform.resize(data.coffee(), (61, 83), anti_aliasing=True).astype(np.float32)
    return analyse(img, SMALL)


# ------------------------------------------------------------ one pass
def test_registered_with_presets_and_options():
    spec = get_painter("salience")
    assert spec.default_preset == "sketchy"
    assert {"sketchy", "detailed", "bold"} <= set(spec.presets)
    assert spec.options == {"lighting", "salience_model"}
    json.dumps(spec.to_dict())


@pytest.mark.parametrize("shape", ODD_SHAPES, ids=shape_id)
def test_paints_odd_photos_deterministically(photo_at, shape):
    img = photo_at(shape)
    before = img.copy()
    a = paint_with("salience", img, seed=3)
    b = paint_with("salience", img, seed=3)
    c = paint_with("salience", img, seed=4)
    assert np.array_equal(img, before)
    assert a.canvas.shape == shape + (3,) and a.canvas.dtype == np.float32
    assert a.to_png() == b.to_png()
    assert a.to_png() != c.to_png()
    assert a.painter == "salience" and len(a.strokes) > 10
    assert a.strokes.width == shape[1] and a.strokes.height == shape[0]
    # the painting resembles the photo
    assert np.abs(a.unlit - img).mean() < 0.12
    unlit = paint_with("salience", img, seed=3, lighting=False)
    assert np.array_equal(unlit.canvas, unlit.unlit)


def test_strokes_are_drawn_least_salient_first(coffee_analysis):
    genome = random_genome(coffee_analysis, SMALL, rng=np.random.default_rng(0))
    planned = plan_strokes(coffee_analysis, SMALL, genome)
    drawn = stroke_salience(planned.strokes.points, planned.strokes.offsets,
                            coffee_analysis.salience.salience)
    assert np.all(np.diff(drawn) >= -0.02)      # dense points vs knots: nearly sorted
    assert np.array_equal(np.sort(planned.salience), planned.salience[planned.order])


def test_salience_order_helper():
    sal = np.zeros((10, 10), np.float32)
    sal[:, 5:] = 1.0
    points = np.array([[8, 1], [1, 1], [2, 2], [9, 9]], np.float32)
    offsets = np.array([0, 1, 3, 4])
    assert np.allclose(stroke_salience(points, offsets, sal), [1.0, 0.0, 1.0])
    assert salience_order(points, offsets, sal).tolist() == [1, 0, 2]


def test_stroke_thickness_falls_as_salience_rises(coffee_analysis):
    params = SMALL.replace(style_strength=0.0)
    genome = random_genome(coffee_analysis, params, rng=np.random.default_rng(1))
    planned = plan_strokes(coffee_analysis, params, genome)
    radius = np.empty(len(genome), np.float32)
    radius[planned.order] = planned.strokes.radius
    sal = planned.salience
    order = np.argsort(sal, kind="stable")
    assert np.all(np.diff(radius[order]) <= 1e-5)
    assert radius[order[-1]] < radius[order[0]]
    s = coffee_analysis.scale
    assert radius.max() <= params.max_radius * s + 1e-4
    assert radius.min() >= params.min_radius * s - 1e-4


def test_hops_are_shorter_on_salient_seeds(coffee_analysis):
    h, w = coffee_analysis.shape
    sal = coffee_analysis.salience.salience
    flat = np.argwhere(sal < np.percentile(sal, 20))
    peak = np.argwhere(sal > np.percentile(sal, 95))
    params = SalienceParams(max_hops=3, colour_threshold=1.0, max_turn=180.0)

    def mean_hop(cells):
        seeds = cells[:, ::-1].astype(np.float32)
        knots, off = grow_strokes(coffee_analysis, params,
                                  Genome(seeds, np.arange(len(seeds), dtype=np.uint32)))
        steps = []
        for i in range(len(off) - 1):
            k = knots[off[i]:off[i + 1]]
            if len(k) > 1:
                steps.extend(np.hypot(*np.diff(k, axis=0).T))
        return np.mean(steps)

    assert mean_hop(peak) < 0.7 * mean_hop(flat)


def test_growth_stops_at_colour_changes():
    img = np.zeros((40, 60, 3), np.float32)
    img[:, 30:] = 1.0                      # a vertical edge: tangents run along it
    img[20:, :30] = 0.02
    params = SalienceParams(max_hops=20, colour_threshold=0.2, max_turn=180.0,
                            direction_noise=0.0)
    a = analyse(img, params)
    seeds = np.array([[10.0, 10.0]], np.float32)   # strokes in the flat left half
    knots, off = grow_strokes(a, params, Genome(seeds, np.array([7], np.uint32)))
    for x, y in knots:
        assert x < 30                        # never onto the white half


def test_genome_json_round_trip(coffee_analysis):
    g = random_genome(coffee_analysis, SMALL, rng=np.random.default_rng(2))
    again = Genome.from_dict(json.loads(json.dumps(g.to_dict())))
    assert again == g
    f1, e1 = evaluate_genome(coffee_analysis, SMALL, g)
    f2, e2 = evaluate_genome(coffee_analysis, SMALL, again)
    assert f1 == f2 and np.array_equal(e1, e2)
    with pytest.raises(StyleError, match="one key per seed"):
        Genome(np.zeros((3, 2)), np.zeros(2))


def test_fitness_is_eq_14():
    s = np.array([[0.0, 1.0], [0.5, 0.5]], np.float32)
    e = np.array([[0.0, 0.0], [0.5, 1.0]], np.float32)
    assert fitness(s, e) == pytest.approx(1 - (1 + 0.25) / 4)
    assert fitness(s, s) == 1.0


def test_unknown_model_is_a_clear_error(astronaut_small):
    with pytest.raises(SalienceError, match="'nope'"):
        paint_with("salience", astronaut_small, seed=0, salience_model="nope")


# ------------------------------------------------------------ operators
def test_crossover_keeps_each_parents_strokes_where_its_mask_holds_them(coffee_analysis):
    rng = np.random.default_rng(5)
    a = random_genome(coffee_analysis, SMALL, rng=rng)
    b = random_genome(coffee_analysis, SMALL, rng=rng)
    _, ea = evaluate_genome(coffee_analysis, SMALL, a)
    _, eb = evaluate_genome(coffee_analysis, SMALL, b)
    sal = coffee_analysis.salience.salience
    child, mask_a = crossover(a, b, ea, eb, sal, rng=rng, scale=coffee_analysis.scale)
    h, w = sal.shape

    def inside(g):
        c = np.clip(np.rint(g.seeds[:, 0]), 0, w - 1).astype(int)
        r = np.clip(np.rint(g.seeds[:, 1]), 0, h - 1).astype(int)
        return mask_a[r, c]

    want = Genome.concatenate([a.take(inside(a)), b.take(~inside(b))])
    assert child == want
    # where a alone fits the salience better (far from any b-preference), a's mask holds
    da, db = np.abs(sal - ea), np.abs(sal - eb)
    assert mask_a[(db > da)].mean() > mask_a[(da > db)].mean()
    assert 0 < mask_a.mean() < 1


def test_mutation_renews_strokes_in_about_four_percent(coffee_analysis):
    rng = np.random.default_rng(6)
    g = random_genome(coffee_analysis, SMALL, rng=rng)
    child, mask = mutate(g, coffee_analysis, SMALL, rng=rng, amount=0.04)
    assert 0.01 < mask.mean() < 0.08
    h, w = mask.shape
    c = np.clip(np.rint(g.seeds[:, 0]), 0, w - 1).astype(int)
    r = np.clip(np.rint(g.seeds[:, 1]), 0, h - 1).astype(int)
    kept = g.take(~mask[r, c])
    assert child.take(np.arange(len(kept))) == kept
    new = child.take(np.arange(len(kept), len(child)))
    c = np.clip(np.rint(new.seeds[:, 0]), 0, w - 1).astype(int)
    r = np.clip(np.rint(new.seeds[:, 1]), 0, h - 1).astype(int)
    assert mask[r, c].all()


# ------------------------------------------------------------ the search
def test_elites_keep_their_fitness(coffee_analysis):
    ga = SalienceGA(coffee_analysis, SMALL, population=10, generations=3, seed=1)
    ga.step()                                 # the first population
    before = ga.state
    ga.step()
    after = ga.state
    best_before = np.sort(before.fitness)[::-1][:1]
    assert after.fitness.max() >= best_before[0]
    assert after.population[0] == before.population[int(np.argmax(before.fitness))]
    assert after.fitness[0] == before.fitness.max()
    assert after.history[-1].best >= after.history[-2].best


def test_search_raises_the_best_fitness_on_a_photo(photo_at):
    img = photo_at((48, 64), "astronaut")
    result = evolve(img, SMALL, generations=5, population=8, seed=2, window=50)
    best = [s.best for s in result.history]
    assert len(best) == 6 and result.state.stopped == "generations"
    assert all(b2 >= b1 for b1, b2 in zip(best, best[1:]))
    assert best[-1] > best[0]
    assert result.painting.canvas.shape == (48, 64, 3)
    assert result.state.best_fitness == pytest.approx(best[-1])


def test_resume_gives_the_same_result(coffee_analysis):
    whole = SalienceGA(coffee_analysis, SMALL, population=6, generations=3, seed=9,
                       window=100)
    whole.run()
    first = SalienceGA(coffee_analysis, SMALL, population=6, generations=3, seed=9,
                       window=100)
    unscored = GAState.from_bytes(first.state.to_bytes())
    assert unscored.fitness is None and unscored.best is None
    first.step()
    first.step()
    data = first.state.to_bytes()
    assert GAState.from_bytes(data).to_bytes() == data
    resumed = SalienceGA.from_state(coffee_analysis, data)
    resumed.run()
    a, b = whole.state, resumed.state
    assert a.generation == b.generation == 3
    assert np.array_equal(a.fitness, b.fitness)
    assert all(x == y for x, y in zip(a.population, b.population))
    assert a.best == b.best and [s.best for s in a.history] == [s.best for s in b.history]
    assert whole.best_painting().to_png() == resumed.best_painting().to_png()


def test_evaluation_can_run_elsewhere(coffee_analysis):
    """A custom evaluate that ships genomes as JSON (as a task queue would)."""
    calls = []
    local = local_evaluator(coffee_analysis, SMALL)

    def remote(genomes):
        calls.append(len(genomes))
        wire = [json.dumps(g.to_dict()) for g in genomes]
        results = local([Genome.from_dict(json.loads(w)) for w in wire])
        return [(f, pack_edges(e)) for f, e in results]      # bytes back over the wire

    a = SalienceGA(coffee_analysis, SMALL, population=5, generations=2, seed=4,
                   evaluate=remote)
    a.run()
    b = SalienceGA(coffee_analysis, SMALL, population=5, generations=2, seed=4)
    b.run()
    assert calls == [5, 4, 4]              # the first population, then the children only
    assert np.array_equal(a.state.fitness, b.state.fitness)


def test_bad_evaluations_are_refused(coffee_analysis):
    def wrong_shape(genomes):
        return [(0.5, np.zeros((3, 3), np.float32)) for _ in genomes]

    ga = SalienceGA(coffee_analysis, SMALL, population=4, generations=1, evaluate=wrong_shape)
    with pytest.raises(SalienceError, match=r"shape \(3, 3\)"):
        ga.step()
    ga = SalienceGA(coffee_analysis, SMALL, population=4, generations=1,
                    evaluate=lambda genomes: [])
    with pytest.raises(SalienceError, match="0 results for 4 genomes"):
        ga.step()


def test_convergence_and_cancel(coffee_analysis):
    ga = SalienceGA(coffee_analysis, SMALL, population=4, generations=50, seed=0,
                    window=1, tolerance=1.0)
    state = ga.run()
    assert state.stopped == "converged" and state.generation == 1
    seen = []

    def cancel(fraction, stage):
        seen.append(stage)
        raise RuntimeError("stop")

    ga = SalienceGA(coffee_analysis, SMALL, population=4, generations=5, seed=0)
    with pytest.raises(PaintingCancelled):
        ga.run(progress=cancel)
    assert seen[0].startswith("generation 0: best ")
    assert ga.state.generation == 0 and ga.state.fitness is not None   # kept


@pytest.mark.parametrize("kwargs, match", [
    ({"generations": 0}, "generations must be an integer >= 1, got 0"),
    ({"population": 3}, "population must be an integer >= 4, got 3"),
    ({"window": 0}, "window"),
    ({"tolerance": -1.0}, "tolerance"),
])
def test_bad_search_settings(coffee_analysis, kwargs, match):
    settings = {"population": 4, "generations": 1, **kwargs}
    with pytest.raises(SalienceError, match=match):
        SalienceGA(coffee_analysis, SMALL, **settings)


def test_bad_state_and_mismatched_analysis(coffee_analysis, astronaut_small):
    with pytest.raises(SalienceError, match="not a salience GA state"):
        GAState.from_bytes(b"nope")
    ga = SalienceGA(coffee_analysis, SMALL, population=4, generations=1, seed=0)
    other = analyse(astronaut_small, SMALL)
    with pytest.raises(SalienceError, match="canvas"):
        SalienceGA.from_state(other, ga.state.to_bytes())
    with pytest.raises(StyleError, match="gradient_sigma"):
        SalienceGA(coffee_analysis, SalienceParams(gradient_sigma=3.0), population=4)
    with pytest.raises(SalienceError, match="generations"):
        evolve(astronaut_small, generations=0)


def test_analysis_reuses_a_measured_salience(astronaut_small):
    sal = measure_salience(astronaut_small)
    a = analyse(astronaut_small, salience=sal)
    assert a.salience is sal
    with pytest.raises(SalienceError, match="shape"):
        analyse(astronaut_small[:50], salience=sal)


def test_a_measured_salience_and_a_model_object_give_the_same_painting(astronaut_small):
    from painter.painters.salience import paint_salient
    from painter.salience import load_model

    plain = paint_with("salience", astronaut_small, seed=2)
    model = paint_with("salience", astronaut_small, seed=2, salience_model=load_model())
    reused = paint_salient(astronaut_small, get_painter("salience").make_params(
        preset="sketchy"), seed=2, salience=measure_salience(astronaut_small))
    assert plain.to_png() == model.to_png() == reused.to_png()


@pytest.mark.parametrize("shape", [(1, 1), (2, 3), (7, 1)])
def test_tiny_and_flat_canvases(shape):
    img = np.full(shape + (3,), 0.4, np.float32)
    result = paint_with("salience", img, seed=0)
    assert result.canvas.shape == shape + (3,) and len(result.strokes) >= 1
    assert np.all(np.isfinite(result.canvas))
