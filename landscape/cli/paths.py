"""clusters paths: the lowest-barrier (minimax) path between two clusters of a composition."""
from __future__ import annotations

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) with transition states (clusters connect)")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--from", dest="start", type=int, default=None, help="cluster index to start from")
    p.add_argument("--to", dest="end", type=int, default=None, help="cluster index to reach")
    p.add_argument("--plot", default=None, help="also draw the energy profile to this file (.png, .svg)")
    p.add_argument("--barriers", action="store_true",
                   help="instead: every cluster's barrier to the global minimum (cluster 1)")
    p.add_argument("--sample", default=None, help="with --barriers: the sample's probabilities beside them, "
                                                  "and their Spearman correlation with the barrier")


def run(args) -> int:
    from landscape.errors import InputError
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.transitions.network import lowest_barrier_path, rearrangement_type

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    entry.require_transition_states()
    if args.barriers:
        return _barriers(entry, args.sample)
    if args.start is None or args.end is None:
        raise InputError("paths needs --from and --to (or --barriers)")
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
        from landscape.views import plots
        plots.path_profile(entry, steps, args.plot)
        print(f"wrote {args.plot}")
    return 0


def _barriers(entry, sample_name) -> int:
    from landscape.transitions.network import barrier_probability_correlation, barriers_to_global_minimum

    sample = entry.sample_named(sample_name) if sample_name is not None else None
    barriers = barriers_to_global_minimum(entry)
    rows = []
    for c in entry.clusters:
        b = barriers.get(c.index)
        rows.append([c.index, c.energy_per_bubble, c.contact_class, "not connected" if b is None else b]
                    + ([float(sample.probability[c.index - 1])] if sample is not None else []))
    print(format_table(["index", "energy_per_bubble", "class", "barrier_to_1"] + (["probability"] if sample else []),
                       rows))
    if sample is not None:
        rho, pval, n = barrier_probability_correlation(barriers, sample)
        if n > 2:
            print(f"\nSpearman rank correlation of probability with the barrier to cluster 1 "
                  f"(clusters 2.. joined to 1, sample '{sample_name}'): rho = {rho:.3f}, p-value = {pval:.3g}")
    return 0
