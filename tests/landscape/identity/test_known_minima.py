"""The kernel look-up of catalogued minima against MinimaIndex, the path it replaces."""
import numpy as np
import pytest

from landscape.identity import known_minima
from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.optimisation.classify import Classifier
from landscape.identity.graph_keys import block_keys
from landscape.identity.minima_index import MinimaIndex

ROTATION = np.array([[0.6, -0.8], [0.8, 0.6]])

SHIPPED = shipped_catalogs()


def _moved(c, rng):
    """A relabelled, rotated, shifted copy of minimum c: (x (1, 2N), species)."""
    perm = rng.permutation(c.species.size)
    return (c.positions[perm] @ ROTATION + 3.0).ravel()[None, :], c.species[perm].astype(np.int64)


def _look_up(known, classifier, x, species, u):
    connected, keys, _, fps, _ = block_keys(x, species, classifier.potential.r_inflection)
    return known.look_up_block(connected, np.array([0.0]), classifier.gradient_tol, keys, fps, np.array([u]))[0], keys[0]


@pytest.mark.parametrize("path", [SHIPPED["lj12-6_jkr"], SHIPPED["lj30-50_jkr"]], ids=["12,6", "30,50"])
def test_every_catalogued_minimum_is_found_at_its_position(path):
    catalog = read_catalog(path)
    entry = catalog.entries[(3, 4)]
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    known = classifier.known()
    rng = np.random.default_rng(5)
    for position, c in enumerate(classifier.index.items):
        x, species = _moved(c, rng)
        code, key = _look_up(known, classifier, x, species, c.energy)
        if code == known_minima.MISS:     # a key that ties order differently: learnt, then found
            known.learn(key, position)
            code, _ = _look_up(known, classifier, x, species, c.energy)
        assert code == position == classifier.index.find(c.certificate, c.energy, c.positions, c.species)


def test_minimum_left_out_of_the_index_is_a_miss_and_energy_off_tolerance_too():
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    entry = catalog.entries[(3, 3)]
    minima = entry.all_minima()
    kept = MinimaIndex.of(minima[1:], catalog.settings)
    classifier = Classifier(kept, len(entry.clusters), catalog.potential, catalog.settings)
    known = classifier.known()
    x = minima[0].positions.ravel()[None, :]
    species = minima[0].species.astype(np.int64)
    code, _ = _look_up(known, classifier, x, species, minima[0].energy)
    assert code == known_minima.MISS
    c = minima[1]
    x, species = c.positions.ravel()[None, :], c.species.astype(np.int64)
    assert _look_up(known, classifier, x, species, c.energy)[0] == 0
    off = c.energy + 2 * catalog.settings.energy_tol
    assert _look_up(known, classifier, x, species, off)[0] == known_minima.MISS


def test_a_hash_match_with_another_key_is_a_miss():
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    entry = catalog.entries[(3, 3)]
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    known = classifier.known()
    c = classifier.index.items[0]
    x, species = c.positions.ravel()[None, :], c.species.astype(np.int64)
    code, key = _look_up(known, classifier, x, species, c.energy)
    assert code == 0
    slot = np.searchsorted(known.slot_hash, known_minima.key_hash(key))
    known.slot_keys[slot, 1] ^= 1          # the slot now holds another key under that hash
    assert _look_up(known, classifier, x, species, c.energy)[0] == known_minima.MISS


def test_fragmented_and_unconverged_are_answered_in_the_kernel():
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    classifier = Classifier.for_entry(catalog.entries[(2, 2)], catalog.potential, catalog.settings)
    known = classifier.known()
    c = classifier.index.items[0]
    species = c.species.astype(np.int64)
    apart = (c.positions * 5.0).ravel()[None, :]
    connected, keys, _, fps, _ = block_keys(apart, species, catalog.potential.r_inflection)
    assert known.look_up_block(connected, np.array([0.0]), 1e-10, keys, fps, np.array([0.0]))[0] == \
        known_minima.FRAGMENTED
    x = c.positions.ravel()[None, :]
    connected, keys, _, fps, _ = block_keys(x, species, catalog.potential.r_inflection)
    assert known.look_up_block(connected, np.array([1e-3]), 1e-10, keys, fps, np.array([c.energy]))[0] == \
        known_minima.NOT_CONVERGED
