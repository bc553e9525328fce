import numpy as np
import pytest

from landscape.optimisation.minimize import CONVERGED, absolute_eigen_step, minimize, minimize_stepwise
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


@pytest.mark.parametrize("mn", [(12, 6), (30, 50)])
def test_minimize_stepwise_gives_minimize_bit_for_bit(mn):
    # the interpreter runs finish_minimize's rounds between the compiled stages; nothing else changes
    pot = Potential(*mn)
    species = np.array([0, 0, 0, 1, 1, 1, 1], dtype=np.int64)
    starts = np.random.default_rng(11).uniform(0.0, 2.5, (300, 14))
    for x0 in starts:
        a = minimize(x0, species, *pot.tables(), 1e-10, 10000, 0.1, 1e-6)
        b = minimize_stepwise(x0, species, *pot.tables(), 1e-10, 10000, 0.1, 1e-6)
        assert a[0].tobytes() == b[0].tobytes()
        assert (a[1], a[2], a[3], a[4]) == (b[1], b[2], b[3], b[4])


def test_absolute_eigen_step_is_minus_the_inverse_absolute_hessian_on_g(rng):
    A = rng.normal(size=(8, 8))
    H = A + A.T                                   # indefinite
    w, V = np.linalg.eigh(H)
    g = rng.normal(size=8)
    p = np.empty(8)
    absolute_eigen_step(H, g, p)
    assert np.allclose(p, -V @ ((V.T @ g) / np.abs(w)), rtol=1e-10, atol=1e-12)
    # a mode with |lambda| below 1e-10 lambda_max (a rigid-body mode) is left out
    H0 = V @ np.diag(np.r_[0.0, w[1:]]) @ V.T
    absolute_eigen_step(H0, g, p)
    kept = V[:, 1:]
    assert np.allclose(p, -kept @ ((kept.T @ g) / np.abs(w[1:])), rtol=1e-8, atol=1e-10)


def test_absolute_eigen_step_has_the_bits_of_numbas_eigh(rng):
    # it calls the LAPACK routine np.linalg.eigh calls (through numba's helper library), so the
    # step is the one an eigh-based step gives, to the last bit
    from numba import njit

    @njit
    def with_eigh(H, g, p):
        w, V = np.linalg.eigh(H)
        lam_max = max(abs(w[0]), abs(w[-1]))
        for j in range(g.shape[0]):
            p[j] = 0.0
        for k in range(g.shape[0]):
            if abs(w[k]) > 1e-10 * lam_max:
                c = 0.0
                for j in range(g.shape[0]):
                    c += V[j, k] * g[j]
                c /= abs(w[k])
                for j in range(g.shape[0]):
                    p[j] -= c * V[j, k]

    for D in (4, 6, 14, 22):
        for _ in range(25):
            A = rng.normal(size=(D, D))
            H, g = A + A.T, rng.normal(size=D)
            H[:3, :3] = 0.0                      # soft modes, as the rigid-body ones
            p, q = np.empty(D), np.empty(D)
            absolute_eigen_step(H, g, p)
            with_eigh(H, g, q)
            assert p.tobytes() == q.tobytes()


def test_absolute_eigen_step_of_a_non_finite_hessian_is_no_step():
    H = np.eye(4)
    H[0, 1] = H[1, 0] = np.inf
    p = np.full(4, 7.0)
    absolute_eigen_step(H, np.ones(4), p)
    assert np.all(p == 0.0)


def test_two_bubbles_on_one_spot_give_no_minimum_and_no_exception():
    pot = Potential(12, 6)
    species = np.array([0, 1, 1], dtype=np.int64)
    x0 = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    x, u, gmax, _, status = minimize_stepwise(x0, species, *pot.tables(), 1e-10, 1000, 0.1, 1e-6)
    assert status != CONVERGED and not gmax < 1e-10
