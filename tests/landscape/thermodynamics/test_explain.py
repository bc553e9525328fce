"""Agreement measures and the predictions explain compares a sample with."""
import numpy as np
import pytest

from landscape.errors import InputError
from landscape.model.records import Sample
from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.thermodynamics.explain import agreement, cooling_parameters, predictions


def _sample(counts, **parameters):
    counts = np.asarray(counts, dtype=np.int64)
    return Sample("s", "cooling", parameters, 0, int(counts.sum()), counts)


def test_a_prediction_equal_to_the_measurement_agrees_perfectly():
    s = _sample([50, 30, 15, 5])
    a = agreement(s, s.probability)
    assert a.total_variation == 0 and a.spearman_rho == pytest.approx(1) and a.chi2_p == pytest.approx(1)
    assert a.bins == 4


def test_an_opposite_prediction_disagrees():
    s = _sample([500, 300, 150, 50])
    a = agreement(s, s.probability[::-1].copy())
    assert a.total_variation == pytest.approx(0.6) and a.spearman_rho == pytest.approx(-1) and a.chi2_p < 1e-6


def test_cooling_parameters_come_from_the_sample_unless_given():
    assert cooling_parameters(_sample([1], t0=0.2, rate=0.1), None, None) == (0.2, 0.1)
    assert cooling_parameters(_sample([1], t0=0.2, rate=0.1), 0.3, None) == (0.3, 0.1)
    with pytest.raises(InputError, match="--t0"):
        cooling_parameters(_sample([1]), None, None)


def test_predictions_are_distributions_over_the_clusters():
    entry = read_catalog(shipped_catalogs()["lj12-6_jkr"]).entries[(3, 3)]
    potential = read_catalog(shipped_catalogs()["lj12-6_jkr"]).potential
    out = predictions(entry, potential, 0.2, 0.1, entry.samples.get("quench"))
    assert set(out) == {"equilibrium", "basin", "kinetic", "basin_anneal"}
    for name, p in out.items():
        assert p.shape == (len(entry.clusters),) and np.all(p >= 0) and p.sum() == pytest.approx(1), name


def test_predictions_need_transition_states(catalog_12_6):
    with pytest.raises(InputError, match="clusters connect"):
        predictions(catalog_12_6.entries[(2, 2)], catalog_12_6.potential, 0.2, 0.1, None)


def test_basin_anneal_starts_at_the_basins_and_moves_more_the_slower_the_cooling():
    """Cooled almost at once the clusters keep the basins' probabilities; cooled slowly they
    rearrange further.  Evaporation (a sink per minimum) loses more the slower the cooling."""
    from landscape.thermodynamics.explain import evaporated_share
    from landscape.thermodynamics.harmonic import anneal
    catalog = read_catalog(shipped_catalogs()["lj12-6_jkr"])
    entry = catalog.entries[(3, 3)]
    basin = entry.samples["quench"]
    moved = {}
    for rate in (1e6, 0.1, 0.01):
        p = anneal(entry, catalog.potential, 0.2, rate, start="basin", basin=basin.probability)
        assert p.sum() == pytest.approx(1) and np.all(p >= 0)
        moved[rate] = 0.5 * np.abs(p - basin.probability).sum()
    assert moved[1e6] < 1e-6 < moved[0.1] < moved[0.01]
    lost = [evaporated_share(entry, catalog.potential, 0.2, rate, basin) for rate in (1.0, 0.05)]
    assert 0 <= lost[0] < lost[1] <= 1
