"""The candidate contact graphs: the enumeration against known counts, each pruning condition
against a direct computation, and the pruning against every catalogued cluster."""
import itertools
import math

import numpy as np
import pytest

from enumerate.contact_graphs import (DistanceBounds, candidate_sets, colourings, connected_graphs, crossing_closeness,
                                      crowded, generically_rigid, laman_count, neighbour_angles, smallest_turn)
from landscape.identity.contacts import distances
from landscape.potentials.pair import Potential


def test_connected_graphs_are_counted_as_in_the_literature():
    # OEIS A001349: connected graphs on n unlabelled vertices
    assert [len(connected_graphs(n)) for n in range(1, 8)] == [1, 1, 2, 6, 21, 112, 853]


def test_laman_graphs_are_counted_as_in_the_literature():
    # OEIS A227117: minimally rigid (Laman) graphs on n vertices, n = 2..7
    assert [laman_count(n) for n in range(2, 8)] == [1, 1, 1, 3, 13, 70]


def test_rigidity_of_small_graphs():
    triangle = np.ones((3, 3), dtype=bool) & ~np.eye(3, dtype=bool)
    square = np.zeros((4, 4), dtype=bool)
    for i in range(4):
        square[i, (i + 1) % 4] = square[(i + 1) % 4, i] = True
    braced = square.copy()
    braced[0, 2] = braced[2, 0] = True
    assert generically_rigid(triangle) and generically_rigid(braced)
    assert not generically_rigid(square)


def test_colourings_are_the_orbits_of_the_automorphisms():
    star = np.zeros((4, 4), dtype=bool)
    star[0, 1:] = star[1:, 0] = True
    # one S: the centre or a leaf; two S: centre + leaf or two leaves
    assert len(colourings(star, 1)) == 2 and len(colourings(star, 2)) == 2
    path = np.zeros((4, 4), dtype=bool)
    for i in range(3):
        path[i, i + 1] = path[i + 1, i] = True
    assert len(colourings(path, 2)) == 4     # SSLL, SLSL, SLLS, LSSL


def test_smallest_turn_is_the_smallest_over_every_cyclic_order(rng):
    for _ in range(30):
        theta = rng.uniform(0.3, 1.2, size=(2, 2))
        theta = (theta + theta.T) / 2
        n_s, n_l = rng.integers(0, 5, size=2)
        k = n_s + n_l
        if k < 2:
            continue
        best = min(sum(theta[order[i], order[(i + 1) % k]] for i in range(k))
                   for order in set(itertools.permutations([0] * n_s + [1] * n_l)))
        assert smallest_turn(theta, n_s, n_l) == pytest.approx(best)


def test_crowding_of_the_12_6_potential():
    theta = neighbour_angles(DistanceBounds.of(Potential(12, 6), 8))
    star = np.zeros((8, 8), dtype=bool)
    star[0, 1:] = star[1:, 0] = True
    # seven L about one S do not fit, about one L they do (7 x 46 degrees < 360)
    assert crowded(star, np.array([0, 1, 1, 1, 1, 1, 1, 1]), theta)
    assert not crowded(star, np.ones(8, dtype=np.int64), theta)


def test_the_crossing_search_finds_at_least_the_square():
    # monodisperse: two contacts crossing as the diagonals of a square of side c / sqrt(2)
    bounds = DistanceBounds.of(Potential(12, 6, ratio=1.0), 7)
    square = bounds.contact[1, 1] / math.sqrt(2) / bounds.closest[1, 1]
    assert crossing_closeness(bounds) >= square * (1 - 1e-6)
    assert square < 0.98   # so contacts cannot cross: planarity holds


@pytest.mark.parametrize("fixture", ["catalog_12_6", "catalog_30_50"])
def test_every_catalogued_cluster_is_a_candidate(fixture, request):
    catalog = request.getfixturevalue(fixture)
    for n in (4, 5, 6):
        entries = catalog.at(n)
        bounds = DistanceBounds.of(catalog.potential, n)
        sets = candidate_sets(catalog.potential, n, [(e.n_s, e.n_l) for e in entries])
        for e, s in zip(entries, sets):
            assert s.planarity_applied
            assert {c.certificate for c in e.clusters} <= s.labels, e.name
            for c in e.all_minima():     # the closest-approach bound holds for every minimum
                r = distances(c.positions)
                pair = (c.species[:, None], c.species[None, :])
                assert (r[~np.eye(n, dtype=bool)] >= bounds.closest[pair][~np.eye(n, dtype=bool)]).all()
            counts = s.counts
            assert counts["connected"] >= counts["uncrowded"] >= counts["planar"] == len(s.candidates)
            assert counts["planar"] >= counts["iso_or_more"] >= counts["rigid"]
