"""The two-lane block minimiser gives, row for row, the bits of the one-configuration kernels."""
import numpy as np
import pytest

from landscape.optimisation.batch_minimize import lbfgs_batch, quench_batch
from landscape.optimisation.minimize import CONVERGED, MAX_ITERATIONS, lbfgs, quench
from landscape.potentials.pair import Potential


def _starts(n_s, n_l, runs, seed, side=3.5):
    species = np.array([0] * n_s + [1] * n_l, dtype=np.int64)
    return species, np.random.default_rng(seed).uniform(0.0, side, (runs, 2 * species.size))


def _same_rows(batch, one_by_one):
    for got, want in zip(batch, one_by_one, strict=True):
        assert np.array_equal(np.asarray(got), np.asarray(want))


@pytest.mark.parametrize("pull, gtol, max_iter", [(0.02, 1e-3, 10000), (0.0, 1e-6, 10000), (0.0, 1e-6, 60)])
def test_lbfgs_batch_gives_lbfgs_bits_row_for_row(pull, gtol, max_iter):
    # (12,6) with its cutoff at 2.5: among these starts are runs whose line search refuses every
    # step at r_cut and take lbfgs's escape step; max_iter = 60 cuts others off
    pot = Potential()
    species, starts = _starts(4, 4, 301, seed=0)
    batch = lbfgs_batch(starts, species, *pot.tables(), gtol, max_iter, 0.1, pull)
    rows = [lbfgs(s, species, *pot.tables(), gtol, max_iter, 0.1, pull) for s in starts]
    _same_rows(batch, [np.array([r[k] for r in rows]) for k in range(5)])
    expected = {CONVERGED} if max_iter == 10000 else {CONVERGED, MAX_ITERATIONS}
    assert expected <= set(batch[4].tolist())


def test_a_rows_result_does_not_depend_on_its_partner():
    pot = Potential(30, 50)
    species, starts = _starts(3, 4, 9, seed=1)
    whole = lbfgs_batch(starts, species, *pot.tables(), 1e-6, 10000, 0.1, 0.0)
    order = np.random.default_rng(2).permutation(len(starts))
    shuffled = lbfgs_batch(starts[order], species, *pot.tables(), 1e-6, 10000, 0.1, 0.0)
    alone = [lbfgs_batch(starts[k:k + 1], species, *pot.tables(), 1e-6, 10000, 0.1, 0.0) for k in range(3)]
    for a, b in zip(whole, shuffled, strict=True):
        assert np.array_equal(a[order], b)
    for k in range(3):
        for a, b in zip(whole, alone[k], strict=True):
            assert np.array_equal(a[k:k + 1], b)


# (15,8): an odd exponent, so the square-root path of energy.pair_powers (and a pair whose kernels
# the default sweep's test has compiled: each exponent pair compiles its own)
@pytest.mark.parametrize("mn, pull, newton_from", [((12, 6), 0.02, 1e-6), ((12, 6), 0.0, 1e-6), ((30, 50), 0.02, 1e-6),
                                                   ((15, 8), 0.02, 1e-6), ((12, 6), 0.02, 1e-2), ((30, 50), 0.0, 1e-2)])
def test_quench_batch_is_quench_row_for_row(mn, pull, newton_from):
    pot = Potential(*mn)
    species, starts = _starts(3, 3, 120, seed=3, side=4.0)
    batch = quench_batch(starts, species, *pot.tables(), 1e-10, 10000, 0.1, pull, newton_from)
    rows = [quench(s, species, *pot.tables(), 1e-10, 10000, 0.1, pull, newton_from) for s in starts]
    _same_rows(batch, [np.array([r[k] for r in rows]) for k in range(4)])


def test_an_empty_block():
    pot = Potential()
    species, starts = _starts(2, 2, 0, seed=4)
    xs, us, gs, status = quench_batch(starts, species, *pot.tables(), 1e-10, 10000, 0.1, 0.02, 1e-6)
    assert xs.shape == (0, 8) and us.shape == gs.shape == status.shape == (0,)
