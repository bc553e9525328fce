"""clusters paths: the lowest-barrier (minimax) path between two clusters of a composition."""
from __future__ import annotations

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) with transition states (clusters connect)")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--from", dest="start", type=int, required=True, help="cluster index to start from")
    p.add_argument("--to", dest="end", type=int, required=True, help="cluster index to reach")
    p.add_argument("--plot", default=None, help="also draw the energy profile to this file (.png, .svg)")


def run(args) -> int:
    from landscape.addresses import one_entry
    from landscape.catalog import read_catalog
    from landscape.errors import InputError
    from landscape.network import lowest_barrier_path, rearrangement_type

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    if not entry.connect:
        raise InputError(f"{entry.name} of {args.catalog} has no transition states; run 'clusters connect' first")
    steps = lowest_barrier_path(entry, args.start, args.end)
    rows, highest = [], -float("inf")
    for i, ts in steps:
        if ts is not None:
            t = entry.transition_states[ts - 1]
            highest = max(highest, t.energy)
            rows.append([f"TS {ts}", "-", t.energy, t.energy / entry.n, rearrangement_type(t)])
        c = entry.clusters[i - 1]
        rows.append([f"cluster {i}", c.contact_class, c.energy, c.energy_per_bubble, "-"])
    print(format_table(["step", "class", "energy", "energy_per_bubble", "rearrangement"], rows))
    start = entry.clusters[args.start - 1]
    print(f"\nhighest transition state on the path: U = {highest:.6f} eps_LL, "
          f"{highest - start.energy:.6f} above cluster {args.start}")
    if args.plot:
        from landscape import plots
        plots.path_profile(entry, steps, args.plot)
        print(f"wrote {args.plot}")
    return 0
