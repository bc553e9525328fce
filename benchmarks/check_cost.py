"""Where the completeness check's time goes: its trials one by one, and its workers' timelines.

    python benchmarks/check_cost.py [--n 8] [--workers 2]

On the shipped (12,6) JKR catalogue, the tasks of `clusters complete --n N` at the default
effort (basin-hopping chains and blocks of random quenches, as run_completeness plans them):
first every task in this process (seconds and microseconds per trial for each kind), then
all of them through the worker pool, with each worker's busy time against the map's wall
time (what the workers lose to waiting and to the tail) and what the parent adds around
the map (run_completeness on a fresh copy of the catalogue).  The pooled tasks' classifiers carry
the graph keys learned in the one-process pass, so their map is a little faster than
run_completeness's, whose tasks learn them afresh.  The parent's CPU time during
run_completeness (making each composition's look-up arrays, pickling the tasks, merging)
runs on the same cores as the workers.

'minimisation alone' (and its share of the whole) is the floor under the check: the random quenches' own starts through
the block minimiser, and for each chain as many quenches of Gaussian moves (the chain's step
size) of its start cluster as it has steps, and for each block of the neighbourhood survey its first
round of displaced copies (its trials are counted as that round's, so its whole 'us/trial' includes
the few later rounds of the closure), with nothing classified, looked up or accepted.
"""
from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np
from numba import njit

from enumerate.completeness import plan_checks, run_completeness, run_search
from landscape.sampling.basin import ChainTask
from landscape.storage.hdf5 import read_catalog
from landscape.optimisation.minimize import quench
from enumerate.neighbourhood import NeighbourhoodBlock, block_rng, displaced_copies
from landscape.parallel import Pool
from landscape.sampling.quench import block_starts
from landscape.settings import HoppingSettings, SurveySettings

SHIPPED = os.path.join(os.path.dirname(__file__), "..", "catalogs", "lj12-6_jkr.h5")
EPOCH = time.perf_counter()


def timed_search(task):
    """Worker: the task's (pid, start, end) on the clock of this module's import."""
    start = time.perf_counter() - EPOCH
    run_search(task)
    return os.getpid(), start, time.perf_counter() - EPOCH


@njit(cache=True)
def quench_each(starts, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull, newton_from):
    """minimize.quench on every row of starts (K, 2N), one at a time as a chain's steps are."""
    for k in range(starts.shape[0]):
        quench(starts[k], species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull, newton_from)


def minimise_only(task) -> int:
    """The task's minimisations without the rest of its trials (module docstring); its trials."""
    m = task.classifier.minimiser
    tables = task.classifier.potential.tables()
    if isinstance(task, ChainTask):
        hopping = task.hopping
        rng = np.random.default_rng(task.chain)
        x = np.ascontiguousarray(task.start_positions, dtype=np.float64).ravel()
        starts = x + rng.normal(0.0, hopping.step_size, (hopping.steps, x.shape[0]))
        quench_each(starts, np.asarray(task.species, dtype=np.int64), *tables, m.gradient_tol, m.max_iterations,
                    m.max_step, hopping.pull, m.newton_from)
        return hopping.steps
    if isinstance(task, NeighbourhoodBlock):
        # the first round's displacements, the very copies survey_block draws first (the
        # closure's later rounds are a few new minima's)
        copies = displaced_copies(task.starts, task.perturbations, task.step_size, block_rng(task))
        task.classifier.quench(copies, task.species, task.pull)
        return copies.shape[0]
    task.classifier.quench(block_starts(task), task.species, task.quench.pull)
    return task.runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    args = ap.parse_args()
    hopping, survey = HoppingSettings(seed=1), SurveySettings()
    catalog = read_catalog(SHIPPED)
    tasks = [t for plan in plan_checks(catalog, catalog.at(args.n), hopping, survey) for t in plan.tasks]
    chains = [t for t in tasks if isinstance(t, ChainTask)]
    surveys = [t for t in tasks if isinstance(t, NeighbourhoodBlock)]
    blocks = [t for t in tasks if not isinstance(t, (ChainTask, NeighbourhoodBlock))]
    for task in (chains[0], blocks[0]) + ((surveys[0],) if surveys else ()):   # load the kernels
        run_search(task)
        minimise_only(task)
    # each task whole, then its minimisations alone, task after task: a drift of this shared
    # machine's speed hits both columns alike
    print(f"# completeness check of N = {args.n}, (12,6) JKR, default effort: {len(tasks)} tasks")
    print(f"{'kind':24s} {'tasks':>6s} {'trials':>8s} {'1 process s':>12s} {'us/trial':>9s} "
          f"{'minimisation alone s':>21s} {'us/trial':>9s} {'share':>6s}")
    for kind, group in (("basin-hopping chains", chains), ("random-quench blocks", blocks),
                        ("neighbourhood blocks", surveys)):
        if not group:
            continue
        whole = alone = 0.0
        trials = 0
        for task in group:
            start = time.perf_counter()
            run_search(task)
            middle = time.perf_counter()
            trials += minimise_only(task)
            whole += middle - start
            alone += time.perf_counter() - middle
        print(f"{kind:24s} {len(group):6d} {trials:8d} {whole:12.2f} {whole / trials * 1e6:9.0f} "
              f"{alone:21.2f} {alone / trials * 1e6:9.0f} {alone / whole:6.2f}")
    start = time.perf_counter()
    with Pool(args.workers) as pool:
        spans = list(pool.map(timed_search, tasks))
    wall = time.perf_counter() - start
    print(f"\nmap of the {len(tasks)} tasks on {args.workers} workers: {wall:.2f} s wall")
    begun = start - EPOCH
    for pid in sorted({p for p, _, _ in spans}):
        mine = [(a - begun, b - begun) for p, a, b in spans if p == pid]
        busy = sum(b - a for a, b in mine)
        print(f"  worker {pid}: {len(mine)} tasks, busy {busy:.2f} s, first start {min(a for a, _ in mine):.3f} s, "
              f"last end {max(b for _, b in mine):.2f} s")
    catalog = read_catalog(SHIPPED)
    before = resource.getrusage(resource.RUSAGE_SELF)
    start = time.perf_counter()
    run_completeness(catalog, catalog.at(args.n), hopping, args.workers, survey=survey)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_SELF)
    parent = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    print(f"run_completeness (plan, map, merge) on {args.workers} workers: {wall:.2f} s; the parent's own CPU time "
          f"{parent:.2f} s (look-up arrays, sending tasks, merging), taken from the workers' cores")


if __name__ == "__main__":
    main()
