"""Quench throughput: minimisations per second from random starts, N = 6 (3S3L) and N = 7 (3S4L).

    python benchmarks/quench.py [--runs 20000] [--potential 12,6]

'kernel' times landscape.optimisation.minimize.quench_batch alone (L-BFGS + Newton to
max|grad| < 1e-10, L-BFGS handing over at 1e-6 as the catalogue's minimiser does;
benchmarks/newton_from.py times the completeness check's handover), 'sample' the whole quench protocol with classification
(clusters sample --protocol quench), after a 500-run warm-up sample that loads the
kernels (a one-off per process, about a second).  Two cores: two worker processes on
independent halves, wall time.  If pele is importable, its compiled L-BFGS
on the BLJCut potential (3D, starts with z = 0, so it stays in the plane) is
timed on the same starts (both compositions) at its default tolerance (rms gradient < 1e-4)
and at 1e-6, and the ratios printed; the kernel, the samples and pele take turns in each of
the three rounds whose best is reported, so that a drift of this machine's speed hits them
alike.  'marginal': the classified sample's rate between samples of runs/4 and runs runs on
one core, its fixed cost per sample printed apart.
"""
from __future__ import annotations

import argparse
import multiprocessing
import time

import numpy as np

from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.optimisation.classify import LABELS
from landscape.model.composition import species_array
from landscape.optimisation.batch_minimize import quench_batch
from landscape.potentials.pair import Potential, parse_exponents
from landscape.sampling.quench import box_side, sample_quench
from landscape.settings import MinimiserSettings

NEWTON_FROM = MinimiserSettings.newton_from     # the catalogue's minimiser, every sample's


def starts_for(n_s, n_l, potential, runs, seed=0):
    species = species_array(n_s, n_l)
    side = box_side(species, potential, 0.3)
    return species, np.random.default_rng(seed).uniform(0, side, (runs, 2 * species.size))


REPEATS = 3   # every rate is the best of three runs: this shared machine's timings scatter by ~20 %
PELE_TOLS = (1e-4, 1e-6)   # pele's LBFGS_CPP default tolerance (rms gradient), and a tighter one


def kernel_quencher(potential, species, starts, pull=0.0, newton_from=NEWTON_FROM):
    """A function that quenches `starts` once with the kernel, L-BFGS handing over to Newton at
    max|grad| < newton_from: (per second, share converged)."""
    quench_batch(starts[:4], species, *potential.tables(), 1e-10, 10000, 0.1, pull, newton_from)   # compile / load

    def once():
        t = time.perf_counter()
        _, _, g, _ = quench_batch(starts, species, *potential.tables(), 1e-10, 10000, 0.1, pull, newton_from)
        return len(starts) / (time.perf_counter() - t), float(np.mean(g < 1e-10))
    return once


def _half(args):
    potential, species, starts = args
    quench_batch(starts, species, *potential.tables(), 1e-10, 10000, 0.1, 0.0, NEWTON_FROM)


def kernel_rate_two_cores(potential, species, starts):
    quench_batch(starts[:4], species, *potential.tables(), 1e-10, 10000, 0.1, 0.0, NEWTON_FROM)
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


def sample_quencher(entry, potential, settings, runs, workers):
    """A function that runs a `runs`-run classified quench sample once on `workers` cores:
    (per second, runs classified)."""
    def once():
        LABELS.clear()            # each run starts with no certificate met (a worker inherits the table)
        t = time.perf_counter()
        sample = sample_quench(entry, potential, settings, runs, 1, "bench", workers=workers)
        return runs / (time.perf_counter() - t), sample.classified
    return once


def marginal_sample_rate(entry, potential, settings, runs):
    """(marginal runs per second, fixed seconds) of a classified quench sample on one core: the
    slope between samples of runs // 4 and runs runs (best of REPEATS each), and the
    intercept (the sample's own set-up: classifier, tasks, merging)."""
    small, large = runs // 4, runs
    times = {}
    for n in (small, large):
        best = np.inf
        for _ in range(REPEATS):
            LABELS.clear()
            t = time.perf_counter()
            sample_quench(entry, potential, settings, n, 1, "bench", workers=1)
            best = min(best, time.perf_counter() - t)
        times[n] = best
    marginal = (large - small) / (times[large] - times[small])
    return marginal, times[small] - small / marginal


