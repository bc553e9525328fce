"""The block classifier (graph keys, memoised certificates) against the step-by-step reference."""
import numpy as np
import pytest

from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.optimisation.classify import KNOWN, LABELS, Classifier
from landscape.model.composition import species_array
from landscape.potentials.energy import energy_gradient
from landscape.identity.graph_keys import block_keys
from landscape.identity.known_minima import key_hash
from landscape.identity.labels import certificate
from landscape.sampling.quench import box_side

SHIPPED = shipped_catalogs()


def _outcome(o):
    return o.kind, o.index, o.variant, o.verdict


@pytest.mark.parametrize("path", [SHIPPED["lj12-6_jkr"], SHIPPED["lj30-50_jkr"]], ids=["12,6", "30,50"])
@pytest.mark.parametrize("key", [(3, 3), (3, 4)])
def test_block_classification_equals_reference(path, key):
    catalog = read_catalog(path)
    assert key in catalog.entries, f"{path} lacks {key}"
    classifier = Classifier.for_entry(catalog.entries[key], catalog.potential, catalog.settings)
    species = species_array(*key)
    LABELS.clear()
    rng = np.random.default_rng(7)
    starts = rng.uniform(0.0, box_side(species, catalog.potential, 0.3), (1500, 2 * species.size))
    xs, us, gs = classifier.quench(starts, species, 0.02)
    fast = classifier.classify_block(xs, us, gs, species)
    reference = [classifier.classify_full(x, u, g, species) for x, u, g in zip(xs, us, gs)]
    assert [_outcome(o) for o in fast] == [_outcome(o) for o in reference]
    assert sum(o.kind == KNOWN for o in fast) > 1000          # the comparison covers real look-ups
    assert 0 < len(LABELS) < sum(o.kind == KNOWN for o in fast)   # and the memo was used


def test_graph_key_certificate_is_the_certificate_of_the_graph():
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    rng = np.random.default_rng(3)
    for c in catalog.entries[(3, 4)].clusters:
        perm = rng.permutation(c.species.size)
        x = c.positions[perm].ravel()[None, :]
        species = c.species[perm].astype(np.int64)
        connected, keys, orders, _, _ = block_keys(x, species, catalog.potential.r_inflection)
        N = species.size
        assert connected[0]
        assert certificate(keys[0].reshape(N, N).astype(bool), species[orders[0]]) == c.certificate


def test_relabelled_minima_classify_to_their_cluster():
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    entry = catalog.entries[(3, 4)]
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    rng = np.random.default_rng(11)
    for c in entry.all_minima():
        perm = rng.permutation(c.species.size)
        x = (c.positions[perm] @ np.array([[0.6, -0.8], [0.8, 0.6]]) + 3.0).ravel()
        o = classifier.classify(x, c.energy, 0.0, c.species[perm])
        assert (o.kind, o.index, o.variant) == (KNOWN, c.index, c.variant)


def test_copies_of_a_classifier_in_one_process_share_its_look_up():
    """Every task of a composition brings its own pickled copy of the classifier; in a worker the
    copies share one look-up, so what one task learned serves the next (the results are the
    full path's either way: tests/landscape/sampling/test_basin.py, tests/enumerate/test_completeness.py)."""
    import pickle
    catalog = read_catalog(SHIPPED["lj12-6_jkr"])
    entry = catalog.entries[(3, 3)]
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    other = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    blob = pickle.dumps(classifier)
    first, second = pickle.loads(blob), pickle.loads(blob)
    assert first.known() is second.known()
    assert pickle.loads(pickle.dumps(other)).known() is not first.known()
    # a key one copy learns is the other's: forget the key of a catalogued minimum, let the first
    # copy meet the minimum again, and find the key back in the second copy's look-up
    species = np.asarray(entry.clusters[0].species, dtype=np.int64)
    x = entry.clusters[0].positions.ravel().copy()
    key = block_keys(x[None, :], species, catalog.potential.r_inflection)[1][0]
    shared = first.known()
    kept = shared.slot_hash != key_hash(key)
    shared.slot_hash, shared.slot_keys, shared.slot_cert = (shared.slot_hash[kept], shared.slot_keys[kept],
                                                             shared.slot_cert[kept])
    slots = len(second.known().slot_hash)
    u = energy_gradient(x, species, *catalog.potential.tables(), np.empty_like(x))
    assert first.classify(x, u, 0.0, species).kind == KNOWN
    assert len(second.known().slot_hash) == slots + 1
