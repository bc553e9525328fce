"""Parallel efficiency: the work of each parallel command on 1 and on K workers, and the speed-up.

    python benchmarks/parallel.py [--workers 2] [--runs 100000] [--repeat 3]

Each row calls, in this process, the function its command calls (on a fresh copy of the
shipped (12,6) JKR catalogue, read before the clock starts), once with 1 worker and once with
K, after a short warm-up run (numba's kernels loaded), `repeat` times alternately, the best of
each reported (this shared machine's timings scatter by 10-20 %); the time includes starting the worker
pool, not reading or writing the file nor the interpreter's start (those cost the same on any
number of workers: the last lines time them for the largest shipped file).  'side by side': the
1-worker run in K independent processes at once (no pool, no shared work), the slowest of them;
'ceiling' = K x (1 worker) / (side by side) is the speed-up K workers could reach if the pool cost
nothing: what the machine itself loses when K cores run at once (K / ceiling - 1 of each core);
'of ceiling' = speed-up / ceiling, what the pool keeps of it (1 = the pool costs nothing; the
ceiling scatters too, so a row can exceed 1).  Rows: the growth of N <= 8 (`build
--no-complete`), the completeness check of N = 8 (`complete --n 8`), the transition states of
N = 6 (`connect --n 6`), and 3S3L samples by quench, basin hopping, equilibrium Langevin and
protocol 1 (`sample`).  The issue's target: a speed-up of at least 1.8
on 2 workers for every run over a few seconds.
"""
from __future__ import annotations

import argparse
import multiprocessing
import os
import tempfile
import time

from enumerate.completeness import run_completeness
from enumerate.grow import grow
from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.sampling.protocols import sample_equilibrium, sample_protocol
from landscape.sampling.quench import hopping_for_runs, sample_basin_hopping, sample_quench
from landscape.settings import (ConnectSettings, CoolingSettings, EquilibriumSettings, GrowthSettings,
                                HoppingSettings, QuenchSettings, SurveySettings)
from landscape.transitions.connect import connect

SHIPPED = os.path.join(os.path.dirname(__file__), "..", "catalogs", "lj12-6_jkr.h5")


def jobs(runs: int) -> list:
    """(label, work(catalog, workers)) for each parallel command."""
    def sample(kind):
        def work(cat, w):
            e, p, g = cat.entries[(3, 3)], cat.potential, cat.settings
            if kind == "quench":
                return sample_quench(e, p, g, runs, 1, "b", QuenchSettings(), w)
            if kind == "basin-hopping":
                return sample_basin_hopping(e, p, g, hopping_for_runs(runs // 5, 1, HoppingSettings.pull), "b", w)
            if kind == "equilibrium":
                return sample_equilibrium(e, p, g, EquilibriumSettings(temperature=0.25), runs // 5, 1, "b", w)
            return sample_protocol(e, p, g, CoolingSettings(t0=0.2, rate=0.1), runs // 50, 1, "b", w)
        return work
    return [
        ("build N <= 8 (growth)", lambda cat, w: grow(cat.potential, 8, None, GrowthSettings(), w)),
        ("complete N = 8", lambda cat, w: run_completeness(cat, cat.at(8), HoppingSettings(seed=1), w,
                                                           survey=SurveySettings())),
        ("connect N = 6", lambda cat, w: connect(cat, cat.at(6), ConnectSettings(seed=1), w)),
        (f"sample quench 3S3L, {runs} runs", sample("quench")),
        (f"sample basin-hopping 3S3L, {runs // 5} runs", sample("basin-hopping")),
        (f"sample equilibrium 3S3L, {runs // 5} runs", sample("equilibrium")),
        (f"sample protocol 1 3S3L, {runs // 50} runs", sample("cooling")),
    ]


def _alone(args):
    """One whole 1-worker run of the row `label` in this (forked) process: its wall time."""
    label, runs = args
    work = dict(jobs(runs))[label]
    catalog = read_catalog(SHIPPED)
    start = time.perf_counter()
    work(catalog, 1)
    return time.perf_counter() - start


def side_by_side(label: str, runs: int, k: int) -> float:
    """The slowest of k independent 1-worker runs of a row started together."""
    with multiprocessing.get_context("fork").Pool(k) as pool:
        return max(pool.map(_alone, [(label, runs)] * k, chunksize=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--runs", type=int, default=100000)
    ap.add_argument("--repeat", type=int, default=3, help="runs of each row; the best is reported")
    args = ap.parse_args()
    rows = []
    warm = dict(jobs(max(50, args.runs // 100)))
    for label, work in jobs(args.runs):
        warm_label = next(k for k in warm if k.split(",")[0] == label.split(",")[0])
        warm[warm_label](read_catalog(SHIPPED), 1)
        walls = {1: [], args.workers: [], "side": []}
        for _ in range(args.repeat):
            # alternating, so that a drift of the machine's speed hits all columns alike
            for workers in (1, args.workers):
                catalog = read_catalog(SHIPPED)
                start = time.perf_counter()
                work(catalog, workers)
                walls[workers].append(time.perf_counter() - start)
            walls["side"].append(side_by_side(label, args.runs, args.workers))
        one, many, side = min(walls[1]), min(walls[args.workers]), min(walls["side"])
        rows.append((label, one, many, one / many, side, args.workers * one / side))
        print(f"  {label}: {one:.2f} s / {many:.2f} s / side by side {side:.2f} s (best of {args.repeat}; "
              f"{max(walls[1]):.2f} / {max(walls[args.workers]):.2f} / {max(walls['side']):.2f} s at worst)",
              flush=True)
    start = time.perf_counter()
    catalog = read_catalog(SHIPPED)
    read_s = time.perf_counter() - start
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        write_catalog(catalog, os.path.join(tmp, "copy.h5"))
        write_s = time.perf_counter() - start
    print(f"# parallel efficiency, (12,6) JKR, 1 and {args.workers} workers, {os.cpu_count()} cores")
    print(f"{'command':<40} {'1 worker s':>11} {f'{args.workers} workers s':>12} {'speed-up':>9} "
          f"{'side by side s':>15} {'ceiling':>8} {'of ceiling':>11}")
    for label, one, many, ratio, side, ceiling in rows:
        print(f"{label:<40} {one:11.2f} {many:12.2f} {ratio:9.2f} {side:15.2f} {ceiling:8.2f} {ratio / ceiling:11.2f}")
    print(f"reading {os.path.basename(SHIPPED)}: {read_s:.2f} s; writing it: {write_s:.2f} s "
          "(once per command, on any number of workers)")


if __name__ == "__main__":
    main()
