"""Replica exchange against harmonic superposition: is the equilibrium check ergodic, and where do they agree?

    python benchmarks/equilibrium.py [--systems 3S3L,LJ7] [--temperatures 0.05,0.1,0.15,0.2,0.3]
                                     [--runs 4000] [--replicas 8] [--t-max 0.5] [--seeds 0,1] [--workers 2]
                                     [--per-cluster]

3S3L: the shipped (12,6) JKR catalogue (ratio 1.4, cutoff 2.5).  LJ7: the monodisperse 2D
Lennard-Jones 7-cluster without cutoff, built here (htst_check.lj7: `clusters build --ratio 1
--cutoff none --compositions 7S0L`, then `clusters connect`).  For every temperature and seed, `sample --protocol equilibrium
--replicas K --t-max T1` (the library call behind it) with the default 4 chains; errors are
those of the batch means (10 batches per chain).  Columns:

  visited     clusters quenched at least once by both seeds / clusters catalogued, and in
              brackets the same over the clusters harmonic superposition expects >= 3 times
  trips       round trips of the replicas across the ladder (both seeds), min swap acceptance
  TV seeds    total variation between the two seeds, and chi2/dof of their difference
  TV harm     total variation between the pooled seeds and harmonic superposition, chi2/dof
              of (sampled - harmonic) over the clusters with harmonic p > 0.005
  p1          cluster 1: sampled +/- error, harmonic
  worst       the cluster with the largest |sampled - harmonic| / error, and that z
  C RE / harm the configurational heat capacity C/k_B from the replicas' energy fluctuations
              (+/- the spread of the chains) and harmonic (2N - 3)/2 + Var(U)/T^2
"""
from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np
from htst_check import lj7         # this folder is on sys.path when the script runs

from landscape.sampling.run import run_protocol
from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.thermodynamics.harmonic import heat_capacity, occupation


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--systems", default="3S3L,LJ7")
    ap.add_argument("--temperatures", default="0.05,0.1,0.15,0.2,0.3")
    ap.add_argument("--runs", type=int, default=4000)
    ap.add_argument("--replicas", type=int, default=8)
    ap.add_argument("--t-max", type=float, default=0.5)
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--per-cluster", action="store_true",
                    help="after each row, every cluster: sampled +/- error, harmonic, z (the anharmonic deviation)")
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    temps = [float(t) for t in args.temperatures.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        for system in args.systems.split(","):
            if system == "LJ7":
                catalog, key = lj7(tmp)
            else:
                catalog = read_catalog(resolve_catalog("lj12-6_jkr"))
                key = next(k for k, e in catalog.entries.items() if e.name == system)
            entry = catalog.entries[key]
            print(f"\n# {system}: {len(entry.clusters)} clusters; {args.runs} quenches per seed, "
                  f"{args.replicas} replicas up to T = {args.t_max}, seeds {args.seeds}, {args.workers} workers")
            print(f"{'T':>5} {'visited':>15} {'trips':>6} {'acc':>5} {'TV seeds':>9} {'chi2':>5} {'TV harm':>8} "
                  f"{'chi2':>5} {'p1':>15} {'harm':>6} {'worst':>5} {'z':>5} {'C RE':>12} {'C harm':>7} "
                  f"{'wall s':>7}")
            for T in temps:
                start = time.perf_counter()
                options = {"temperature": T, "replicas": args.replicas, "t_max": args.t_max}
                runs = [run_protocol(entry, catalog.potential, catalog.settings, "equilibrium", args.runs, s,
                                     f"re{s}", options, args.workers)[f"re{s}"] for s in seeds]
                row(T, entry, catalog, runs, time.perf_counter() - start, args.per_cluster)


def row(T, entry, catalog, runs, wall, per_cluster=False):
    p = np.array([r.probability for r in runs])
    e = np.array([r.stderr for r in runs])
    harm = occupation(entry, [T], catalog.settings.zero_tol)[0]
    pooled = np.array([r.counts for r in runs]).sum(axis=0) / sum(r.classified for r in runs)
    pooled_err = np.sqrt((e**2).sum(axis=0)) / len(runs)
    seen_all = (np.array([r.counts for r in runs]) > 0).all(axis=0)
    expected = harm * min(r.classified for r in runs) >= 3
    visited = f"{seen_all.sum()}/{len(entry.clusters)} ({(seen_all & expected).sum()}/{expected.sum()})"
    trips = sum(r.parameters["round_trips"] for r in runs)
    acc = min(min(r.parameters["swap_acceptance"]) for r in runs)
    both = np.sqrt(e[0]**2 + e[1]**2)
    seen = both > 0
    chi_seeds = float(np.mean(((p[0] - p[1])[seen] / both[seen]) ** 2)) if seen.any() else 0.0
    keep = (harm > 0.005) & (pooled_err > 0)
    z = (pooled - harm) / np.where(pooled_err > 0, pooled_err, np.inf)
    chi_harm = float(np.mean(z[keep] ** 2)) if keep.any() else 0.0
    worst = int(np.argmax(np.abs(np.where(keep, z, 0.0))))
    heat = np.array([r.parameters["heat_capacity"][0] for r in runs])
    heat_err = np.array([r.parameters["heat_capacity_stderr"][0] for r in runs])
    c_harm = heat_capacity(entry, [T], catalog.settings.zero_tol)[0]
    c_re = f"{heat.mean():.2f}+/-{np.sqrt((heat_err**2).sum()) / len(runs):.2f}"
    print(f"{T:>5g} {visited:>15} {trips:>6} {acc:>5.2f} "
          f"{0.5 * np.abs(p[0] - p[1]).sum():>9.3f} {chi_seeds:>5.2f} {0.5 * np.abs(pooled - harm).sum():>8.3f} "
          f"{chi_harm:>5.2f} {pooled[0]:>8.3f}+/-{pooled_err[0]:.3f} {harm[0]:>6.3f} {worst + 1:>5} "
          f"{z[worst]:>5.1f} {c_re:>12} {c_harm:>7.2f} {wall:>7.1f}")
    if per_cluster:
        for k in np.flatnonzero((harm > 0.005) | (pooled > 0)):
            print(f"      cluster {k + 1:>3}: {pooled[k]:.4f} +/- {pooled_err[k]:.4f}  harmonic {harm[k]:.4f}  "
                  f"z {z[k]:+.1f}")


if __name__ == "__main__":
    main()
