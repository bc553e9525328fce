"""Counts computed by the engine, asserted against the paper (Zhang et al.; ../shared/SPEC.md)."""
import pickle

import numpy as np
import pytest

from enumerate.grow import _composition_tasks, _merge_composition, grow, grow_from_parent, needed_compositions
from landscape.model.records import Cluster, minima_arrays, minima_from_arrays
from landscape.identity.minima_index import fingerprint, fingerprint_of_minimum
from landscape.potentials.pair import Potential


def counts(catalog, key):
    e = catalog.entries[key]
    return len(e.clusters), e.class_counts()


@pytest.mark.parametrize("fixture", ["catalog_12_6", "catalog_30_50"])
def test_n4_seven_isostatic_clusters(fixture, request):
    catalog = request.getfixturevalue(fixture)
    got = {key: counts(catalog, key) for key in [(3, 1), (2, 2), (1, 3)]}
    assert [got[k][0] for k in [(3, 1), (2, 2), (1, 3)]] == [2, 3, 2]
    assert all(c["isostatic"] == total for total, c in got.values())
    assert all(c.n_contacts == 5 for k in got for c in catalog.entries[k].clusters)


@pytest.mark.parametrize("fixture", ["catalog_12_6", "catalog_30_50"])
def test_n5_twelve_isostatic_clusters(fixture, request):
    catalog = request.getfixturevalue(fixture)
    totals = [counts(catalog, k) for k in [(3, 2), (2, 3)]]
    assert sum(t for t, _ in totals) == 12
    assert all(c["isostatic"] == t for t, c in totals)
    assert all(c.n_contacts == 7 for k in [(3, 2), (2, 3)] for c in catalog.entries[k].clusters)


def test_3s3l_12_6_has_24_with_two_hyperstatic(catalog_12_6):
    total, classes = counts(catalog_12_6, (3, 3))
    assert total == 24
    assert classes == {"isostatic": 22, "hyperstatic": 2, "hypostatic": 0}
    hyper = [c for c in catalog_12_6.entries[(3, 3)].clusters if c.contact_class == "hyperstatic"]
    assert all(c.n_contacts == 10 for c in hyper)


def test_3s3l_30_50_has_28_sharing_22_graphs_with_12_6(catalog_12_6, catalog_30_50):
    total, _ = counts(catalog_30_50, (3, 3))
    assert total == 28
    long_range = {c.certificate for c in catalog_12_6.entries[(3, 3)].clusters}
    short_range = {c.certificate for c in catalog_30_50.entries[(3, 3)].clusters}
    assert len(long_range & short_range) == 22
    # the two hyperstatic (12,6) clusters are the ones that open up
    hyper = {c.certificate for c in catalog_12_6.entries[(3, 3)].clusters if c.contact_class == "hyperstatic"}
    assert not hyper & short_range


def test_every_cluster_is_a_tight_minimum_with_connected_contacts(catalog_12_6):
    from landscape.identity.contacts import is_connected
    for entry in catalog_12_6.entries.values():
        for c in entry.clusters:
            assert c.gradient_max < 1e-10
            assert is_connected(c.adjacency)
            rel = np.sort(np.abs(c.eigenvalues)) / np.abs(c.eigenvalues).max()
            assert rel[2] < 1e-8 < rel[3]


def test_index_follows_energy_per_bubble(catalog_12_6):
    clusters = catalog_12_6.entries[(3, 3)].clusters
    assert [c.index for c in clusters] == list(range(1, 25))
    e = [c.energy_per_bubble for c in clusters]
    assert e == sorted(e)


def test_parents_are_recorded(catalog_12_6):
    for c in catalog_12_6.entries[(3, 3)].clusters:
        assert c.parents and all(p.split(":")[0] in ("2S3L", "3S2L") for p in c.parents)


def test_worker_count_does_not_change_result():
    pot = Potential(15, 8)
    one = grow(pot, nmax=5, workers=1)
    two = grow(pot, nmax=5, workers=2)
    for key, entry in one.entries.items():
        other = two.entries[key]
        assert [c.certificate for c in entry.clusters] == [c.certificate for c in other.clusters]
        assert np.array_equal([c.energy for c in entry.clusters], [c.energy for c in other.clusters])
        assert entry.stats == other.stats


def test_a_block_of_clusters_crosses_a_pipe_unchanged(catalog_12_6):
    # what a growth worker sends: fresh clusters (no parents, index, variant), as the classifier made them
    grown = catalog_12_6.entries[(3, 3)].all_minima()
    fresh = [Cluster(c.positions, c.species, c.energy, c.certificate, c.adjacency, c.n_contacts, c.contact_class,
                     c.eigenvalues, c.gradient_max, c.ambiguous) for c in grown]
    fresh[1].ambiguous = True            # every field must travel, the rare values too
    block = pickle.loads(pickle.dumps(minima_arrays(fresh, 6)))
    back = minima_from_arrays(block)
    assert len(back) == len(fresh) == len(grown) > 20
    for a, b in zip(fresh, back, strict=True):
        for name in ("positions", "species", "adjacency", "eigenvalues"):
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()
        assert (a.energy, a.certificate, a.n_contacts, a.contact_class, a.gradient_max, a.ambiguous) == \
               (b.energy, b.certificate, b.n_contacts, b.contact_class, b.gradient_max, b.ambiguous)
        assert (b.parents, b.found_by, b.index, b.variant) == ([], "growth", 0, 0)
    assert minima_from_arrays(minima_arrays([], 6)) == []


def test_the_growth_message_brings_each_clusters_fingerprint(catalog_12_6):
    # the fingerprint the worker computed comes along (not computed again) and is the geometry's
    tasks, refs = _composition_tasks(catalog_12_6, 3, 3, catalog_12_6.potential, catalog_12_6.settings)
    results = [pickle.loads(pickle.dumps(grow_from_parent(t))) for t in tasks]
    entry = _merge_composition(3, 3, refs, results, catalog_12_6.settings)
    assert len(entry.all_minima()) > 20
    for b in entry.all_minima():
        assert any(np.shares_memory(fingerprint_of_minimum(b), sent) for _, _, sent, _ in results)
        assert fingerprint_of_minimum(b).tobytes() == fingerprint(b.positions, b.species).tobytes()


def test_requested_compositions_bring_their_ancestors():
    plan = needed_compositions(6, [(3, 3)])
    assert plan[6] == [(3, 3)]
    assert plan[5] == [(3, 2), (2, 3)]
    assert plan[2] == [(2, 0), (1, 1), (0, 2)]


def test_monodisperse_and_other_ratio_work():
    catalog = grow(Potential(12, 6, "jkr", ratio=1.2), nmax=5, compositions=[(0, 5), (2, 3)], workers=1)
    assert len(catalog.entries[(0, 5)].clusters) == 1   # the only rigid 5-disk packing of triangles
    assert len(catalog.entries[(2, 3)].clusters) >= 1
