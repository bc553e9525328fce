import numpy as np

from landscape.protocols import all_orders, fit_order_weights, sample_protocol


def test_protocol1_reproducible_and_every_run_accounted(catalog_12_6):
    entry = catalog_12_6.entries[(3, 2)]
    args = (entry, catalog_12_6.potential, catalog_12_6.settings, "cooling", 300, 5, "c")
    one = sample_protocol(*args, boundary="closed", workers=1)
    two = sample_protocol(*args, boundary="closed", workers=2)
    assert np.array_equal(one.counts, two.counts) and one.n_fragmented == two.n_fragmented
    assert one.classified + one.n_fragmented + one.n_unstable + one.n_unknown == 300
    assert one.classified > 200       # a closed cell gathers most runs into one cluster
    assert abs(one.probability.sum() - 1) < 1e-12
    open_ = sample_protocol(*args, boundary="open", workers=1)
    assert open_.classified + open_.n_fragmented + open_.n_unstable + open_.n_unknown == 300


def test_protocol2_reproducible(catalog_12_6):
    entry = catalog_12_6.entries[(2, 2)]
    args = (entry, catalog_12_6.potential, catalog_12_6.settings, "insertion", 120, 9, "i")
    one = sample_protocol(*args, order="LLSS", workers=1)
    two = sample_protocol(*args, order="LLSS", workers=2)
    assert np.array_equal(one.counts, two.counts)
    assert one.classified + one.n_fragmented + one.n_unstable + one.n_unknown == 120
    rnd = sample_protocol(*args, order="random", workers=1)
    assert rnd.parameters["order"] == "random"


def test_twenty_orders_for_3s3l():
    orders = all_orders(3, 3)
    assert len(orders) == 20 and "LLLSSS" in orders and "SSSLLL" in orders


def test_fit_orders_recovers_known_mixture(catalog_12_6):
    """5S1L: 6 insertion orders, 9 clusters, so a mixture has a unique weight vector."""
    entry = catalog_12_6.entries[(5, 1)]
    orders = all_orders(5, 1)
    samples = [sample_protocol(entry, catalog_12_6.potential, catalog_12_6.settings, "insertion", 200, 1,
                               o, order=o, workers=2) for o in orders]
    truth = np.zeros(len(orders))
    truth[1], truth[4] = 0.3, 0.7
    target = sum(w * s.probability for w, s in zip(truth, samples))
    w, rms, fitted = fit_order_weights(samples, target)
    assert rms < 1e-6
    assert np.allclose(w, truth, atol=1e-3)
    assert abs(w.sum() - 1) < 1e-12 and np.all(w >= 0)
