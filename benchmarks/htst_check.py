"""Harmonic TST against the package's own Langevin dynamics: the time to leave the global minimum, and where to.

    python benchmarks/htst_check.py [--systems 3S3L,LJ7] [--temperatures 0.15,0.2,0.25] [--runs 200]
                                    [--seed 1] [--check-steps 100] [--figure docs/htst_check.png]

3S3L: the shipped (12,6) JKR catalogue.  LJ7: the monodisperse 2D Lennard-Jones 7-cluster without
cutoff, built and connected here (`clusters build --ratio 1 --cutoff none --compositions 7S0L`,
`clusters connect`).  Runs start in cluster 1 with Maxwell velocities at T (BAOAB, friction
gamma = 1, dt = 0.005, in the container of the equilibrium sampler), burn in for 1 time unit, and
are quenched every --check-steps steps (0.5 time units); the first quench that lands in another
minimum ends the run (the time is taken half a check earlier) and names the basin it reached.
Runs that left during the burn-in are not counted.

HTST: the escape time 1 / sum_j k_{1->j} over the stored transition states of cluster 1
(thermodynamics.harmonic.rates_of), and the branching fraction k_{1->j} / sum_j k_{1->j} of each
destination.  The ratio measured / HTST is what dynamics adds to HTST (recrossings at this
friction, anharmonic wells).  Times in sigma_LL sqrt(m / eps_LL).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from landscape.optimisation.classify import KNOWN, Classifier
from landscape.sampling.dynamics import langevin, seed_numba
from landscape.sampling.protocols import container_radius
from landscape.settings import EquilibriumSettings
from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.thermodynamics.harmonic import minima_of, rates_of

DT, GAMMA, BURN = 0.005, 1.0, 200


def escape_times(entry, potential, settings, T, runs, seed, check=100, max_checks=100000):
    """Exit times from the basin of cluster 1 (variant 0) at temperature T and the cluster index each run
    reached, shapes (runs,) and (runs,) (nan and 0 for the runs that left during the burn-in)."""
    classifier = Classifier.for_entry(entry, potential, settings)
    radius = container_radius(entry, EquilibriumSettings.container_margin)
    c = entry.clusters[0]
    x0 = (c.positions - c.positions.mean(axis=0)).ravel()
    tables = potential.tables()
    seed_numba(seed)
    rng = np.random.default_rng(seed)
    X = np.repeat(x0[None], runs, axis=0)
    V = np.sqrt(T) * rng.standard_normal(X.shape)
    for r in range(runs):
        langevin(X[r], V[r], c.species, *tables, potential.diameters, 0.0, radius, T, 0.0, BURN, DT, GAMMA)
    alive = _in_cluster_1(_basin(classifier, X, c.species))
    times, where = np.full(runs, np.nan), np.zeros(runs, dtype=int)
    t = 0.0
    for _ in range(max_checks):
        if not alive.any():
            break
        for r in np.flatnonzero(alive):
            langevin(X[r], V[r], c.species, *tables, potential.diameters, 0.0, radius, T, 0.0, check, DT, GAMMA)
        t += check * DT
        basin = _basin(classifier, X, c.species)
        left = alive & ~_in_cluster_1(basin)
        times[left] = t - 0.5 * check * DT
        where[left] = basin[left, 0]
        alive &= ~left
    return times, where


def _in_cluster_1(basin):
    return (basin[:, 0] == 1) & (basin[:, 1] == 0)


def _basin(classifier, X, species):
    """(cluster index, variant) of the quench of each row of X, shape (len(X), 2); (-1, -1) if unclassified."""
    xs, us, gs = classifier.quench(X.copy(), species)
    return np.array([(o.index, o.variant) if o.kind == KNOWN else (-1, -1)
                     for o in classifier.classify_block(xs, us, gs, species)]).reshape(-1, 2)


def lj7(folder):
    path = os.path.join(folder, "lj7.h5")
    for command in (["build", "--ratio", "1", "--cutoff", "none", "--compositions", "7S0L", "--out", path],
                    ["connect", path]):
        subprocess.run([sys.executable, "-m", "landscape.cli", *command, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
    return read_catalog(path), (7, 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--systems", default="3S3L,LJ7")
    ap.add_argument("--temperatures", default="0.15,0.2,0.25")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check-steps", type=int, default=100, help="MD steps between quenches (default 100)")
    ap.add_argument("--figure", default=None, help="write the ratio against T to this PNG")
    args = ap.parse_args()
    temps = [float(t) for t in args.temperatures.split(",")]
    curves = {}
    with tempfile.TemporaryDirectory() as tmp:
        for system in args.systems.split(","):
            if system == "LJ7":
                catalog, key = lj7(tmp)
            else:
                catalog = read_catalog(resolve_catalog("lj12-6_jkr"))
                key = next(k for k, e in catalog.entries.items() if e.name == system)
            entry = catalog.entries[key]
            minima, rates = rates_of(entry, catalog.potential)
            at = next(k for k, m in enumerate(minima_of(entry)) if (m.index, m.variant) == (1, 0))
            print(f"\n# {system} cluster 1: leaving its basin, {args.runs} runs per T, BAOAB gamma {GAMMA}, "
                  f"dt {DT}, a quench every {args.check_steps} steps")
            print(f"{'T':>5} {'runs':>5} {'measured':>10} {'+/-':>8} {'HTST':>10} {'ratio':>6} {'+/-':>5}   "
                  f"{'destinations: cluster measured/HTST':<44} {'wall s':>7}")
            for T in temps:
                start = time.perf_counter()
                times, where = escape_times(entry, catalog.potential, catalog.settings, T, args.runs, args.seed,
                                            args.check_steps)
                ok = np.isfinite(times)
                out = [r for r in rates if r.source == at]
                total = sum(r.at(T) for r in out)
                htst = 1.0 / total
                branching = {}
                for r in out:
                    j = minima[r.target].index
                    branching[j] = branching.get(j, 0.0) + r.at(T) / total
                mean, err = times[ok].mean(), times[ok].std() / np.sqrt(ok.sum())
                top = sorted(branching, key=lambda j: -branching[j])[:3]
                dest = "  ".join(f"{j}: {np.mean(where[ok] == j):.2f}/{branching[j]:.2f}" for j in top)
                print(f"{T:>5g} {ok.sum():>5} {mean:>10.4g} {err:>8.2g} {htst:>10.4g} {mean / htst:>6.2f} "
                      f"{err / htst:>5.2f}   {dest:<44} {time.perf_counter() - start:>7.1f}")
                curves.setdefault(system, []).append((T, mean / htst, err / htst))
    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(4.5, 3.2))
        for system, rows in curves.items():
            T, ratio, err = np.array(rows).T
            ax.errorbar(T, ratio, yerr=err, marker="o", capsize=3, label=f"{system}, cluster 1")
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel("k_B T (eps_LL)")
        ax.set_ylabel("Langevin exit time / HTST")
        ax.set_title(f"leaving the global minimum, {args.runs} runs per point", fontsize=9)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=130)
        print(f"\nwrote {args.figure}")


if __name__ == "__main__":
    main()
