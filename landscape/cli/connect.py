"""clusters connect: every transition state between the catalogued minima, stored in the catalogue."""
from __future__ import annotations

import time

from landscape.cli._common import (add_quiet, add_seed, add_selection, add_workers, format_table, progress_bar,
                                   seed, workers)
from landscape.settings import ConnectSettings

HEADERS = ["N", "composition", "minima", "starts", "walks", "plateaus", "TS", "degenerate", "components", "unconnected",
           "new_last_10%", "new_minima"]


def add_arguments(p):
    d = ConnectSettings
    p.add_argument("catalog", help="catalogue file (.h5); the transition states are stored in it")
    add_selection(p)
    p.add_argument("--perturbations", type=int, default=d.perturbations,
                   help=f"randomly perturbed starts per minimum, besides the 2(2N-3) mode starts "
                        f"(default {d.perturbations})")
    p.add_argument("--perturbation-size", type=float, default=d.perturbation_size,
                   help=f"std of the perturbation, sigma_LL (default {d.perturbation_size})")
    p.add_argument("--no-walks", dest="walks", action="store_false",
                   help="no floppy walks (one per contact of every minimum: the contact broken, the "
                        "cluster moved along the floppy mode left until another contact forms)")
    add_seed(p, d.seed)
    add_workers(p, scheduler=True)
    add_quiet(p)


def run(args) -> int:
    from landscape.storage.addresses import select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.transitions.connect import connect
    from landscape.storage.updates import merge_transition_states, update_catalog

    catalog = read_catalog(args.catalog, lazy=True)
    entries = select_entries(catalog, args.n, args.composition)
    settings = ConnectSettings(perturbations=args.perturbations, perturbation_size=args.perturbation_size,
                               walks=args.walks, seed=seed(args))
    start = time.perf_counter()
    with progress_bar(args, len(entries), "composition", "transition states") as tick:
        results = connect(catalog, entries, settings, workers(args), progress=tick)
    update_catalog(args.catalog, merge_transition_states(args.catalog, results), computed=catalog)
    rows = [[e.n, e.name, r.stats.minima, r.stats.starts, r.stats.walks,
             r.stats.walks_on_plateaus, r.stats.transition_states,
             r.stats.degenerate, r.stats.components, r.stats.unconnected_clusters or "-",
             r.stats.new_in_last_10_percent_of_starts, r.stats.new_minima] for e, r in zip(entries, results)]
    print(format_table(HEADERS, rows))
    searches = sum(r.stats.starts + r.stats.double_ended_tried for r in results)
    elapsed = time.perf_counter() - start
    print(f"\n{sum(len(r.transition_states) for r in results)} transition states in {len(entries)} compositions; "
          f"{searches} saddle searches in {elapsed:.1f} s ({searches / elapsed:.0f} per second); "
          "plateaus = floppy walks whose highest point is flat (a fourth zero mode) and gave no TS; "
          "new_last_10% = distinct TS first found by the last 10 % of the single-ended starts; "
          "unconnected = clusters outside the global minimum's component")
    return 0
