"""Harmonic superposition, harmonic TST rates and the master equation, on computed landscapes."""
import copy
import math

import numpy as np
import pytest
from scipy.linalg import expm

from enumerate.grow import grow
from landscape.storage.hdf5 import write_catalog
from landscape.cli import main
from landscape.potentials.pair import Potential
from landscape.settings import ConnectSettings
from landscape.thermodynamics.harmonic import (anneal, occupation, point_group_order, rate_matrix, rates_of)
from landscape.transitions.connect import connect

MONO = Potential(12, 6, "uniform", ratio=1.0, cutoff=math.inf)


@pytest.fixture(scope="module")
def landscape_12_6(catalog_12_6):
    cat = copy.deepcopy(catalog_12_6)
    connect(cat, [cat.entries[(3, 1)], cat.entries[(3, 3)]], ConnectSettings(), workers=2)
    return cat


def test_point_groups_found_on_the_coordinates():
    cat = grow(MONO, nmax=7, compositions=[(0, 3), (0, 7)], workers=2)
    triangle = cat.entries[(0, 3)].clusters[0]
    hexagon = cat.entries[(0, 7)].clusters[0]          # the centred hexagon, lowest of 0S7L
    assert point_group_order(triangle.positions, triangle.species, triangle.adjacency) == 6
    assert point_group_order(hexagon.positions, hexagon.species, hexagon.adjacency) == 12


def test_occupation_sums_to_one_and_freezes_into_the_global_minimum(landscape_12_6):
    entry = landscape_12_6.entries[(3, 3)]
    p = occupation(entry, [0.002, 0.05, 0.3, 1.0])
    assert np.allclose(p.sum(axis=1), 1.0)
    assert p[0, 0] > 0.99 and np.argmax(p[0]) == 0


def test_detailed_balance_for_every_ts(landscape_12_6):
    entry = landscape_12_6.entries[(3, 3)]
    minima, rates = rates_of(entry, landscape_12_6.potential)
    assert rates
    for T in (0.05, 0.2):
        z = np.array([math.exp(m.log_z(T) - minima[0].log_z(T)) for m in minima])
        for forward, backward in zip(rates[::2], rates[1::2]):
            assert (forward.source, forward.target) == (backward.target, backward.source)
            a = z[forward.source] * forward.at(T)
            b = z[backward.source] * backward.at(T)
            assert abs(a - b) <= 1e-10 * max(a, b)


def test_two_state_relaxation_is_analytic(landscape_12_6):
    """3S1L has two clusters: p(t) relaxes to the harmonic equilibrium at rate k12 + k21."""
    entry = landscape_12_6.entries[(3, 1)]
    minima, rates = rates_of(entry, landscape_12_6.potential)
    assert len(minima) == 2
    T = 0.15
    K = rate_matrix(minima, rates, T)
    k12, k21 = K[1, 0], K[0, 1]
    p_eq = occupation(entry, [T])[0]
    assert np.allclose([k21 / (k12 + k21), k12 / (k12 + k21)], p_eq, rtol=1e-10)
    t = 0.7 / (k12 + k21)
    p = expm(K * t) @ np.array([1.0, 0.0])
    analytic = p_eq + (np.array([1.0, 0.0]) - p_eq) * math.exp(-(k12 + k21) * t)
    assert np.allclose(p, analytic, rtol=1e-9)


def test_master_equation_conserves_and_equilibrates(landscape_12_6):
    entry = landscape_12_6.entries[(3, 3)]
    minima, rates = rates_of(entry, landscape_12_6.potential)
    T = 0.25
    K = rate_matrix(minima, rates, T)
    assert np.allclose(K.sum(axis=0), 0.0, atol=1e-12 * np.abs(K).max())
    p = np.zeros(len(minima))
    p[-1] = 1.0
    slowest = np.sort(np.abs(np.linalg.eigvals(K)))[1]
    p = expm(K * 50 / slowest) @ p
    clusters = np.zeros(len(entry.clusters))
    for k, m in enumerate(minima):
        clusters[m.index - 1] += p[k]
    assert abs(p.sum() - 1) < 1e-9
    assert np.allclose(clusters, occupation(entry, [T])[0], atol=1e-8)
    final = anneal(entry, landscape_12_6.potential, 0.2, 0.1)
    assert abs(final.sum() - 1) < 1e-12 and np.all(final >= 0)


def test_commands_and_bad_input(landscape_12_6, catalog_12_6, tmp_path, capsys):
    path = str(tmp_path / "c.h5")
    write_catalog(landscape_12_6, path)
    bare = str(tmp_path / "bare.h5")
    write_catalog(catalog_12_6, bare)
    assert main(["thermo", path, "--composition", "3S3L", "--temperatures", "0.05:0.3:3"]) == 0
    assert "most_probable" in capsys.readouterr().out
    assert main(["kinetics", path, "--composition", "3S3L", "--rate", "0.1", "--t0", "0.2"]) == 0
    assert "p_after_cooling" in capsys.readouterr().out
    for argv, message in [(["kinetics", bare, "--composition", "3S3L"], "clusters connect"),
                          (["thermo", path, "--composition", "3S3L", "--temperatures", "0:0.3:3"], "> 0 and <= 100"),
                          (["thermo", path, "--composition", "3S3L", "--temperatures=-1:0.3:3"], "> 0 and <= 100"),
                          (["kinetics", path, "--composition", "3S3L", "--t0", "-0.1"], "t0"),
                          (["kinetics", path, "--composition", "3S3L", "--t0", "nan"], "t0"),
                          (["explain", path, "--composition", "3S3L", "--sample", "nope"], "no sample")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1
