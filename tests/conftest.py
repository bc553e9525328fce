import numpy as np
import pytest

from enumerate.grow import grow
from landscape.potentials.pair import Potential


@pytest.fixture(scope="session")
def catalog_12_6():
    """(12,6) JKR, every composition up to N = 6, grown by the engine."""
    return grow(Potential(12, 6, "jkr"), nmax=6, workers=1)


@pytest.fixture(scope="session")
def catalog_30_50():
    """(30,50) JKR, every composition up to N = 6, grown by the engine."""
    return grow(Potential(30, 50, "jkr"), nmax=6, workers=2)


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
