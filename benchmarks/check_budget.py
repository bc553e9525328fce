"""What the completeness check's budget buys: the minima it adds to a grown catalogue, against effort.

    python benchmarks/check_budget.py [--n 8] [--efforts 8,12,16,25,50] [--seeds 1,2,3]
                                      [--step-sizes 0.35] [--chains 4] [--pulls 0.02,0] [--perturbations 0]
                                      [--perturbation-pulls 0,0.02] [--mode-amplitudes '0.6,1.2;0']
                                      [--quench-efforts E,...] [--newton-from 1e-6,1e-2]
                                      [--against CATALOG]
                                      [--potential 12,6] [--mixing jkr] [--workers 2]

The build of `clusters build --complete` up to size N - 1 (growth, then the check of each
size), then the growth of size N, timed.  On copies of that grown catalogue, the check of
size N runs at each effort (trials of each search per catalogued minimum), basin-hopping
step size, chains and pull (the defaults unless --step-sizes, --chains, --pulls list others; the
pull is the random quenches' too), neighbourhood
survey's displacements per minimum (--perturbations; 0: no survey) and the pull of their
descent (--perturbation-pulls), its normal-mode displacements (--mode-amplitudes: sets
separated by ';', 0 for none), random-quench effort (the same as
the effort unless --quench-efforts lists others: then the effort is basin hopping's alone), where the
trials' L-BFGS hands over to Newton (--newton-from; SurveySettings.newton_from) and seed (seed
by seed, every budget in turn, so that a drift of the machine's speed hits the budgets alike):
per run, the minima it adds (the growth's misses it finds; by basin hopping, by the random
quenches alone, by the neighbourhood survey alone), the catalogued minima neither search reached, and its wall time.  The
reference set is every minimum that any of the runs added: a run's 'share' is how many of
those it found.  --against: which of the reference minima a catalogue (a shipped file) holds,
and which of its own additions no run found.  Nothing is written to catalogs/.

Why: at N = 8 the growth misses minima that only the check finds, and the check's cost is
proportional to its effort; this table is the trade between the two that a default
budget has to choose.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import os
import time
from dataclasses import dataclass

from enumerate.completeness import run_completeness
from enumerate.grow import grow
from landscape.cli._common import amplitudes
from landscape.model.composition import composition_name
from landscape.identity.minima_index import MinimaIndex
from landscape.potentials.pair import Potential, parse_exponents
from landscape.settings import GrowthSettings, HoppingSettings, SurveySettings


@dataclass(frozen=True)
class SplitBudget(SurveySettings):
    """The check's budget with the random quenches' own effort (None: the effort)."""

    quench_effort: float | None = None

    def quenches_for(self, minima: int) -> int:
        if self.quench_effort is None:
            return super().quenches_for(minima)
        return max(self.MIN_TRIALS, math.ceil(self.quench_effort * minima))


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


@dataclass(frozen=True)
class Budget:
    """One run's parameters: trials per catalogued minimum (basin hopping's; the quenches' when
    quench_effort is None), basin-hopping step size and chains, the neighbourhood survey's
    displacements per minimum (0: none), the trials' L-BFGS-to-Newton handover, seed."""

    effort: float
    quench_effort: float | None
    step_size: float
    chains: int
    pull: float
    perturbations: int
    perturbation_pull: float
    mode_amplitudes: tuple
    newton_from: float
    seed: int

    def row(self) -> list:
        q = self.effort if self.quench_effort is None else self.quench_effort
        modes = ":".join(f"{a:g}" for a in self.mode_amplitudes) or "0"
        return [f"{self.effort:g}", f"{q:g}", f"{self.step_size:g}", self.chains, f"{self.pull:g}", self.perturbations,
                f"{self.perturbation_pull:g}", modes, f"{self.newton_from:g}", self.seed]


