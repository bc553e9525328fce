"""Transition states found from scratch, judged on properties the code does not hard-code."""
import copy
import math

import numpy as np
import pytest

from enumerate.grow import grow
from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.cli import main
from landscape.model.records import MINIMUM
from landscape.potentials.energy import energy_gradient
from landscape.identity.minima_index import MinimaIndex
from landscape.transitions.network import barriers_to_global_minimum, connected_components, lowest_barrier_path
from landscape.potentials.pair import Potential
from landscape.settings import ConnectSettings
from landscape.transitions.connect import connect
from landscape.transitions.search import hessian_index

MONO = Potential(12, 6, "uniform", ratio=1.0, cutoff=math.inf)


@pytest.fixture(scope="module")
def mono():
    catalog = grow(MONO, nmax=4, compositions=[(0, 3), (0, 4)], workers=1)
    # one or two minima and degenerate modes: the mode starts alone rarely climb the right way,
    # random starts are needed (as on any landscape)
    connect(catalog, [catalog.entries[(0, 3)], catalog.entries[(0, 4)]], ConnectSettings(perturbations=20),
            workers=2)
    return catalog


@pytest.fixture(scope="module")
def networks(catalog_12_6, catalog_30_50):
    out = {}
    for name, cat in (("12,6", catalog_12_6), ("30,50", catalog_30_50)):
        cat = copy.deepcopy(cat)
        results = connect(cat, [cat.entries[(3, 3)], cat.entries[(2, 2)]], ConnectSettings(), workers=2)
        out[name] = (cat, results)
    return out


def test_triangle_rearranges_through_the_linear_chain(mono):
    entry = mono.entries[(0, 3)]
    assert len(entry.clusters) == 1                       # the equilateral triangle
    lowest = min(entry.transition_states, key=lambda t: t.energy)
    p = lowest.positions
    a, b = p[1] - p[0], p[2] - p[0]
    area = abs(a[0] * b[1] - a[1] * b[0]) / 2
    assert area < 1e-8                                     # collinear: the chain
    assert lowest.degenerate and all(e.kind == MINIMUM and e.index == 1 for e in lowest.ends)
    assert lowest.energy > entry.clusters[0].energy


@pytest.mark.parametrize("key", [(0, 3), (0, 4)])
def test_every_ts_has_index_one_and_ends_in_catalogued_minima(mono, key):
    entry = mono.entries[key]
    assert entry.transition_states
    for ts in entry.transition_states:
        neg, zero, pos, _ = hessian_index(ts.positions.ravel(), ts.species, MONO, mono.settings.zero_tol)
        assert (neg, zero, pos) == (1, 3, 2 * entry.n - 4)
        assert all(e.kind == MINIMUM and 1 <= e.index <= len(entry.clusters) for e in ts.ends)
        g = np.empty(2 * entry.n)
        energy_gradient(ts.positions.ravel(), ts.species, *MONO.tables(), g)
        assert np.max(np.abs(g)) < mono.settings.gradient_tol
        assert ts.step_agrees


@pytest.mark.parametrize("name", ["12,6", "30,50"])
def test_3s3l_network_is_connected_and_ts_stored_once(networks, name):
    catalog, results = networks[name]
    entry = catalog.entries[(3, 3)]
    assert len(connected_components(entry)) == 1
    assert results[0].stats.components == 1 and results[0].stats.unconnected_clusters == ""
    assert results[0].stats.converged > len(entry.transition_states)       # duplicates were met ...
    assert len(MinimaIndex.of(entry.transition_states, catalog.settings)) == len(entry.transition_states)  # ... once
    barriers = barriers_to_global_minimum(entry)
    assert set(barriers) == {c.index for c in entry.clusters} and barriers[1] == 0.0
    assert all(b > 0 for i, b in barriers.items() if i != 1)
    steps = lowest_barrier_path(entry, len(entry.clusters), 1)
    assert steps[0][0] == len(entry.clusters) and steps[-1][0] == 1


