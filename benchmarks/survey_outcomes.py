"""Where the neighbourhood survey's copies go, and what a survey of k copies finds.

    python benchmarks/survey_outcomes.py [--n 8] [--potential 12,6] [--mixing cubic] [--copies 240]
                                         [--steps 0.2] [--pulls 0.02,0] [--ks 15,30,60,120]
                                         [--orders 200] [--workers 2] [--seed 12345]

(about 6 minutes for five steps and two pulls at N = 8 on 2 cores, most of it the read-off)

The catalogue grown to size n as check_budget.py grows it (each size below checked with
the defaults), then for each step size and pull: every minimum of every mixed composition
displaced `copies` times (Gaussian of std step, sigma_LL), each copy quenched with that
pull and classified as the survey does (enumerate.neighbourhood), and the closure run over
the new minima this reaches, each copy's outcome kept per start minimum.  Printed: the
share of copies that fall back into the minimum they started from, the cost per copy and
worker, and, reading a survey of k copies off the first k outcomes of each start in
`orders` random orders (closure included), how many of the minima beyond the grown
catalogue that any setting reached it finds on average and how often it finds them all.
Why: a copy costs its descent wherever it ends, and the survey exists for the rare copy
that ends in a small basin next to its start; this is the table that chose the survey's
step and pull.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np
from check_budget import grown_catalogue    # benchmarks/, the script's own folder

from landscape.optimisation.classify import Classifier, minimum_key
from landscape.model.composition import species_array
from landscape.identity.minima_index import MinimaIndex
from enumerate.neighbourhood import displaced_copies
from landscape.parallel import Pool
from landscape.potentials.pair import Potential, parse_exponents
from landscape.settings import SurveySettings


@dataclass(frozen=True)
class OutcomeTask:
    entry: object
    potential: Potential
    settings: object
    copies: int
    step: float
    pull: float
    seed: int


def composition_outcomes(task: OutcomeTask):
    """Worker: (composition, [(start, [outcome of each copy])], [energy of each new minimum]).
    A start or an outcome is ('k', index, variant) for a catalogued minimum, ('n', j) for the
    j-th new one, or (kind,) for a copy that ended fragmented or unstable."""
    entry = task.entry
    classifier = Classifier.for_entry(entry, task.potential, task.settings, SurveySettings.newton_from)
    species = np.asarray(species_array(entry.n_s, entry.n_l), dtype=np.int64)
    rng = np.random.default_rng(task.seed)
    found = MinimaIndex.of((), task.settings)

    def names(outcomes):
        out, fresh = [], []
        for o in outcomes:
            key, is_new = minimum_key(o, found)
            if key is None:
                out.append((o.kind,))
            elif key[0] == "new":
                out.append(("n", key[1]))
            else:
                out.append(("k",) + key)
            if is_new:
                fresh.append((out[-1], o.cluster.positions.ravel()))
        return out, fresh

    starts = np.array([c.positions.ravel() for c in entry.all_minima()])
    start_names, _ = names(classifier.classify_block(*classifier.quench(starts, species, 0.0), species))
    rows, frontier = [], list(zip(start_names, starts))
    while frontier:
        reached = []
        for name, x0 in frontier:
            copies = displaced_copies(x0[None, :], task.copies, task.step, rng)
            outs, fresh = names(classifier.classify_block(*classifier.quench(copies, species, task.pull), species))
            rows.append((name, outs))
            reached += fresh
        frontier = reached
    return (entry.n_s, entry.n_l), rows, [c.energy for c in found.items]


def survey_of_k(result, k: int, rng) -> tuple[set, int]:
    """The new minima (composition, rounded energy) a survey of k copies per start finds, read off
    the first k of each start's recorded outcomes in a random order, and its copies."""
    found, copies = set(), 0
    for composition, rows, energies in result:
        table = dict(rows)
        order = {name: rng.permutation(len(outs))[:k] for name, outs in rows}
        frontier = [name for name, _ in rows if name[0] != "n"]
        seen = set()
        while frontier:
            reached = []
            for name in frontier:
                copies += k
                for i in order[name]:
                    o = table[name][i]
                    if o[0] == "n" and o not in seen:
                        seen.add(o)
                        reached.append(o)
            frontier = reached
        found |= {(composition, round(energies[o[1]], 6)) for o in seen}
    return found, copies


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="cubic")
    ap.add_argument("--copies", type=int, default=240)
    ap.add_argument("--steps", default=f"{SurveySettings.perturbation_step:g}")
    ap.add_argument("--pulls", default="0.02,0")
    ap.add_argument("--ks", default="15,30,60,120")
    ap.add_argument("--orders", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=12345)
    args = ap.parse_args()
    potential = Potential(*parse_exponents(args.potential), args.mixing)
    grown, _ = grown_catalogue(potential, args.n, args.workers)
    entries = [e for e in grown.at(args.n) if e.n_s and e.n_l]
    settings = [(float(s), float(p)) for s in args.steps.split(",") for p in args.pulls.split(",")]
    ks = [int(k) for k in args.ks.split(",") if int(k) <= args.copies]
    results = {}
    print(f"# neighbourhood survey of the grown N = {args.n}, LJ({args.potential}) {args.mixing}: {args.copies} "
          f"copies of every minimum, {args.workers} workers")
    head = ["step", "pull", "copies", "fall back", "fragmented", "unstable", "us/copy", "new minima"]
    print(" ".join(f"{h:>11}" for h in head))
    with Pool(args.workers) as pool:
        # every worker's kernels loaded before the first timing
        list(pool.map(composition_outcomes, [OutcomeTask(e, potential, grown.settings, 1, 0.2, 0.0, 0)
                                             for e in entries], chunksize=1))
        for step, pull in settings:
            tasks = [OutcomeTask(e, potential, grown.settings, args.copies, step, pull, args.seed) for e in entries]
            start = time.perf_counter()
            result = list(pool.map(composition_outcomes, tasks, chunksize=1))
            seconds = time.perf_counter() - start
            outs = [(name, o) for _, rows, _ in result for name, outcomes in rows for o in outcomes]
            n = len(outs)
            row = [f"{step:g}", f"{pull:g}", n, f"{sum(o == name for name, o in outs) / n:.3f}",
                   sum(o == ("fragmented",) for _, o in outs), sum(o == ("unstable",) for _, o in outs),
                   f"{args.workers * 1e6 * seconds / n:.1f}", sum(len(e) for _, _, e in result)]
            print(" ".join(f"{v:>11}" for v in row))
            results[(step, pull)] = result
    rng = np.random.default_rng(args.seed)
    draws = {key: [survey_of_k(r, k, rng) for k in ks for _ in range(args.orders)] for key, r in results.items()}
    reference = set().union(*(f for d in draws.values() for f, _ in d))
    print(f"\n# a survey of k copies per start, {args.orders} random orders each: of the {len(reference)} minima "
          "beyond the grown catalogue that any setting reached, found on average / share of orders that found all")
    print(" ".join(f"{h:>11}" for h in ["step", "pull"] + [f"k={k}" for k in ks]))
    for (step, pull), d in draws.items():
        cells = []
        for i in range(len(ks)):
            found = [len(f & reference) for f, _ in d[i * args.orders:(i + 1) * args.orders]]
            cells.append(f"{np.mean(found):.2f}/{np.mean([f == len(reference) for f in found]):.2f}")
        print(" ".join(f"{v:>11}" for v in [f"{step:g}", f"{pull:g}"] + cells))
    unique = {key: set().union(*(f for f, _ in d)) for key, d in draws.items()}
    for key, got in unique.items():
        for composition, energy in sorted(reference - got):
            print(f"# step {key[0]:g}, pull {key[1]:g} never reached {composition[0]}S{composition[1]}L U = {energy:.6f}")


if __name__ == "__main__":
    main()
