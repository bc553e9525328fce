import numpy as np
import pytest

from landscape.optimisation.minimize import CONVERGED, minimize
from landscape.potentials.pair import Potential
from landscape.optimisation.stability import assess


@pytest.mark.parametrize("mn", [(12, 6), (30, 50)])
def test_triangle_minimised_tightly_and_stable(mn, rng):
    pot = Potential(*mn)
    species = np.array([0, 1, 1])
    x0 = np.array([0.0, 0.0, 1.0, 0.1, 0.5, 0.8]) + rng.normal(0, 0.02, 6)
    x, u, gmax, _, status = minimize(x0, species, *pot.tables(), 1e-10, 10000, 0.1, 1e-6)
    assert status == CONVERGED and gmax < 1e-10
    report = assess(x, species, pot, gmax)
    assert report.verdict == "stable"
    assert report.n_contacts == 3 and report.contact_class == "isostatic"
    # three near-zero modes far below the rest (SPEC's gap)
    rel = np.sort(np.abs(report.eigenvalues)) / np.abs(report.eigenvalues).max()
    assert rel[2] < 1e-12 and rel[3] > 5e-4
    p = x.reshape(3, 2)
    for i, j in [(0, 1), (0, 2), (1, 2)]:
        r = np.hypot(*(p[i] - p[j]))
        # three bubbles, three pairs: every pair sits at the bottom of its own well
        assert r == pytest.approx(pot.r_min[species[i], species[j]], rel=1e-9)


def test_deep_overlap_is_pushed_apart(rng):
    pot = Potential(30, 50)
    species = np.array([0, 0, 1, 1])
    x0 = np.array([0.0, 0.0, 0.2, 0.0, 0.0, 0.3, 0.25, 0.25])
    x, u, gmax, _, status = minimize(x0, species, *pot.tables(), 1e-10, 20000, 0.1, 1e-6)
    assert status == CONVERGED and u < 0


def test_saddle_rejected():
    """A straight chain of three equal bubbles in force balance is a saddle: it buckles."""
    from scipy.optimize import brentq
    from landscape.potentials.energy import gradient
    pot = Potential(12, 6, "uniform")
    species = np.array([1, 1, 1])

    def force_on_end(b):
        x = np.array([-b, 0.0, 0.0, 0.0, b, 0.0])
        return gradient(x, species, *pot.tables())[0]

    b = brentq(force_on_end, 1.0, 1.2, xtol=1e-15)
    x = np.array([-b, 0.0, 0.0, 0.0, b, 0.0])
    gmax = np.abs(gradient(x, species, *pot.tables())).max()
    assert gmax < 1e-10
    assert assess(x, species, pot, gmax).verdict == "saddle"


def test_stall_on_cutoff_step_is_rejected_by_gradient_test():
    """SPEC pitfall: a point with a clearly non-zero gradient is no minimum even if the Hessian looks fine."""
    pot = Potential(12, 6)
    species = np.array([1, 1, 1])
    rm = pot.r_min[1, 1]
    x = np.array([0.0, 0.0, rm, 0.0, rm / 2, rm * np.sqrt(3) / 2])
    report = assess(x, species, pot, gradient_max=1e-3)
    assert report.verdict == "not_converged"


@pytest.mark.parametrize("mn", [(12, 6), (30, 50)])
def test_newton_from_1e_2_reaches_the_minimum_of_the_catalogues_minimiser(mn):
    # the completeness check's trials hand over to Newton at max|grad| < 1e-2 instead of 1e-6
    # (SurveySettings.newton_from): the same minimum, as tightly converged, for nearly every start
    # (measured on the shipped N = 8 catalogues: benchmarks/newton_from.py)
    from landscape.optimisation.batch_minimize import quench_batch
    pot = Potential(*mn)
    species = np.array([0, 0, 0, 1, 1, 1, 1], dtype=np.int64)
    starts = np.random.default_rng(7).uniform(0.0, 4.0, (400, 14))
    _, u6, g6, _ = quench_batch(starts, species, *pot.tables(), 1e-10, 10000, 0.1, 0.02, 1e-6)
    _, u2, g2, _ = quench_batch(starts, species, *pot.tables(), 1e-10, 10000, 0.1, 0.02, 1e-2)
    both = (g6 < 1e-10) & (g2 < 1e-10)
    same = np.abs(u6 - u2) < 1e-9
    assert both.sum() >= 0.98 * len(starts)
    # a start on the edge of two basins may end in the other one; no more than 1 % do
    assert np.count_nonzero(both & ~same) <= 0.01 * both.sum()
