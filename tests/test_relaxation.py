"""Paint by relaxation (seed 000 §2.1, eqs 1-4; the survey's trial and error)."""

import numpy as np
import pytest
from painter_synth import shape_id

import painter
from painter.errors import PaintingCancelled, StyleError
from painter.painters.registry import get_painter, paint_with
from painter.painters.relaxation.energy import (
    EnergyWeights,
    appearance_map,
    default_weights,
    uncovered,
)
from painter.painters.relaxation.relax import Relaxation
from painter.render.raster import render_strokes
from painter.strokes.strokeset import StrokeSet

FEW = {"iterations": 150}


@pytest.fixture(scope="module")
def relaxed(photo_at):
    image = photo_at((70, 103))
    return image, paint_with("relaxation", image, FEW, seed=3)


def _full_energy(painting, image):
    """E of a painting's strokes from scratch, by eqs 1-4 (default weights)."""
    params = painting.params
    style = params.start_preset.style
    canvas, _, alpha = render_strokes(
        painting.strokes, canvas=np.ones_like(image), height=np.zeros(image.shape[:2],
                                                                        np.float32),
        bristle=style.bristle, texture_scale=style.texture_scale,
        brush_height=style.brush_height, stroke_height=style.stroke_height, return_alpha=True)
    s = painting.strokes
    seg = np.hypot(*np.diff(s.points.astype(np.float64), axis=0).T)
    owner = np.repeat(np.arange(len(s)), s.lengths)
    inner = owner[1:] == owner[:-1]
    length = np.bincount(owner[1:][inner], weights=seg[inner], minlength=len(s))
    area = (np.pi * s.radius.astype(np.float64) ** 2 + 2 * s.radius * length).sum()
    w = params.energy_weights
    return (w.appearance * appearance_map(canvas, image, painting.weights).sum()
            + w.area * area + w.strokes * len(s) + w.coverage * uncovered(alpha).sum())


def test_energy_never_rises_and_ends_lower(relaxed):
    image, result = relaxed
    energies = np.array([e for _, _, e in result.energy])
    proposals = [k for _, k, _ in result.energy]
    assert len(energies) > 5
    assert np.all(np.diff(energies) < 0)                 # every kept change lowered it
    assert np.all(np.diff(proposals) > 0) and proposals[-1] <= FEW["iterations"]
    assert energies[-1] < energies[0]
    assert result.timings["energy_start"] == energies[0]
    # The incremental bookkeeping agrees with a full render of the final strokes.
    assert result.timings["energy_end"] == pytest.approx(energies[-1], rel=1e-4)
    assert _full_energy(result, image) == pytest.approx(result.timings["energy_end"], rel=1e-4)
    assert result.timings["proposals"] == FEW["iterations"]


def test_it_starts_from_the_layered_strokes_and_lowers_their_energy(relaxed):
    image, result = relaxed
    start = painter.paint(image, result.params.start_preset.style, seed=0)
    assert 0 < len(result.strokes) < len(start.strokes)    # hidden overpaint went first
    # Still a painting of the photo.
    assert np.abs(result.unlit - image).mean() < 0.5 * np.abs(1 - image).mean()


@pytest.mark.parametrize("shape", [(61, 90), (97, 58)], ids=shape_id)
def test_odd_sizes_same_seed_same_bytes(shape, photo_at):
    image = photo_at(shape, "astronaut")
    a = paint_with("relaxation", image, {"iterations": 60}, seed=8)
    b = paint_with("relaxation", image, {"iterations": 60}, seed=8)
    c = paint_with("relaxation", image, {"iterations": 60}, seed=9)
    assert a.canvas.shape == image.shape and a.canvas.dtype == np.float32
    assert a.to_png() == b.to_png() and a.strokes_json() == b.strokes_json()
    assert a.energy == [(pytest.approx(t, abs=1e9), k, e) for t, k, e in b.energy]
    assert a.to_png() != c.to_png()
    assert a.strokes.width == shape[1] and a.strokes.height == shape[0]


def test_no_iterations_is_the_start_painting(photo_at):
    image = photo_at((40, 52))
    result = paint_with("relaxation", image, {"iterations": 0}, seed=1)
    assert len(result.energy) == 1 and result.timings["proposals"] == 0
    assert result.timings["energy_end"] == pytest.approx(result.energy[0][2], rel=1e-5)


