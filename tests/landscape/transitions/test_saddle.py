"""Eigenvector following and the rigid-body projection, on small clusters."""
import numpy as np

from landscape.potentials.energy import gradient
from landscape.potentials.hessian import hessian
from landscape.settings import ConnectSettings
from landscape.transitions.saddle import CONVERGED, follow_mode, projected_modes, rigid_modes


def test_rigid_modes_are_orthonormal_zero_modes_at_a_minimum(catalog_12_6):
    c = catalog_12_6.entries[(2, 3)].clusters[0]
    x = c.positions.ravel().copy()
    R = rigid_modes(x)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    H = hessian(x, c.species, *catalog_12_6.potential.tables())
    assert np.abs(H @ R.T).max() < 1e-7 * np.abs(H).max()


def test_projected_modes_leave_the_rigid_modes_out(catalog_12_6):
    c = catalog_12_6.entries[(2, 3)].clusters[0]
    x = c.positions.ravel().copy()
    values, vectors = projected_modes(x, c.species, *catalog_12_6.potential.tables())
    assert values.shape == (2 * 5 - 3,) and vectors.shape == (10, 7)
    assert np.all(values > 0)                                   # an MS minimum: every other mode stiff
    assert np.abs(rigid_modes(x) @ vectors).max() < 1e-8


def test_following_the_softest_mode_ends_on_a_first_order_saddle(catalog_12_6):
    s = ConnectSettings()
    tables = catalog_12_6.potential.tables()
    reached = 0
    for c in catalog_12_6.entries[(2, 2)].all_minima():
        x = c.positions.ravel().copy()
        _, vectors = projected_modes(x, c.species, *tables)
        for sign in (1.0, -1.0):
            d = sign * vectors[:, 0]
            y, u, gmax, _, status = follow_mode(x + s.push * d, d, c.species, *tables,
                                                1e-10, s.max_iterations, s.trust, s.trust_max)
            if status != CONVERGED:
                continue
            reached += 1
            assert np.abs(gradient(y, c.species, *tables)).max() < 1e-9
            w = np.linalg.eigvalsh(hessian(y, c.species, *tables))
            assert np.count_nonzero(w < -1e-8 * np.abs(w).max()) == 1   # exactly one downhill direction
            assert u > c.energy                                          # above the minimum it left
    assert reached > 0
