"""Every protocol behind one call: options a protocol does not use are refused, the rest reach it."""
import pytest

from landscape.errors import InputError
from landscape.sampling.run import OPTIONS, run_protocol
from landscape.sampling.quench import sample_quench
from landscape.settings import QuenchSettings


def test_an_option_the_protocol_does_not_use_is_refused(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    for protocol, option in [("quench", "t0"), ("quench", "boundary"), ("insertion", "boundary"),
                             ("basin-hopping", "packing"), ("cooling", "order")]:
        assert option not in OPTIONS[protocol]
        with pytest.raises(InputError, match=f"--{option} is not used by --protocol {protocol}"):
            run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, protocol, 10, 0, "x", {option: 1})


def test_the_options_given_reach_the_protocol(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    (name, got), = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "quench", 300, 3, None,
                                {"packing": 0.2, "t0": None}).items()
    want = sample_quench(e, catalog_12_6.potential, catalog_12_6.settings, 300, 3, name, QuenchSettings(packing=0.2))
    assert name == "quench-seed3-runs300" and (got.counts == want.counts).all()
    assert got.parameters["packing"] == 0.2


def test_insertion_needs_an_order_and_runs_a_range(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    with pytest.raises(InputError, match="--order"):
        run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "insertion", 10, 0, "x", {})
    with pytest.raises(InputError, match="--runs"):
        run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "quench", 0, 0, "x", {})
