"""The mechanical-stability test on configurations whose verdict is known by construction."""
import numpy as np

from landscape.optimisation.stability import STABLE, assess
from landscape.potentials.pair import Potential
from landscape.settings import MinimiserSettings


def test_every_catalogued_cluster_is_stable_with_three_zero_modes(catalog_12_6):
    potential = catalog_12_6.potential
    for key in [(2, 2), (3, 3), (1, 5)]:
        for c in catalog_12_6.entries[key].clusters:
            report = assess(c.positions.ravel(), c.species, potential, c.gradient_max)
            assert report.verdict == STABLE, (key, c.index, report.verdict)
            lam_max = np.abs(report.eigenvalues).max()
            assert np.count_nonzero(np.abs(report.eigenvalues) <= MinimiserSettings().zero_tol * lam_max) == 3
            assert report.n_contacts == c.n_contacts and report.contact_class == c.contact_class


def test_a_gradient_above_the_tolerance_is_not_converged(catalog_12_6):
    c = catalog_12_6.entries[(3, 3)].clusters[0]
    report = assess(c.positions.ravel(), c.species, catalog_12_6.potential, 1e-3)
    assert report.verdict in ("not_converged", "not_converged_soft")


def test_two_dimers_beyond_the_cutoff_are_disconnected():
    potential = Potential(12, 6)
    r = potential.r_min[1, 1]                      # each dimer at its pair minimum: zero force
    x = np.array([0.0, 0.0, r, 0.0, 0.0, 50.0, r, 50.0])
    species = np.ones(4, dtype=np.int64)
    assert assess(x, species, potential, 0.0).verdict == "disconnected"


def test_a_stretched_triangle_is_no_minimum():
    """An equilateral triangle of L bubbles stretched along one side is not stationary."""
    potential = Potential(12, 6)
    r = potential.r_min[1, 1]
    x = np.array([0.0, 0.0, 1.3 * r, 0.0, 0.65 * r, np.sqrt(3) / 2 * r])
    report = assess(x, np.ones(3, dtype=np.int64), potential, gradient_max=1.0)
    assert report.verdict != STABLE