def pele_quencher(potential, species, starts, tol=1e-6):
    """A function that quenches `starts` once with pele (per second, share converged), or None and
    why not."""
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

    def once():
        t = time.perf_counter()
        converged = sum(bool(LBFGS_CPP(x, pot, tol=tol).run(10000).success) for x in xs3)
        return len(xs3) / (time.perf_counter() - t), converged / len(xs3)
    return once, f"pele's test: rms grad < {tol:g}"


def best_alternating(*quenchers):
    """The best rate of each quencher over REPEATS rounds, the quenchers taking turns in each
    round, so that a drift of the machine's speed hits them alike (and their ratio less);
    with the share converged of each one's last run."""
    best = [0.0] * len(quenchers)
    converged = [0.0] * len(quenchers)
    for _ in range(REPEATS):
        for k, once in enumerate(quenchers):
            rate, converged[k] = once()
            best[k] = max(best[k], rate)
    return best, converged


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20000)
    ap.add_argument("--potential", default="12,6")
    args = ap.parse_args()
    potential = Potential(*parse_exponents(args.potential))
    rows = []
    for n_s, n_l in ((3, 3), (3, 4)):
        species, starts = starts_for(n_s, n_l, potential, args.runs)
        catalog = read_catalog(resolve_catalog(potential.name()))
        entry = catalog.entries[(n_s, n_l)]
        kernel = kernel_quencher(potential, species, starts)
        # the kernels' first call in a process loads them from numba's cache (about a second,
        # once per process): a small sample of another seed first, so that the rate is the rate
        sample_quench(entry, potential, catalog.settings, 500, 2, "warm-up", workers=1)
        samples = [sample_quencher(entry, potential, catalog.settings, args.runs // 2, w) for w in (1, 2)]
        peles = [pele_quencher(potential, species, starts[: max(2000, args.runs // 10)], tol) for tol in PELE_TOLS]
        found = [q for q, _ in peles if q]
        (one, sampled_one, sampled_two, *pele_best), (conv, classified, _, *pele_conv) = best_alternating(
            kernel, *samples, *found)
        marginal, fixed = marginal_sample_rate(entry, potential, catalog.settings, args.runs)
        two = kernel_rate_two_cores(potential, species, starts)
        rows.append((f"{n_s}S{n_l}L", "kernel, 1 core", one, f"converged {conv:.4f} (max|grad| < 1e-10)"))
        rows.append((f"{n_s}S{n_l}L", "kernel, 2 cores", two, ""))
        for workers, rate in ((1, sampled_one), (2, sampled_two)):
            rows.append((f"{n_s}S{n_l}L", f"sample with classification, {workers} core(s)", rate,
                         f"{classified:.0f} classified"))
        name = f"{n_s}S{n_l}L"
        rows.append((name, "sample, marginal rate, 1 core", marginal, f"fixed cost {fixed:.3f} s per sample"))
        if not found:
            rows.append((name, "pele LBFGS_CPP + BLJCut, 1 core", None, peles[0][1]))
        for tol, (_, note), rate, share in zip(PELE_TOLS, peles, pele_best, pele_conv):
            rows.append((name, f"pele LBFGS_CPP + BLJCut, tol {tol:g}, 1 core", rate, f"converged {share:.3f} ({note})"))
            rows.append((name, f"ratio kernel/pele at {tol:g} (1 core)", one / rate, ""))
            rows.append((name, f"ratio classified sample/pele at {tol:g} (1 core)", sampled_one / rate, ""))
            rows.append((name, f"ratio marginal sample/pele at {tol:g} (1 core)", marginal / rate, ""))
    print(f"# quench throughput, LJ({args.potential}) {potential.mixing}, {args.runs} random starts, box packing 0.3")
    print(f"{'composition':<12} {'what':<44} {'per second':>12}  note")
    for comp, what, rate, note in rows:
        value = f"{rate:12.0f}" if rate is not None and rate > 50 else (f"{rate:12.2f}" if rate else f"{'-':>12}")
        print(f"{comp:<12} {what:<44} {value}  {note}")


if __name__ == "__main__":
    main()
