"""Cost against N: growth and completeness check, size by size, N = 2..9 (10 with --ten).

    python benchmarks/scaling.py [--nmax 9] [--ten] [--workers 2] [--potential 12,6] [--mixing jkr]
                                 [--effort E] [--perturbations K] [--mode-amplitudes A,A] [--chains 4]
                                 [--no-check] [--repeat K]

The build of `clusters build --complete`, timed per size: the growth of every
composition of size N from the checked size N - 1, then the completeness
check of size N (basin hopping, random quenches, the neighbourhood survey: the CLI's defaults).
Per size: compositions, distinct clusters and minima (with variants),
candidates and minimisations of the growth, the growth's and the check's wall
time and their ratio, what the check added and its share of the minima,
peak memory (this process and its workers).  Below the table: the growth
factor per added bubble and a projection of N + 1 and N + 2 from the last
two sizes (one machine with these workers; K workers assuming the measured
parallel efficiency carries over).  Nothing is written to catalogs/.

--repeat K: then K more times, alternately, the growth of the largest size again from the
checked size below it and the check of what it grew (on a copy), each with a pool of its own
(forked from this process): one ratio per repeat, and their median.  Why: a single ratio on
this shared machine scatters by 20-30 % (each of the two times does), and the issue's
"check at most twice the growth" is a statement about the typical run.
"""
from __future__ import annotations

import argparse
import copy
import os
import resource
import statistics
import time

from enumerate.completeness import run_completeness
from enumerate.grow import grow
from landscape.cli._common import amplitudes
from landscape.potentials.pair import Potential, parse_exponents
from landscape.settings import GrowthSettings, HoppingSettings, SurveySettings


def peak_mb() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nmax", type=int, default=9)
    ap.add_argument("--ten", action="store_true", help="go on to N = 10 (about 5 minutes and 450 MiB on two cores)")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="jkr")
    ap.add_argument("--effort", type=float, default=SurveySettings.effort)
    ap.add_argument("--perturbations", type=int, default=SurveySettings.perturbations,
                    help="the neighbourhood survey's displaced copies of each minimum (0: no survey)")
    ap.add_argument("--mode-amplitudes", type=amplitudes, default=SurveySettings.mode_amplitudes,
                    help="the survey's normal-mode displacements, sigma_LL for the (12,6) well (0: none)")
    ap.add_argument("--chains", type=int, default=HoppingSettings.chains)
    ap.add_argument("--no-check", action="store_true", help="growth only")
    ap.add_argument("--repeat", type=int, default=0,
                    help="time the largest size's growth and check K more times, alternately")
    args = ap.parse_args()
    nmax = 10 if args.ten else args.nmax
    potential = Potential(*parse_exponents(args.potential), args.mixing)
    hopping = HoppingSettings(chains=args.chains)
    survey = SurveySettings(effort=args.effort, perturbations=args.perturbations, mode_amplitudes=args.mode_amplitudes)
    rows = []
    clock = [time.perf_counter()]

    def after_level(catalog, n):
        grown = time.perf_counter() - clock[0]
        entries = catalog.at(n)
        t = time.perf_counter()
        checks = [] if args.no_check else run_completeness(catalog, entries, hopping, args.workers,
                                                                   survey=survey)
        checked = time.perf_counter() - t
        minima = sum(len(e.all_minima()) for e in entries)
        added = sum(len(c.new_minima) for c in checks)
        rows.append([n, len(entries), sum(len(e.clusters) for e in entries), minima,
                     sum(e.stats.get("candidates", 0) for e in entries),
                     sum(e.stats.get("minimisations", 0) for e in entries), grown, checked,
                     checked / grown if grown > 0 else float("nan"), added, added / max(minima, 1), peak_mb()])
        print(f"  N = {n} done: {rows[-1][2]} clusters, growth {grown:.1f} s, check {checked:.1f} s", flush=True)
        clock[0] = time.perf_counter()

    print(f"# scaling of the build, LJ({args.potential}) {args.mixing}, {args.workers} workers; check: "
          + ("none" if args.no_check else f"basin hopping ({args.chains} chains) and random quenches, {args.effort:g} trials "
                                         f"each per catalogued minimum, neighbourhood survey {args.perturbations} "
                                         "displacements of each and normal-mode displacements by "
                                         + (",".join(f"{a:g}" for a in args.mode_amplitudes) or "none")))
    catalog = grow(potential, nmax, None, GrowthSettings(), args.workers, after_level=after_level)
    head = ["N", "comps", "clusters", "minima", "candidates", "minimisations", "growth s", "check s",
            "check/growth", "added", "share", "peak MB"]
    print(" ".join(f"{h:>13}" for h in head))
    for r in rows:
        print(" ".join(f"{v:>13.3f}" if isinstance(v, float) else f"{v:>13}" for v in r))
    if len(rows) >= 3:
        a, b = rows[-2], rows[-1]
        g_count = b[2] / a[2]
        g_time = (b[6] + b[7]) / max(a[6] + a[7], 1e-9)
        print(f"\ngrowth factor per bubble (N = {a[0]} -> {b[0]}): clusters x{g_count:.2f}, "
              f"wall time (growth + check) x{g_time:.2f}")
        t = b[6] + b[7]
        for extra in (1, 2):
            projected = t * g_time**extra
            print(f"projected N = {b[0] + extra}: ~{b[2] * g_count**extra:.0f} clusters, ~{projected / 60:.1f} min on "
                  f"{args.workers} workers, ~{projected * args.workers / 64 / 60:.2f} min on 64 workers "
                  "(at this machine's per-worker rate and full efficiency)")
    if args.repeat > 0 and not args.no_check:
        repeat_largest(catalog, potential, nmax, args.repeat, args.workers, hopping, survey)


def repeat_largest(catalog, potential, n: int, repeats: int, workers: int, hopping, survey) -> None:
    """The growth of size n from the checked sizes below it and the check of what it grew,
    `repeats` times alternately: a line each, then the median ratio."""
    below = copy.copy(catalog)
    below.entries = {k: e for k, e in catalog.entries.items() if sum(k) < n}
    ratios = []
    print(f"\n# N = {n} again, {repeats} times: growth from the checked N = {n - 1}, then the check of it (a copy)")
    print(" ".join(f"{h:>13}" for h in ("repeat", "growth s", "check s", "check/growth")))
    for k in range(1, repeats + 1):
        t = time.perf_counter()
        grown = grow(potential, n, None, GrowthSettings(), workers, reuse=below)
        growth = time.perf_counter() - t
        checked = copy.deepcopy(grown)
        t = time.perf_counter()
        run_completeness(checked, checked.at(n), hopping, workers, survey=survey)
        check = time.perf_counter() - t
        ratios.append(check / growth)
        print(f"{k:>13} {growth:>13.3f} {check:>13.3f} {ratios[-1]:>13.3f}", flush=True)
    print(f"median check/growth at N = {n}: {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f}-{max(ratios):.3f})")


if __name__ == "__main__":
    main()
