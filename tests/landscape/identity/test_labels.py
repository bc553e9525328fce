"""Canonical labels and geometry are invariant under rigid motions, mirror images and relabelling."""
import numpy as np
import pytest

from landscape.identity.contacts import contact_matrix
from landscape.identity.labels import canonical_form, certificate
from landscape.potentials.pair import Potential


def transformed(positions, species, rng, mirror):
    theta = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    p = positions @ R.T
    if mirror:
        p[:, 0] *= -1
    p += rng.normal(0, 3, 2)
    perm = rng.permutation(len(species))
    return p[perm], species[perm]


@pytest.mark.parametrize("mirror", [False, True])
def test_same_label_and_geometry_after_motion_and_relabelling(catalog_12_6, rng, mirror):
    pot = Potential(12, 6)
    for cluster in catalog_12_6.entries[(3, 3)].clusters:
        p, s = transformed(cluster.positions, cluster.species, rng, mirror)
        label, order, canonical = canonical_form(p, s, contact_matrix(p, s, pot))
        assert label == cluster.certificate
        assert np.array_equal(s[order], cluster.species)
        assert np.allclose(canonical, cluster.positions, atol=1e-8)


def test_stored_geometry_is_canonical(catalog_12_6):
    for cluster in catalog_12_6.entries[(3, 3)].clusters:
        assert np.allclose(cluster.positions.mean(axis=0), 0.0, atol=1e-12)
        assert list(cluster.species) == [0, 0, 0, 1, 1, 1]


def test_species_colouring_matters():
    """Same graph, different colouring: different clusters."""
    adjacency = np.zeros((4, 4), bool)
    for i, j in [(0, 1), (1, 2), (2, 3), (0, 2), (1, 3)]:
        adjacency[i, j] = adjacency[j, i] = True
    tip_small = certificate(adjacency, np.array([0, 1, 1, 1]))
    middle_small = certificate(adjacency, np.array([1, 0, 1, 1]))
    assert tip_small != middle_small
    assert certificate(adjacency, np.array([1, 1, 1, 0])) == tip_small
