"""Harmonic TST against the package's own Langevin dynamics: the mean time to leave a basin.

    python benchmarks/htst_check.py [--catalog lj12-6_jkr] [--composition 3S3L] [--cluster 1]
                                    [--temperatures 0.25,0.3] [--runs 200] [--seed 1]

Runs start in the minimum of --cluster with Maxwell velocities at T (BAOAB, friction gamma = 1,
dt = 0.005, the closed cell of the equilibrium sampler), burn in for 1 time unit, and are
quenched every --check-steps steps (default 100, 0.5 time units); the first quench that lands in another minimum ends the run
(the time is taken half a check earlier).  Runs that left during the burn-in are not counted.
The HTST escape time is 1 / sum_j k_{i->j} over the stored transition states of the minimum
(thermodynamics.harmonic.rates_of); the ratio measured / HTST is what dynamics adds to HTST
(recrossings, friction, anharmonicity).  Times in sigma_LL sqrt(m / eps_LL).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from landscape.model.composition import species_array
from landscape.optimisation.classify import KNOWN, Classifier
from landscape.sampling.dynamics import langevin, seed_numba
from landscape.sampling.quench import box_side
from landscape.storage.addresses import one_entry
from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.thermodynamics.harmonic import minima_of, rates_of

DT, GAMMA, BURN, PACKING = 0.005, 1.0, 200, 0.3


def escape_times(entry, potential, settings, cluster, T, runs, seed, check=100, max_checks=100000):
    """Measured exit times from the basin of `cluster` (variant 0) at temperature T, shape (runs,)."""
    classifier = Classifier.for_entry(entry, potential, settings)
    species = species_array(entry.n_s, entry.n_l)
    side = box_side(species, potential, PACKING)
    c = entry.clusters[cluster - 1]
    x0 = (c.positions - c.positions.mean(axis=0) + side / 2).ravel()
    tables = potential.tables()
    seed_numba(seed)
    rng = np.random.default_rng(seed)
    X = np.repeat(x0[None], runs, axis=0)
    V = np.sqrt(T) * rng.standard_normal(X.shape)
    for r in range(runs):
        langevin(X[r], V[r], c.species, *tables, potential.diameters, side, T, 0.0, BURN, DT, GAMMA)
    alive = _inside(classifier, X, c.species, cluster)
    times = np.full(runs, np.nan)
    t = 0.0
    for _ in range(max_checks):
        if not alive.any():
            break
        for r in np.flatnonzero(alive):
            langevin(X[r], V[r], c.species, *tables, potential.diameters, side, T, 0.0, check, DT, GAMMA)
        t += check * DT
        still = _inside(classifier, X, c.species, cluster)
        left = alive & ~still
        times[left] = t - 0.5 * check * DT
        alive &= still
    return times


def _inside(classifier, X, species, cluster):
    xs, us, gs = classifier.quench(X.copy(), species)
    return np.array([o.kind == KNOWN and o.index == cluster and o.variant == 0
                     for o in classifier.classify_block(xs, us, gs, species)])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default="lj12-6_jkr")
    ap.add_argument("--composition", default="3S3L")
    ap.add_argument("--cluster", type=int, default=1)
    ap.add_argument("--temperatures", default="0.25,0.3")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check-steps", type=int, default=100, help="MD steps between quenches (default 100)")
    args = ap.parse_args()
    catalog = read_catalog(resolve_catalog(args.catalog))
    entry = one_entry(catalog, args.composition, args.catalog)
    minima, rates = rates_of(entry, catalog.potential)
    at = next(k for k, m in enumerate(minima_of(entry)) if (m.index, m.variant) == (args.cluster, 0))
    print(f"# {args.catalog} {entry.name} cluster {args.cluster}: leaving its basin, {args.runs} runs per T, "
          f"BAOAB gamma {GAMMA}, dt {DT}, a quench every {args.check_steps} steps")
    print(f"{'T':>5} {'runs':>5} {'measured':>10} {'+/-':>8} {'HTST':>10} {'ratio':>6} {'wall s':>7}")
    for T in (float(t) for t in args.temperatures.split(",")):
        start = time.perf_counter()
        times = escape_times(entry, catalog.potential, catalog.settings, args.cluster, T, args.runs, args.seed,
                             args.check_steps)
        ok = times[np.isfinite(times)]
        htst = 1.0 / sum(r.at(T) for r in rates if r.source == at)
        mean, err = ok.mean(), ok.std() / np.sqrt(len(ok))
        print(f"{T:>5g} {len(ok):>5} {mean:>10.4g} {err:>8.2g} {htst:>10.4g} {mean / htst:>6.2f} "
              f"{time.perf_counter() - start:>7.1f}")


if __name__ == "__main__":
    main()
