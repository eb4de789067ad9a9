import os

# As `painterly` does (server/commands.py): numba's kernels are the engine's
# parallelism; OpenBLAS threads on top of them slow small linear algebra down.
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np
import pytest
from painter_synth import ODD_SHAPES, SHAPES, shape_id
from skimage import data, transform


@pytest.fixture(scope="session")
def astronaut_small():
    """astronaut at 96x96, float32 RGB in [0, 1]."""
    img = transform.resize(data.astronaut(), (96, 96), anti_aliasing=True)
    return img.astype(np.float32)


@pytest.fixture(scope="session")
def chelsea_small():
    img = transform.resize(data.chelsea(), (80, 120), anti_aliasing=True)
    return img.astype(np.float32)


@pytest.fixture(params=SHAPES, ids=shape_id)
def astronaut_any(request, photo_at):
    """astronaut resized to each canvas of ``painter_synth.SHAPES`` (96 x 96, then odd)."""
    return photo_at(request.param, "astronaut")


@pytest.fixture(params=SHAPES, ids=shape_id)
def chelsea_any(request, photo_at):
    """chelsea (a 451 x 300 photo) resized to each canvas of ``painter_synth.SHAPES``."""
    return photo_at(request.param, "chelsea")


@pytest.fixture(params=SHAPES, ids=shape_id)
def shape(request):
    """(H, W) canvas: a square with exact pyramid halvings, then odd, non-square ones."""
    return request.param


@pytest.fixture(params=ODD_SHAPES, ids=shape_id)
def odd_shape(request):
    """(H, W) odd, non-square canvas (wide, then tall)."""
    return request.param


@pytest.fixture(scope="session")
def photo_at():
    """Factory ``photo_at(shape, name="coffee")``: a skimage photo resized to ``shape``.

    float32 RGB in [0, 1]; every call returns a new array (tests may write to it).
    """
    cache = {}

    def make(shape, name="coffee"):
        key = (tuple(shape), name)
        if key not in cache:
            image = transform.resize(getattr(data, name)(), key[0], anti_aliasing=True)
            cache[key] = image.astype(np.float32)
        return cache[key].copy()

    return make
