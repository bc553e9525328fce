"""The one same-minimum rule: certificate, energy within energy_tol, fingerprint within geometry_tol."""
import copy

import numpy as np

from landscape.identity.minima_index import MinimaIndex, fingerprint
from landscape.settings import GrowthSettings


def test_rotated_mirrored_relabelled_copy_is_the_same_minimum(catalog_12_6, rng):
    c = catalog_12_6.entries[(3, 3)].clusters[4]
    index = MinimaIndex.of([c], GrowthSettings())
    theta = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    moved = (c.positions * [1.0, -1.0]) @ R.T + rng.normal(size=2)
    perm = np.concatenate([rng.permutation(np.nonzero(c.species == s)[0]) for s in (0, 1)])
    assert index.find(c.certificate, c.energy, moved[perm], c.species[perm]) == 0
    assert np.allclose(fingerprint(moved[perm], c.species[perm]), fingerprint(c.positions, c.species))


def test_other_energy_or_geometry_is_a_variant_and_other_label_is_new(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    c = entry.clusters[0]
    settings = GrowthSettings()
    index = MinimaIndex.of(entry.all_minima(), settings)
    assert len(index) == len(entry.all_minima())
    shifted = copy.deepcopy(c)
    shifted.energy += 10 * settings.energy_tol
    assert index.find(c.certificate, shifted.energy, c.positions, c.species) == -1
    stretched = c.positions * (1 + 10 * settings.geometry_tol)
    assert index.find(c.certificate, c.energy, stretched, c.species) == -1
    assert index.find("not-a-label", c.energy, c.positions, c.species) == -1
    k, added = index.add(shifted)
    assert added and index.grouped()[1] is shifted   # grouped with the first of its label
    assert index.add(copy.deepcopy(shifted)) == (k, False)
