import numpy as np

from landscape.sampling.quench import sample_quench, sample_basin_hopping
from landscape.settings import HoppingSettings


def test_quench_probabilities_sum_to_one_and_are_reproducible(catalog_12_6):
    entry = catalog_12_6.entries[(3, 2)]
    args = (entry, catalog_12_6.potential, catalog_12_6.settings, 1200, 7, "a")
    one = sample_quench(*args, workers=1)
    two = sample_quench(*args, workers=2)
    assert abs(one.probability.sum() - 1) < 1e-12
    assert np.array_equal(one.counts, two.counts)
    assert one.classified + one.n_unstable + one.n_fragmented + one.n_unknown == 1200
    assert np.all(one.stderr > 0) and np.all(one.probability > 0.005)
    other = sample_quench(entry, catalog_12_6.potential, catalog_12_6.settings, 1200, 8, "b", workers=1)
    assert not np.array_equal(one.counts, other.counts)


def test_basin_hopping_sample(catalog_12_6):
    entry = catalog_12_6.entries[(2, 3)]
    s = sample_basin_hopping(entry, catalog_12_6.potential, catalog_12_6.settings,
                             HoppingSettings(steps=300, chains=2, seed=2), "bh")
    assert s.runs == 600 and s.classified == 600
    assert abs(s.probability.sum() - 1) < 1e-12
