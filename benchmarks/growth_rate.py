"""The growth's minimisations per second at each size N, growth alone (no completeness check).

    python benchmarks/growth_rate.py [--nmax 9] [--workers 2] [--potential 12,6] [--mixing jkr]
    PYTHONPATH=<another checkout> python benchmarks/growth_rate.py      # the same for older code

The growth of size N is timed as the difference between growing up to N and up to N - 1
(kernels loaded first by a growth to N = 6), so the figure is the same for code that has
no per-size hook; the clusters and minimisations printed beside it show that two versions
compared did the same work.  Issue 12 asks for 1.5 times the rate of the code it was filed
against (e1b27ce) at N = 8 and 9: run both on one machine, in turns.
"""
from __future__ import annotations

import argparse
import time

import landscape
from enumerate.grow import grow
from landscape.potentials.pair import Potential, parse_exponents
from landscape.settings import GrowthSettings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nmax", type=int, default=9)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="jkr")
    args = ap.parse_args()
    potential = Potential(*parse_exponents(args.potential), args.mixing)
    grow(potential, 6, None, GrowthSettings(), args.workers)        # load the kernels
    wall, catalogues = {}, {}
    for nmax in range(7, args.nmax + 1):
        start = time.perf_counter()
        catalogues[nmax] = grow(potential, nmax, None, GrowthSettings(), args.workers)
        wall[nmax] = time.perf_counter() - start
    print(f"# growth alone, LJ({args.potential}) {args.mixing}, {args.workers} workers; code: "
          f"{landscape.__file__.rsplit('/landscape/', 1)[0]}")
    print(f"{'N':>3} {'clusters':>9} {'minimisations':>14} {'growth s':>9} {'per second':>11}")
    for n in range(8, args.nmax + 1):
        seconds = wall[n] - wall[n - 1]
        level = [e for e in catalogues[n].entries.values() if e.n_s + e.n_l == n]
        minimisations = sum(e.stats["minimisations"] for e in level)
        clusters = sum(len(e.clusters) for e in level)
        print(f"{n:>3} {clusters:>9} {minimisations:>14} {seconds:>9.2f} {minimisations / seconds:>11.0f}")


if __name__ == "__main__":
    main()
