"""The disconnectivity graph's tree: every minimum a leaf at its energy, joined where its barrier lets it."""
import numpy as np
import pytest

from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.transitions.disconnectivity import disconnectivity
from landscape.transitions.network import lowest_ts_graph, rearrangement_network


@pytest.fixture(scope="module")
def entry():
    return read_catalog(shipped_catalogs()["lj12-6_jkr"]).entries[(3, 3)]


def test_every_minimum_is_a_leaf_at_its_energy_or_left_out(entry):
    dg = disconnectivity(entry)
    energies = {c.index: c.energy for c in entry.clusters}
    assert set(dg.leaves) | set(dg.left_out) == set(energies) and not set(dg.leaves) & set(dg.left_out)
    for i, (x, e) in dg.leaves.items():
        assert e == energies[i]
    xs = [x for x, _ in dg.leaves.values()]
    assert len(set(xs)) == len(xs)                       # one column per leaf


def test_levels_descend_and_lines_run_downhill(entry):
    dg = disconnectivity(entry, levels=12)
    assert len(dg.levels) == 12 and np.all(np.diff(dg.levels) < 0)
    for (x0, e0), (x1, e1) in dg.segments:
        assert e0 >= e1


def _ancestors(dg, leaf):
    """The energies of the lines above a leaf, from its own up to the root."""
    key = lambda point: (round(point[0], 9), round(point[1], 9))
    parent = {key(bottom): top for top, bottom in dg.segments}
    node, energies = dg.leaves[leaf], []
    while key(node) in parent:
        node = parent[key(node)]
        energies.append((round(node[0], 9), node[1]))
    return energies


def test_two_minima_join_at_the_first_level_above_the_barrier_between_them(entry):
    """The branches of minima 1 and j meet at the first level above the highest TS on the
    best path between them (the minimax barrier, read off the minimum spanning tree)."""
    import networkx as nx
    dg = disconnectivity(entry, levels=30)
    tree = nx.minimum_spanning_tree(lowest_ts_graph(rearrangement_network(entry)), weight="energy")
    step = dg.levels[0] - dg.levels[1]
    for j in dg.leaves:
        if j == 1:
            continue
        path = nx.shortest_path(tree, 1, j)
        barrier = max(tree.edges[u, v]["energy"] for u, v in zip(path[:-1], path[1:]))
        mine = set(_ancestors(dg, 1))
        join = next(e for point, e in ((p, p[1]) for p in _ancestors(dg, j)) if point in mine)
        assert barrier < join <= barrier + step + 1e-9, (j, barrier, join)
