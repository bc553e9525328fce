"""What the completeness check's budget buys: the minima it adds to a grown catalogue, against effort.

    python benchmarks/check_budget.py [--n 8] [--efforts 8,12,16,25,50] [--seeds 1,2,3]
                                      [--step-sizes 0.35] [--potential 12,6] [--mixing jkr] [--workers 2]

The build of `clusters build --complete` up to size N - 1 (growth, then the check of each
size), then the growth of size N, timed.  On copies of that grown catalogue, the check of
size N runs at each effort (trials of each search per catalogued minimum), basin-hopping
step size (the default unless --step-sizes lists others) and seed:
per run, the minima it adds (the growth's misses it finds; by basin hopping, by the random
quenches alone), the catalogued minima neither search reached, and its wall time.  The
reference set is every minimum that any of the runs added: a run's 'share' is how many of
those it found.  Nothing is written to catalogs/.

Why: at N = 8 the growth misses minima that only the check finds, and the check's cost is
proportional to its effort; this table is the trade between the two that a default
budget has to choose.
"""
from __future__ import annotations

import argparse
import copy
import os
import time

from enumerate.completeness import run_completeness
from enumerate.grow import grow
from landscape.minima_index import MinimaIndex
from landscape.potential import Potential, parse_exponents
from landscape.settings import GrowthSettings, HoppingSettings, SurveySettings


def grown_catalogue(potential: Potential, n: int, workers: int):
    """(the catalogue grown to size n, sizes below n checked with the defaults; growth wall time of size n)."""
    held = {}
    clock = [time.perf_counter()]

    def after_level(catalog, k):
        if k == n:
            held["seconds"] = time.perf_counter() - clock[0]
            held["catalog"] = copy.deepcopy(catalog)
        else:
            run_completeness(catalog, catalog.at(k), HoppingSettings(), workers)
        clock[0] = time.perf_counter()

    grow(potential, n, None, GrowthSettings(), workers, after_level=after_level)
    return held["catalog"], held["seconds"]


def check_once(grown, n: int, effort: float, step_size: float, seed: int, workers: int) -> dict:
    """One check of size n on a copy of `grown`: what it added and what it cost."""
    catalog = copy.deepcopy(grown)
    start = time.perf_counter()
    checks = run_completeness(catalog, catalog.at(n), HoppingSettings(step_size=step_size, seed=seed), workers,
                              survey=SurveySettings(effort=effort))
    seconds = time.perf_counter() - start
    return {"seconds": seconds,
            "added": [c for check in checks for c in check.new_minima],
            "by_bh": sum(check.record["added_by_basin_hopping"] for check in checks),
            "by_quench_only": sum(check.record["added_by_quench_only"] for check in checks),
            "neither": sum(check.record["catalogued_reached_by_neither"] for check in checks)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--efforts", default="8,12,16,25,50")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--step-sizes", default=f"{HoppingSettings.step_size:g}")
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="jkr")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    args = ap.parse_args()
    efforts = [float(e) for e in args.efforts.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    step_sizes = [float(s) for s in args.step_sizes.split(",")]
    potential = Potential(*parse_exponents(args.potential), args.mixing)
    grown, growth_s = grown_catalogue(potential, args.n, args.workers)
    minima = sum(len(e.all_minima()) for e in grown.at(args.n))
    runs = {(effort, step, seed): check_once(grown, args.n, effort, step, seed, args.workers)
            for step in step_sizes for effort in efforts for seed in seeds}
    # one minimum across runs by the catalogue's own same-minimum rule
    reference = MinimaIndex(grown.settings.energy_tol, grown.settings.geometry_tol)
    for r in runs.values():
        r["positions"] = {reference.add(c)[0] for c in r["added"]}
    print(f"# check of N = {args.n}, LJ({args.potential}) {args.mixing}, {args.workers} workers, on the grown catalogue "
          f"({minima} minima; growth of N = {args.n}: {growth_s:.2f} s)")
    print(f"# reference: the {len(reference.items)} minima added by any of the {len(runs)} runs below")
    head = ["effort", "step size", "seed", "added", "by bh", "by quench only", "share", "neither", "check s", "check/growth"]
    print(" ".join(f"{h:>14}" for h in head))
    for (effort, step, seed), r in runs.items():
        row = [f"{effort:g}", f"{step:g}", seed, len(r["added"]), r["by_bh"], r["by_quench_only"],
               f"{len(r['positions'])}/{len(reference.items)}", r["neither"], f"{r['seconds']:.2f}",
               f"{r['seconds'] / growth_s:.2f}"]
        print(" ".join(f"{v:>14}" for v in row))


if __name__ == "__main__":
    main()