def test_30_50_transition_states_are_index_one_and_walks_find_them(networks):
    """The short-ranged (30,50) well puts most saddles on a plateau about one bond energy up,
    which eigenvector following from the minima rarely reaches: the floppy walks must supply
    transition states there, and each must pass the same index test."""
    catalog, results = networks["30,50"]
    entry = catalog.entries[(3, 3)]
    kinds = {ts.found_by for ts in entry.transition_states}
    assert "floppy-walk" in kinds
    assert results[0].stats.walks > 0 and results[0].stats.walks_to_new_contact > 0
    for ts in entry.transition_states:
        neg, zero, _, _ = hessian_index(ts.positions.ravel(), ts.species, catalog.potential, catalog.settings.zero_tol)
        assert (neg, zero) == (1, 3)


def test_plateaus_are_counted_where_the_well_is_short(networks):
    """A walk's highest point is flat (a fourth zero mode) only where the well is too short to
    reach across the broken contact: many for (30,50), none for (12,6)."""
    short = [r.stats.walks_on_plateaus for r in networks["30,50"][1]]
    long = [r.stats.walks_on_plateaus for r in networks["12,6"][1]]
    assert sum(short) > 0 and sum(long) == 0
    for r in networks["30,50"][1] + networks["12,6"][1]:
        assert 0 <= r.stats.walks_on_plateaus <= r.stats.walks_to_new_contact <= r.stats.walks


def test_without_walks_30_50_components_are_reported_as_they_are(catalog_30_50):
    """Without the walks the (30,50) 3S3L network stays in pieces; what is left apart must be
    reported exactly."""
    catalog = copy.deepcopy(catalog_30_50)
    results = connect(catalog, [catalog.entries[(3, 3)]], ConnectSettings(walks=False, pairs=0), workers=2)
    entry = catalog.entries[(3, 3)]
    parts = connected_components(entry)
    assert results[0].stats.components == len(parts) > 1
    listed = {int(i) for i in results[0].stats.unconnected_clusters.split()}
    assert listed == set().union(*parts[1:]) and 1 in parts[0]
    assert results[0].stats.walks == 0


def test_results_do_not_depend_on_the_worker_count(catalog_12_6):
    runs = []
    for workers in (1, 2):
        cat = copy.deepcopy(catalog_12_6)
        connect(cat, [cat.entries[(2, 2)]], ConnectSettings(perturbations=3, seed=4), workers=workers)
        runs.append([(round(t.energy, 10), [(e.kind, e.index, e.variant) for e in t.ends])
                     for t in cat.entries[(2, 2)].transition_states])
    assert runs[0] == runs[1]


def test_round_trip_and_cli(networks, tmp_path, capsys):
    catalog, _ = networks["12,6"]
    path = str(tmp_path / "c.h5")
    write_catalog(catalog, path)
    back = read_catalog(path).entries[(3, 3)]
    mine = catalog.entries[(3, 3)]
    assert [t.energy for t in back.transition_states] == [t.energy for t in mine.transition_states]
    assert [t.broken for t in back.transition_states] == [t.broken for t in mine.transition_states]
    assert back.connect["transition_states"] == len(mine.transition_states)
    assert main(["paths", path, "--composition", "3S3L", "--from", "5", "--to", "1"]) == 0
    assert "highest transition state on the path" in capsys.readouterr().out
    png = tmp_path / "dg.png"
    assert main(["plot", path, "--kind", "disconnectivity", "--composition", "3S3L", "--out", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert main(["query", path, "--transition-states", "--composition", "3S3L", "--format", "json"]) == 0
    capsys.readouterr()
    for argv, message in [(["paths", path, "--composition", "3S3L", "--from", "2", "--to", "2"], "same cluster"),
                          (["paths", path, "--composition", "3S3L", "--from", "1", "--to", "99"], "not 99"),
                          (["paths", path, "--composition", "4S4L", "--from", "1", "--to", "2"], "not in"),
                          (["paths", path, "--composition", "3S2L", "--from", "1", "--to", "2"], "clusters connect"),
                          (["connect", path, "--composition", "4S4L"], "not in")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1
