"""The analytic Hessian against central differences of the analytic gradient."""
import numpy as np
import pytest

from landscape.potentials.energy import gradient
from landscape.potentials.hessian import hessian
from landscape.potentials.pair import Potential


def _configuration(rng, n=5):
    """A compact random cluster: bubbles about a contact apart, none overlapping badly."""
    x = [np.zeros(2)]
    while len(x) < n:
        p = x[rng.integers(len(x))] + 1.1 * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
        if min(np.hypot(*(p - q)) for q in x) > 0.9:
            x.append(p)
    return np.ravel(x), rng.integers(0, 2, n).astype(np.int64)


@pytest.mark.parametrize("potential", [Potential(12, 6), Potential(30, 50), Potential(12, 6, "cubic"),
                                       Potential(12, 6, cutoff=np.inf)])
def test_hessian_is_the_derivative_of_the_gradient(potential, rng):
    x, species = _configuration(rng)
    tables = potential.tables()
    H = hessian(x, species, *tables)
    h = 1e-6
    numeric = np.empty_like(H)
    for k in range(x.size):
        e = np.zeros_like(x)
        e[k] = h
        numeric[:, k] = (gradient(x + e, species, *tables) - gradient(x - e, species, *tables)) / (2 * h)
    scale = np.abs(H).max()
    assert np.allclose(H, H.T, atol=1e-12 * scale)
    assert np.abs(H - numeric).max() < 1e-5 * scale


def test_translations_are_zero_modes(rng):
    x, species = _configuration(rng, 6)
    H = hessian(x, species, *Potential(12, 6).tables())
    for axis in (0, 1):
        t = np.zeros(x.size)
        t[axis::2] = 1.0
        assert np.abs(H @ t).max() < 1e-10 * np.abs(H).max()
