"""clusters verify: recompute every stored number of a catalogue from its positions, and say what does not hold."""
from __future__ import annotations

from landscape.cli._common import add_quiet, add_selection, add_workers, format_table, progress_bar, workers


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    add_selection(p)
    p.add_argument("--deep", action="store_true",
                   help="also descend from every transition state and check both ends reach the stored minima")
    add_workers(p)
    add_quiet(p)


def run(args) -> int:
    from landscape.analysis.verify import verify_catalog
    from landscape.storage.addresses import select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.provenance import describe

    catalog = read_catalog(args.catalog)
    entries = select_entries(catalog, args.n, args.composition)
    with progress_bar(args, len(entries), "composition", "verify") as tick:
        reports = verify_catalog(catalog, entries, args.deep, workers(args),
                                 progress=(lambda r: tick(1)) if tick else None)
    print(format_table(["N", "composition", "minima", "transition_states", "samples", "failures"],
                       [[r.n, r.composition, r.minima, r.transition_states, r.samples, len(r.failures)]
                        for r in reports]))
    failures = [f for r in reports for f in r.failures]
    if failures:
        print()
        print(format_table(["composition", "item", "what", "stored", "recomputed"],
                           [[f.composition, f.item, f.what, f.stored, f.recomputed] for f in failures]))
    print()
    for line in describe(catalog):
        print(f"# {line}")
    minima = sum(r.minima for r in reports)
    ts = sum(r.transition_states for r in reports)
    what = f"{minima} minima, {ts} transition states{' (descents included)' if args.deep else ''}, " \
           f"{sum(r.samples for r in reports)} samples in {len(reports)} compositions"
    if failures:
        print(f"FAILED: {len(failures)} items of {args.catalog} do not hold ({what})")
        return 1
    print(f"verified: every stored number of {args.catalog} holds ({what})")
    return 0
