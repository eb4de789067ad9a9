"""painter.render.replay: a painting's strokes re-rendered larger and stroke by stroke."""

import pathlib

import numpy as np
import pytest

from painter.errors import PainterError
from painter.imageio import load_image, resize_area, resize_to_max
from painter.painters import CANVAS_COLOR
from painter.painters.registry import available_painters, paint_with
from painter.render.replay import (
    checkpoints_for,
    render_scaled,
    replay_frames,
    replay_options,
    scale_strokes,
)

GRACE_HOPPER = pathlib.Path(__file__).parent / "data" / "grace_hopper.jpg"


@pytest.fixture(scope="module")
def photo():
    return resize_to_max(load_image(GRACE_HOPPER), 83)        # 83 x 71, not square


def _painting(spec, photo):
    params = spec.make_params(preset=spec.default_preset)
    painting = paint_with(spec, photo, params, seed=3)
    background = painting.ground if painting.ground is not None else CANVAS_COLOR
    return painting, background, replay_options(params.to_dict())


@pytest.mark.parametrize("name", [n for n, s in available_painters().items() if s.replayable])
def test_every_replayable_painter_is_reproduced_and_scales(name, photo):
    painting, background, options = _painting(available_painters()[name], photo)
    if painting.strokes is None:                 # shapes or pixels: nothing to replay
        return
    again = render_scaled(painting.strokes, scale=1, background=background, **options)
    assert np.abs(again - painting.canvas).mean() < 0.005
    big = render_scaled(painting.strokes, scale=2, background=background, **options)
    h, w = painting.canvas.shape[:2]
    assert big.shape == (2 * h, 2 * w, 3)
    assert np.abs(resize_area(big, (w, h)) - again).mean() < 0.04


def test_frames_grow_to_the_painting(photo):
    painting, background, options = _painting(available_painters()["layered"], photo)
    counts = checkpoints_for(len(painting.strokes), 7)
    frames = list(replay_frames(painting.strokes, checkpoints=counts, background=background,
                                **options))
    assert len(frames) == len(counts) == 7
    assert np.abs(frames[-1] - render_scaled(painting.strokes, scale=1, background=background,
                                             **options)).max() < 1 / 255
    distance = [np.abs(f - frames[-1]).mean() for f in frames]
    assert distance[0] > 0.1 and distance[3] < distance[0] and distance[-1] == 0
    first = next(replay_frames(painting.strokes, checkpoints=[0], background=background,
                               lighting=False))
    assert np.allclose(first, CANVAS_COLOR)


def test_scale_strokes_keeps_relative_places(photo):
    painting, _, _ = _painting(available_painters()["litwinowicz"], photo)
    strokes = painting.strokes
    big = scale_strokes(strokes, 4)
    assert (big.width, big.height) == (4 * strokes.width, 4 * strokes.height)
    assert np.allclose((big.points + 0.5) / 4, strokes.points + 0.5, atol=1e-4)
    assert np.allclose(big.radius, 4 * strokes.radius)
    assert np.array_equal(big.color, strokes.color) and strokes.height == 83


def test_checkpoints_and_bad_values():
    assert checkpoints_for(10, 4).tolist() == [3, 5, 8, 10]
    assert checkpoints_for(3, 96).tolist() == [1, 2, 3]
    assert checkpoints_for(0, 5).tolist() == [0]
    for bad in (0, 2.5, True):
        with pytest.raises(PainterError, match="frames"):
            checkpoints_for(10, bad)
    painting_strokes = scale_strokes
    with pytest.raises(PainterError, match="scale"):
        painting_strokes(None, -1)
    assert replay_options({"bristle": 0.2, "stroke_size": 4, "lighting": True,
                           "light_azimuth": 90}) == {"bristle": 0.2, "light_azimuth": 90.0}
