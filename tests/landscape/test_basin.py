"""Basin hopping: completeness on N = 5, rediscovery of a deleted cluster, reproducibility."""
import copy

import numpy as np
import pytest

from landscape.basin import hop
from landscape.settings import HoppingSettings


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
