"""Quench throughput: minimisations per second from random starts, N = 6 (3S3L) and N = 7 (3S4L).

    python benchmarks/quench.py [--runs 20000] [--potential 12,6]

'kernel' times landscape.minimize.quench_batch alone (L-BFGS + Newton to
max|grad| < 1e-10), 'sample' the whole quench protocol with classification
(clusters sample --protocol quench), after a 500-run warm-up sample that loads the
kernels (a one-off per process, about a second).  Two cores: two worker processes on
independent halves, wall time.  If pele is importable, its compiled L-BFGS
on the BLJCut potential (3D, starts with z = 0, so it stays in the plane) is
timed on the same starts (both compositions) and the ratios printed.
"""
from __future__ import annotations

import argparse
import multiprocessing
import time

import numpy as np

from landscape.catalog import read_catalog
from landscape.classify import LABELS
from landscape.composition import species_array
from landscape.batch_minimize import quench_batch
from landscape.potential import Potential, parse_exponents
from landscape.sampling import box_side, sample_quench


def starts_for(n_s, n_l, potential, runs, seed=0):
    species = species_array(n_s, n_l)
    side = box_side(species, potential, 0.3)
    return species, np.random.default_rng(seed).uniform(0, side, (runs, 2 * species.size))


REPEATS = 3   # every rate is the best of three runs: this shared machine's timings scatter by ~20 %


def kernel_rate(potential, species, starts, pull=0.0):
    quench_batch(starts[:4], species, *potential.tables(), 1e-10, 10000, 0.1, pull)   # compile / load
    best = 0.0
    for _ in range(REPEATS):
        t = time.perf_counter()
        _, _, g, _ = quench_batch(starts, species, *potential.tables(), 1e-10, 10000, 0.1, pull)
        best = max(best, len(starts) / (time.perf_counter() - t))
    return best, float(np.mean(g < 1e-10))


def _half(args):
    potential, species, starts = args
    quench_batch(starts, species, *potential.tables(), 1e-10, 10000, 0.1, 0.0)


def kernel_rate_two_cores(potential, species, starts):
    quench_batch(starts[:4], species, *potential.tables(), 1e-10, 10000, 0.1, 0.0)
    halves = [(potential, species, starts[0::2]), (potential, species, starts[1::2])]
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        pool.map(_half, [(potential, species, starts[:4])] * 2)
        best = 0.0
        for _ in range(REPEATS):
            t = time.perf_counter()
            pool.map(_half, halves)
            best = max(best, len(starts) / (time.perf_counter() - t))
        return best


def pele_rate(potential, species, starts):
    try:
        from pele.potentials import BLJCut
        from pele.optimize import LBFGS_CPP
    except Exception as exc:  # pele is optional
        return None, f"pele not available ({type(exc).__name__})"
    # pele's BLJCut: type A = first ntypeA atoms; eps/sigma per pair type; one cutoff in units of sigma_AA
    order = np.argsort(-species, kind="stable")      # L (type A) first
    sp = species[order]
    n_a = int(np.sum(sp == 1))
    s, e = potential.sigma, potential.eps
    pot = BLJCut(len(sp), n_a, rcut=potential.cutoff, epsAA=e[1, 1], sigAA=s[1, 1], epsBB=e[0, 0], sigBB=s[0, 0],
                 epsAB=e[0, 1], sigAB=s[0, 1])
    xs3 = []
    for x in starts:
        p = x.reshape(-1, 2)[order]
        xs3.append(np.column_stack([p, np.zeros(len(p))]).ravel())
    best = 0.0
    for _ in range(REPEATS):
        t = time.perf_counter()
        converged = 0
        for x in xs3:
            res = LBFGS_CPP(x, pot, tol=1e-6).run(10000)
            converged += bool(res.success)
        best = max(best, len(xs3) / (time.perf_counter() - t))
    return best, f"converged {converged / len(xs3):.3f} (pele's test: rms grad < 1e-6)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20000)
    ap.add_argument("--potential", default="12,6")
    args = ap.parse_args()
    potential = Potential(*parse_exponents(args.potential))
    rows = []
    for n_s, n_l in ((3, 3), (3, 4)):
        species, starts = starts_for(n_s, n_l, potential, args.runs)
        one, conv = kernel_rate(potential, species, starts)
        two = kernel_rate_two_cores(potential, species, starts)
        rows.append((f"{n_s}S{n_l}L", "kernel, 1 core", one, f"converged {conv:.4f} (max|grad| < 1e-10)"))
        rows.append((f"{n_s}S{n_l}L", "kernel, 2 cores", two, ""))
        catalog = read_catalog(f"catalogs/{potential.name()}.h5")
        entry = catalog.entries[(n_s, n_l)]
        # the kernels' first call in a process loads them from numba's cache (about a second,
        # once per process): a small sample of another seed first, so that the rate is the rate
        sample_quench(entry, potential, catalog.settings, 500, 2, "warm-up", workers=1)
        for workers in (1, 2):
            LABELS.clear()            # each run starts with no certificate met (a worker inherits the table)
            t = time.perf_counter()
            sample = sample_quench(entry, potential, catalog.settings, args.runs // 2, 1, "bench", workers=workers)
            rate = (args.runs // 2) / (time.perf_counter() - t)
            rows.append((f"{n_s}S{n_l}L", f"sample with classification, {workers} core(s)", rate,
                         f"{sample.classified} classified"))
        rate, note = pele_rate(potential, species, starts[: max(2000, args.runs // 10)])
        name = f"{n_s}S{n_l}L"
        rows.append((name, "pele LBFGS_CPP + BLJCut, 1 core", rate, note))
        if rate:
            rows.append((name, "ratio kernel/pele (1 core)", one / rate, ""))
            rows.append((name, "ratio classified sample/pele (1 core)", rows[-4][2] / rate, ""))
    print(f"# quench throughput, LJ({args.potential}) {potential.mixing}, {args.runs} random starts, box packing 0.3")
    print(f"{'composition':<12} {'what':<44} {'per second':>12}  note")
    for comp, what, rate, note in rows:
        value = f"{rate:12.0f}" if rate is not None and rate > 50 else (f"{rate:12.2f}" if rate else f"{'-':>12}")
        print(f"{comp:<12} {what:<44} {value}  {note}")


if __name__ == "__main__":
    main()