def check_once(grown, n: int, budget: Budget, workers: int) -> dict:
    """One check of size n on a copy of `grown`: what it added and what it cost."""
    catalog = copy.deepcopy(grown)
    hopping = HoppingSettings(step_size=budget.step_size, chains=budget.chains, pull=budget.pull, seed=budget.seed)
    start = time.perf_counter()
    checks = run_completeness(catalog, catalog.at(n), hopping, workers,
                              survey=SplitBudget(effort=budget.effort, quench_effort=budget.quench_effort,
                                                 perturbations=budget.perturbations,
                                                 perturbation_pull=budget.perturbation_pull,
                                                 mode_amplitudes=budget.mode_amplitudes,
                                                 newton_from=budget.newton_from))
    seconds = time.perf_counter() - start
    return {"seconds": seconds,
            "added": [c for check in checks for c in check.new_minima],
            "by_bh": sum(check.record["added_by_basin_hopping"] for check in checks),
            "by_quench_only": sum(check.record["added_by_quench_only"] for check in checks),
            "by_nbhd_only": sum(check.record.get("added_by_neighbourhood_only", 0) for check in checks),
            "neither": sum(check.record["catalogued_reached_by_neither"] for check in checks)}


def composition_of(cluster) -> str:
    """'4S4L' for a cluster of 4 small and 4 large bubbles."""
    n_s = int((cluster.species == 0).sum())
    return composition_name(n_s, cluster.n - n_s)


