"""clusters complete: the basin-hopping completeness check of a catalogue."""
from __future__ import annotations

from landscape.cli._common import (COMPLETE_HEADERS, add_hopping_options, add_quiet, add_selection, add_workers,
                                   completeness_rows, format_table, hopping_settings, progress_wanted, workers)


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5); rewritten with what the check adds and records")
    add_selection(p)
    add_hopping_options(p)
    add_workers(p, scheduler=True)
    add_quiet(p)


def run(args) -> int:
    from enumerate.completeness import run_completeness
    from landscape.addresses import select_entries
    from landscape.catalog import read_catalog
    from landscape.updates import merge_completeness, update_catalog

    catalog = read_catalog(args.catalog)
    entries = select_entries(catalog, args.n, args.composition)
    hopping = hopping_settings(args)
    checks = run_completeness(catalog, entries, hopping, workers(args), progress=progress_wanted(args))
    update_catalog(args.catalog, merge_completeness(args.catalog, checks), computed=catalog)
    rows = completeness_rows(entries, checks)
    print(format_table(COMPLETE_HEADERS, rows))
    found = sum(r[4] + r[5] for r in rows)
    for e, c in zip(entries, checks):
        if c.record["unvisited_clusters"]:
            print(f"{e.name}: catalogued clusters not visited: {c.record['unvisited_clusters']}")
    print(f"\n{'no minimum outside the catalogue was found' if not found else f'{found} new minima added (found_by = basin_hopping)'}; "
          f"steps per composition = {hopping.chains} chains x {hopping.steps}; "
          "last_new_step = the step (within a chain) at which the last distinct minimum was first reached")
    return 0
