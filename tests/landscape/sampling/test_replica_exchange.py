"""Replica exchange for the equilibrium sampler: the ladder, the swap statistics, seeds and workers."""
import numpy as np
import pytest

from landscape.errors import InputError
from landscape.sampling.protocols import ladder
from landscape.sampling.run import run_protocol
from landscape.settings import EquilibriumSettings


def test_the_ladder_is_geometric_from_the_temperature_to_t_max():
    t = ladder(EquilibriumSettings(temperature=0.1, replicas=5, t_max=0.8))
    assert t[0] == pytest.approx(0.1) and t[-1] == pytest.approx(0.8)
    assert np.allclose(t[1:] / t[:-1], (0.8 / 0.1) ** 0.25)
    with pytest.raises(InputError, match="t_max"):
        EquilibriumSettings(temperature=0.3, replicas=4, t_max=0.2)


def test_replicas_swap_make_round_trips_and_do_not_depend_on_the_workers(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    options = {"temperature": 0.1, "replicas": 4, "t_max": 0.5, "chains": 2}
    one, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 200, 3, "a", options,
                        workers=1).values()
    two, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 200, 3, "a", options,
                        workers=2).values()
    assert np.array_equal(one.counts, two.counts)
    p = one.parameters
    assert len(p["ladder"]) == 4 and len(p["swap_acceptance"]) == 3
    assert all(0 < a <= 1 for a in p["swap_acceptance"]) and p["round_trips"] > 0
    assert one.classified == 200


def test_without_replicas_the_sampler_records_no_exchange(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    plain, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 100, 1, "p",
                          {"temperature": 0.2}).values()
    assert "swap_acceptance" not in plain.parameters and plain.parameters["replicas"] == 1