def numbers(text: str | None, kind=float) -> list:
    return [None] if text is None else [kind(v) for v in text.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--efforts", default="8,12,16,25,50")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--step-sizes", default=f"{HoppingSettings.step_size:g}")
    ap.add_argument("--chains", default=f"{HoppingSettings.chains}", help="basin-hopping chains per composition")
    ap.add_argument("--pulls", default=f"{HoppingSettings.pull:g}",
                    help="the chains' and the random quenches' centroid pull")
    ap.add_argument("--perturbations", default=f"{SurveySettings.perturbations}",
                    help="the neighbourhood survey's displacements per catalogued minimum (0: none)")
    ap.add_argument("--perturbation-pulls", default=f"{SurveySettings.perturbation_pull:g}",
                    help="the survey's centroid pull (the basin hopping's: 0.02)")
    ap.add_argument("--mode-amplitudes", default=",".join(f"{a:g}" for a in SurveySettings.mode_amplitudes) or "0",
                    help="sets of the survey's normal-mode displacement lengths, separated by ';' (0: none)")
    ap.add_argument("--quench-efforts", default=None,
                    help="random quenches per catalogued minimum (default: the same as --efforts)")
    ap.add_argument("--newton-from", default=f"{SurveySettings.newton_from:g}",
                    help="max|grad| at which the trials' L-BFGS hands over to Newton (the catalogue's: 1e-6)")
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="jkr")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--against", default=None, metavar="CATALOG",
                    help="a catalogue of the same potential (a shipped file): which of the reference minima it "
                         "holds, and which of its own additions at size N no run found")
    args = ap.parse_args()
    # seed by seed, every budget in turn: a drift of the machine's speed hits the budgets alike
    budgets = [Budget(effort, q, step, chains, pull, k, k_pull, modes, newton_from, seed)
               for seed in numbers(args.seeds, int) for newton_from in numbers(args.newton_from)
               for step in numbers(args.step_sizes) for chains in numbers(args.chains, int)
               for pull in numbers(args.pulls)
               for k in numbers(args.perturbations, int) for k_pull in numbers(args.perturbation_pulls)
               for modes in [amplitudes(t) for t in args.mode_amplitudes.split(";")]
               for effort in numbers(args.efforts)
               for q in numbers(args.quench_efforts)]
    potential = Potential(*parse_exponents(args.potential), args.mixing)
    grown, growth_s = grown_catalogue(potential, args.n, args.workers)
    minima = sum(len(e.all_minima()) for e in grown.at(args.n))
    runs = {b: check_once(grown, args.n, b, args.workers) for b in budgets}
    # one minimum across runs by the catalogue's own same-minimum rule
    reference = MinimaIndex.of((), grown.settings)
    for r in runs.values():
        r["positions"] = {reference.add(c)[0] for c in r["added"]}
    print(f"# check of N = {args.n}, LJ({args.potential}) {args.mixing}, {args.workers} workers, on the grown catalogue "
          f"({minima} minima; growth of N = {args.n}: {growth_s:.2f} s)")
    print(f"# reference: the {len(reference.items)} minima added by any of the {len(runs)} runs below")
    head = ["effort", "quench effort", "step size", "chains", "pull", "perturbations", "survey pull", "modes",
            "newton from",
            "seed",
            "added", "by bh",
            "by quench only", "by nbhd only", "share", "neither", "check s", "check/growth"]
    print(" ".join(f"{h:>14}" for h in head))
    for b, r in runs.items():
        row = b.row() + [len(r["added"]), r["by_bh"], r["by_quench_only"], r["by_nbhd_only"],
                         f"{len(r['positions'])}/{len(reference.items)}",
                         r["neither"], f"{r['seconds']:.2f}", f"{r['seconds'] / growth_s:.2f}"]
        print(" ".join(f"{v:>14}" for v in row))
    # per budget, over the seeds: how often it found the whole reference, and what it cost
    print(f"\n# per budget over the seeds: runs that found all {len(reference.items)}, minima found (least, mean), check s")
    print(" ".join(f"{h:>14}" for h in head[:9] + ["found all", "least", "mean", "check s"]))
    budgets_of = {}
    for b, r in runs.items():
        budgets_of.setdefault(dataclasses.replace(b, seed=0), []).append(r)
    for b, rs in budgets_of.items():
        found = [len(r["positions"]) for r in rs]
        secs = [r["seconds"] for r in rs]
        row = b.row()[:9] + [f"{sum(f == len(reference.items) for f in found)}/{len(rs)}", min(found),
                             f"{sum(found) / len(found):.1f}", f"{min(secs):.2f}-{max(secs):.2f}"]
        print(" ".join(f"{v:>14}" for v in row))
    # the reference minima the runs found least often: the hard ones, where a budget falls short
    print("\n# each reference minimum that some run missed: how many runs found it, and the runs that missed it "
          "(effort/quench effort/step size/chains/pull/perturbations/survey pull/modes/newton from/seed)")
    print(" ".join(f"{h:>14}" for h in ["composition", "energy", "found by"]) + "  missed by")
    for k, c in enumerate(reference.items):
        found_by = sum(k in r["positions"] for r in runs.values())
        if found_by < len(runs):
            missed = " ".join("/".join(str(v) for v in b.row()) for b, r in runs.items() if k not in r["positions"])
            print(f"{composition_of(c):>14} {c.energy:>14.8f} {f'{found_by}/{len(runs)}':>14}  {missed}")
    if args.against:
        compare_with(args.against, grown, args.n, reference)


def compare_with(path: str, grown, n: int, reference: MinimaIndex) -> None:
    """Which reference minima the catalogue at `path` holds at size n, and which minima it holds
    beyond the grown catalogue that no run found (the catalogue's same-minimum rule)."""
    from landscape.storage.hdf5 import read_catalog
    other = read_catalog(path)
    grown_index = MinimaIndex.of([c for e in grown.at(n) for c in e.all_minima()], grown.settings)
    extra = [c for e in other.at(n) for c in e.all_minima() if grown_index.add(c)[1]]
    held = MinimaIndex.of(extra, grown.settings)
    missing = [c for c in reference.items if held.add(c)[1]]
    unfound = [c for c in extra if reference.add(c)[1]]
    print(f"\n# {path}: {len(extra)} minima at N = {n} beyond the grown catalogue; "
          f"{len(missing)} of the {len(reference.items) - len(unfound)} reference minima it lacks, "
          f"{len(unfound)} of its own no run found")
    for label, group in (("lacks", missing), ("no run found", unfound)):
        for c in group:
            print(f"  {label}: {composition_of(c)} U = {c.energy:.8f}")


if __name__ == "__main__":
    main()
