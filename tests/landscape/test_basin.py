"""Basin hopping: completeness on N = 5, rediscovery of a deleted cluster, reproducibility."""
import copy

import numpy as np
import pytest

from landscape.basin import HoppingSettings, hop
from landscape.cli import run_completeness


@pytest.mark.parametrize("key", [(3, 2), (2, 3)])
def test_n5_nothing_new_and_every_cluster_visited(catalog_12_6, key):
    entry = catalog_12_6.entries[key]
    report = hop(entry, catalog_12_6.potential, catalog_12_6.settings,
                 HoppingSettings(steps=600, chains=2, seed=3), workers=1)
    assert report.new_clusters == []
    assert {k[0] for k in report.visited_known} == {c.index for c in entry.clusters}


def test_same_seed_same_chains_whatever_the_workers(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    settings = HoppingSettings(steps=150, chains=3, seed=11)
    one = hop(entry, catalog_12_6.potential, catalog_12_6.settings, settings, workers=1)
    two = hop(entry, catalog_12_6.potential, catalog_12_6.settings, settings, workers=2)
    assert np.array_equal(one.visits, two.visits)
    assert one.first_seen == two.first_seen
    other = hop(entry, catalog_12_6.potential, catalog_12_6.settings,
                HoppingSettings(steps=150, chains=3, seed=12), workers=1)
    assert not np.array_equal(one.visits, other.visits)


def test_deleted_cluster_is_found_again_and_flagged(catalog_12_6):
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(2, 2)]
    removed = entry.clusters.pop(1)          # cluster 2 of 2S2L
    for c in entry.clusters[1:]:
        c.index -= 1
    child = catalog.entries[(3, 2)]
    rows = run_completeness(catalog, [entry], HoppingSettings(steps=400, chains=2, seed=5), workers=1)
    assert rows[0][4] == 1                   # one new cluster
    found = [c for c in entry.clusters if c.found_by == "basin_hopping"]
    assert len(found) == 1 and found[0].certificate == removed.certificate
    assert found[0].index == 2 and abs(found[0].energy - removed.energy) < 1e-9
    assert [c.index for c in entry.clusters] == [1, 2, 3]
    assert entry.completeness["new_clusters"] == 1
    # children's parent references follow the renumbering: old '2S2L:2' (was cluster 3) -> '2S2L:3'
    refs = {p for c in child.all_minima() for p in c.parents if p.startswith("2S2L:")}
    assert refs <= {"2S2L:1", "2S2L:2", "2S2L:3"}
    assert all(c.found_by == "growth" for c in entry.clusters if c is not found[0])
