"""Energy, gradient and Hessian: analytic against finite differences, and the potential's landmarks."""
import itertools

import numpy as np
import pytest

from landscape.potentials.energy import energy, energy_gradient, energy_gradient_pulled, gradient
from landscape.potentials.hessian import hessian
from landscape.potentials.pair import Potential

POTENTIALS = [(12, 6), (15, 8), (20, 10), (30, 50)]
MIXINGS = ["jkr", "uniform", "cubic"]


def spread_configuration(potential, rng, n=5):
    """Random cluster whose pair distances avoid overlaps and the cutoff step."""
    species = rng.integers(0, 2, n).astype(np.int64)
    while True:
        x = rng.uniform(0.0, 2.2, 2 * n)
        p = x.reshape(n, 2)
        r = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
        s = potential.sigma[species[:, None], species[None, :]]
        iu = np.triu_indices(n, 1)
        ratio = (r / s)[iu]
        if ratio.min() > 0.95 and np.all(np.abs(ratio - potential.cutoff) > 0.01):
            return x, species


def central_difference(f, x, h=1e-6):
    """d f / d x_k by central differences, stacked along the last axis."""
    columns = []
    for k in range(x.size):
        e = np.zeros_like(x)
        e[k] = h
        columns.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("mn,mixing", list(itertools.product(POTENTIALS, MIXINGS)))
def test_gradient_matches_finite_differences(mn, mixing, rng):
    pot = Potential(*mn, mixing)
    x, species = spread_configuration(pot, rng)
    g = gradient(x, species, *pot.tables())
    fd = central_difference(lambda y: energy(y, species, *pot.tables()), x)
    scale = max(1.0, np.abs(g).max())
    assert np.abs(g - fd).max() < 1e-6 * scale


# hessian has a loop per shipped exponent pair and a general one for even (14, 8) and odd (9, 5)
@pytest.mark.parametrize("mn,mixing", list(itertools.product(POTENTIALS + [(14, 8), (9, 5)], MIXINGS)))
def test_hessian_matches_finite_differences(mn, mixing, rng):
    pot = Potential(*mn, mixing)
    x, species = spread_configuration(pot, rng)
    H = hessian(x, species, *pot.tables())
    fd = central_difference(lambda y: gradient(y, species, *pot.tables()), x)
    scale = max(1.0, np.abs(H).max())
    assert np.allclose(H, H.T)
    assert np.abs(H - fd).max() < 1e-5 * scale


def test_energy_gradient_returns_energy(rng):
    pot = Potential(20, 10)
    x, species = spread_configuration(pot, rng)
    g = np.empty_like(x)
    assert energy_gradient(x, species, *pot.tables(), g) == pytest.approx(energy(x, species, *pot.tables()), rel=1e-14)


def test_bubbles_on_one_spot_give_a_non_finite_energy_not_an_exception():
    pot = Potential(12, 6)
    x = np.array([0.0, 0.0, 0.0, 0.0, 1.2, 0.0])
    g = np.empty(6)
    u = energy_gradient_pulled(x, np.array([0, 1, 1]), *pot.tables(), 0.0, g)
    assert not np.isfinite(u)


@pytest.mark.parametrize("mn", POTENTIALS)
def test_pair_minimum_is_minus_eps_at_r_m(mn):
    pot = Potential(*mn, "jkr")
    for a, b in [(0, 0), (0, 1), (1, 1)]:
        rm = pot.r_min[a, b]
        r = np.linspace(0.9 * rm, 1.1 * rm, 2001)
        v = pot.pair_energy(r, a, b)
        assert pot.pair_energy(rm, a, b) == pytest.approx(-pot.eps[a, b], rel=1e-12)
        assert r[np.argmin(v)] == pytest.approx(rm, abs=0.2 * rm / 2000 + 1e-12)


def test_12_6_is_standard_lennard_jones():
    pot = Potential(12, 6, "uniform")
    r = np.linspace(0.95, 2.4, 50)
    assert np.allclose(pot.pair_energy(r, 1, 1), 4 * (r**-12 - r**-6), rtol=1e-12)


def test_exponent_order_does_not_matter():
    r = np.linspace(0.9, 1.5, 20)
    assert np.allclose(Potential(30, 50).pair_energy(r, 1, 1), Potential(50, 30).pair_energy(r, 1, 1))


@pytest.mark.parametrize("mn,width", [((12, 6), 0.2445), ((15, 8), 0.1926), ((20, 10), 0.1501), ((30, 50), 0.0566)])
def test_well_width_matches_spec(mn, width):
    assert Potential(*mn).well_width() == pytest.approx(width, abs=5e-5)


@pytest.mark.parametrize("mn,factor", [((12, 6), 1.1087), ((30, 50), 1.0252)])
def test_inflection_point_matches_spec(mn, factor):
    pot = Potential(*mn)
    assert pot.r_inflection[1, 1] / pot.r_min[1, 1] == pytest.approx(factor, abs=5e-5)


def test_mixing_rules():
    d = Potential(ratio=1.4).diameters
    jkr = Potential(mixing="jkr").eps
    assert jkr[1, 1] == pytest.approx(1.0)
    assert jkr[0, 1] == pytest.approx((d[0] * d[1] / (d[0] + d[1])) / 0.5)
    cubic = Potential(mixing="cubic").eps
    assert cubic[0, 0] == pytest.approx(d[0] ** 3)
    assert np.all(Potential(mixing="uniform").eps == 1.0)


def test_truncation_step_at_cutoff():
    pot = Potential(12, 6, "uniform")
    rc = pot.r_cut[1, 1]
    assert pot.pair_energy(rc * (1 - 1e-9), 1, 1) == pytest.approx(4 * (2.5**-12 - 2.5**-6), rel=1e-6)
    assert pot.pair_energy(rc * (1 + 1e-9), 1, 1) == 0.0
