import numpy as np
import pytest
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


def concentric_circles(size=128, period=6.0):
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    c = (size - 1) / 2
    r = np.hypot(xx - c, yy - c)
    img = 0.5 + 0.5 * np.sin(r / period)
    return np.repeat(img[..., None], 3, axis=2).astype(np.float32), (c, c)
