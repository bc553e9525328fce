import os

import numpy as np
import pytest

from landscape.storage.hdf5 import read_catalog
from landscape.potentials.pair import Potential
from landscape.sampling.protocols import all_orders, fit_order_weights, rerun_sample, sample_protocol
from landscape.settings import CoolingSettings, InsertionSettings

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def test_protocol1_reproducible_and_every_run_accounted(catalog_12_6):
    entry = catalog_12_6.entries[(3, 2)]
    common = (entry, catalog_12_6.potential, catalog_12_6.settings)
    closed = CoolingSettings(boundary="closed")
    one = sample_protocol(*common, closed, 300, 5, "c", workers=1)
    two = sample_protocol(*common, closed, 300, 5, "c", workers=2)
    assert np.array_equal(one.counts, two.counts) and one.n_fragmented == two.n_fragmented
    assert one.classified + one.n_fragmented + one.n_unstable + one.n_unknown + one.n_not_placed == 300
    assert one.classified > 200       # a closed cell gathers most runs into one cluster
    assert abs(one.probability.sum() - 1) < 1e-12
    open_ = sample_protocol(*common, CoolingSettings(boundary="open"), 300, 5, "c", workers=1)
    assert open_.classified + open_.n_fragmented + open_.n_unstable + open_.n_unknown + open_.n_not_placed == 300


def test_protocol2_reproducible(catalog_12_6):
    entry = catalog_12_6.entries[(2, 2)]
    common = (entry, catalog_12_6.potential, catalog_12_6.settings)
    one = sample_protocol(*common, InsertionSettings(order="LLSS"), 120, 9, "i", workers=1)
    two = sample_protocol(*common, InsertionSettings(order="LLSS"), 120, 9, "i", workers=2)
    assert np.array_equal(one.counts, two.counts)
    assert one.classified + one.n_fragmented + one.n_unstable + one.n_unknown + one.n_not_placed == 120
    rnd = sample_protocol(*common, InsertionSettings(order="random"), 120, 9, "i", workers=1)
    assert rnd.parameters["order"] == "random"


def test_twenty_orders_for_3s3l():
    orders = all_orders(3, 3)
    assert len(orders) == 20 and "LLLSSS" in orders and "SSSLLL" in orders


def test_fit_orders_recovers_known_mixture(catalog_12_6):
    """5S1L: 6 insertion orders, 9 clusters, so a mixture has a unique weight vector."""
    entry = catalog_12_6.entries[(5, 1)]
    orders = all_orders(5, 1)
    samples = [sample_protocol(entry, catalog_12_6.potential, catalog_12_6.settings, InsertionSettings(order=o),
                               200, 1, o, workers=2) for o in orders]
    truth = np.zeros(len(orders))
    truth[1], truth[4] = 0.3, 0.7
    target = sum(w * s.probability for w, s in zip(truth, samples))
    w, rms, fitted = fit_order_weights(samples, target)
    assert rms < 1e-6
    assert np.allclose(w, truth, atol=1e-3)
    assert abs(w.sum() - 1) < 1e-12 and np.all(w >= 0)


@pytest.mark.parametrize("name,sample", [("lj12-6_jkr", "quench"), ("lj12-6_jkr", "protocol2-R0.1-LLLSSS")])
def test_shipped_samples_reproduce_from_their_seeds(name, sample):
    catalog = read_catalog(os.path.join(ROOT, "catalogs", name + ".h5"))
    entry = catalog.entries[(3, 3)]
    stored = entry.samples[sample]
    again = rerun_sample(stored, entry, catalog.potential, catalog.settings, workers=2)
    assert np.array_equal(again.counts, stored.counts)
    assert (again.n_fragmented, again.n_unstable, again.n_unknown) == \
        (stored.n_fragmented, stored.n_unstable, stored.n_unknown)


def test_time_step_limit_follows_the_stiffest_pair():
    from landscape.errors import InputError
    from landscape.sampling.protocols import check_time_step, largest_stable_time_step
    soft, stiff = Potential(12, 6), Potential(30, 50)
    assert largest_stable_time_step(stiff) < largest_stable_time_step(soft)
    check_time_step(stiff, CoolingSettings().dt)          # the default is safe for every shipped potential
    with pytest.raises(InputError, match="use --dt <="):
        check_time_step(stiff, 0.03)


def test_equilibrium_chains_reproducible_and_accounted(catalog_12_6):
    from landscape.sampling.protocols import sample_equilibrium
    from landscape.settings import EquilibriumSettings
    entry = catalog_12_6.entries[(2, 2)]
    eq = EquilibriumSettings(temperature=0.2, chains=3, interval=50, burn_in=200)
    one = sample_equilibrium(entry, catalog_12_6.potential, catalog_12_6.settings, eq, 301, 4, "e", workers=1)
    two = sample_equilibrium(entry, catalog_12_6.potential, catalog_12_6.settings, eq, 301, 4, "e", workers=2)
    assert np.array_equal(one.counts, two.counts)
    assert one.classified + one.n_fragmented + one.n_unstable + one.n_unknown + one.n_not_placed == 301
    # the container lets a bubble wander out to its margin; a quench from beyond the cutoff is a fragment,
    # counted apart, and rare for a bound cluster at T = 0.2
    assert one.n_fragmented <= 0.05 * 301
    assert one.parameters["temperature"] == 0.2 and one.protocol == "equilibrium"
