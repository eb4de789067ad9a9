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