def test_hidden_strokes_are_pruned_at_once_and_the_energy_falls_by_their_cost():
    h, w = 40, 50
    target = np.full((h, w, 3), 0.5, np.float32)
    # A small stroke fully under a big one drawn after it.
    pts = np.float32([[25, 20], [10, 20], [40, 20]])
    strokes = StrokeSet(pts, [0, 1, 3], [3.0, 12.0], [[0.2, 0.2, 0.2, 1], [0.5, 0.5, 0.5, 1]],
                        [0, 0], [1, 2], width=w, height=h)
    weights = EnergyWeights(1.0, 0.5, 100.0, 50.0)
    relax = Relaxation(strokes, target, np.ones((h, w), np.float32), weights,
                       render=dict(bristle=0.0, texture_scale=1.0, brush_height=0.0,
                                   stroke_height=0.0),
                       tensor=np.zeros((h, w, 2), np.float32), references={2.0: target},
                       lengths=(1, 4), move_size=0.5)
    assert relax.shown[0] == 0 and relax.shown[1] > 100
    before = relax.energy
    assert relax.prune() == 1 and relax.n_alive() == 1
    assert before - relax.energy == pytest.approx(100.0 + 0.5 * np.pi * 9, rel=1e-4)
    assert relax.energy == pytest.approx(relax.full_energy(), rel=1e-9)


def test_weights_attenuate_detail(photo_at):
    image = photo_at((64, 96))
    flat = np.zeros(image.shape[:2], np.float32)
    flat[:, 48:] = 1.0                  # the left half asks for no likeness at all
    result = paint_with("relaxation", image, {"iterations": 300}, seed=2, weights=flat)
    even = paint_with("relaxation", image, {"iterations": 300}, seed=2,
                      weights=np.ones_like(flat))

    def left_strokes(p):
        return int((p.strokes.points[p.strokes.offsets[:-1], 0] < 40).sum())
    # Paint is saved where detail is not wanted, and likeness is given up there.
    assert left_strokes(result) < 0.9 * left_strokes(even)
    err = lambda p: np.abs(p.unlit - image)[:, :40].mean()        # noqa: E731
    assert err(result) > err(even)
    assert np.array_equal(result.weights, flat)
    default = default_weights(image)
    assert default.shape == image.shape[:2] and 0.2 <= default.min() and default.max() <= 1
    for bad, match in [(np.ones((3, 3)), "shape"), (flat + 2, r"\[0, 1\]"),
                       (np.full(image.shape[:2], "x"), "numbers")]:
        with pytest.raises(ValueError, match=match):
            paint_with("relaxation", image, FEW, seed=2, weights=bad)


def test_progress_shows_the_energy_and_can_cancel(photo_at):
    image = photo_at((40, 52))
    stages = []
    paint_with("relaxation", image, {"iterations": 80}, seed=1,
               progress=lambda f, stage: stages.append((f, stage)))
    assert any("energy" in s for _, s in stages)
    assert stages[-1][0] == pytest.approx(1.0)
    fractions = [f for f, _ in stages]
    assert fractions == sorted(fractions)

    def stop(fraction, stage):
        if "relaxing" in stage:
            raise RuntimeError("stop")
    with pytest.raises(PaintingCancelled):
        paint_with("relaxation", image, {"iterations": 80}, seed=1, progress=stop)


@pytest.mark.parametrize("params, field", [({"iterations": -1}, "iterations"),
                                           ({"start": "cubism"}, "start"),
                                           ({"stroke_weight": -5}, "stroke_weight"),
                                           ({"time_limit": float("nan")}, "time_limit"),
                                           ({"wobble": 1}, "wobble")])
def test_bad_parameters_name_the_field(params, field, photo_at):
    with pytest.raises(StyleError, match=field) as err:
        paint_with("relaxation", photo_at((20, 20)), params, seed=0)
    assert err.value.field == field


def test_registered_and_searchable():
    from painter.search import ParameterSpace

    spec = get_painter("relaxation")
    assert "weights" in spec.options and spec.params().start_preset.name == "impressionist"
    space = ParameterSpace.for_painter("relaxation")
    assert "iterations" not in space.names and "time_limit" not in space.names
    decoded = space.decode(np.full(space.dim, 0.5))
    params = spec.make_params(decoded if isinstance(decoded, dict) else decoded.to_dict())
    assert params.iterations == spec.params().iterations
