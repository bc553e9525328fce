"""clusters compare: match the clusters of two catalogues, or rank one catalogue's against a measured cluster."""
from __future__ import annotations

import math

from landscape.cli._common import format_table
from landscape.identity.compare import SAME_THRESHOLD


def add_arguments(p):
    p.add_argument("catalog_a", help="catalogue A (.h5)")
    p.add_argument("catalog_b", nargs="?", help="catalogue B (.h5); not with --closest-to")
    p.add_argument("--composition", default=None, help="one or a comma list (default: every common composition)")
    p.add_argument("--threshold", type=float, default=SAME_THRESHOLD,
                   help=f"largest Delta R (sigma_LL) for a 'changed' pair (default {SAME_THRESHOLD:g})")
    p.add_argument("--closest-to", default=None,
                   help="rank A's clusters by Delta R to a measured cluster (CSV species,x,y or extxyz)")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiply the measured coordinates by this to reach sigma_LL (default 1)")


def run(args) -> int:
    from landscape.storage.addresses import parse_compositions
    from landscape.storage.hdf5 import read_catalog
    from landscape.identity.compare import compare_entries, rank_by_distance
    from landscape.identity.contacts import contact_names
    from landscape.model.composition import composition_name
    from landscape.storage.coordinates import check_scale, read_coordinates
    from landscape.errors import InputError

    check_scale(args.scale)
    if not (math.isfinite(args.threshold) and args.threshold > 0):
        raise InputError(f"--threshold must be a positive finite Delta R in sigma_LL, got {args.threshold}")
    a = read_catalog(args.catalog_a)
    if args.closest_to:
        positions, species = read_coordinates(args.closest_to, args.scale)
        n_s = int((species == 0).sum())
        key = (n_s, len(species) - n_s)
        if key not in a.entries:
            raise InputError(f"{args.catalog_a} has no composition {composition_name(*key)} for {args.closest_to}")
        ranked = rank_by_distance(positions, species, a.entries[key])
        print(format_table(["rank", "index", "delta_r", "energy_per_bubble", "class"],
                           [[k, c.index, d, c.energy_per_bubble, c.contact_class]
                            for k, (d, c) in enumerate(ranked, start=1)]))
        return 0
    if not args.catalog_b:
        raise InputError("compare needs two catalogues (or --closest-to FILE.csv)")
    b = read_catalog(args.catalog_b)
    keys = parse_compositions(args.composition)
    if keys is None:
        keys = [k for k in a.entries if k in b.entries]
    for k in keys:
        if k not in a.entries or k not in b.entries:
            raise InputError(f"composition {composition_name(*k)} is not in both catalogues")
    keys.sort(key=lambda k: (sum(k), -k[0]))
    for key in keys:
        ea, eb = a.entries[key], b.entries[key]
        matches = compare_entries(ea, eb, args.threshold)
        rows = [[m.status, m.index_a or "-", m.index_b or "-", m.delta_r,
                 contact_names(m.opened, ea.clusters[0].species) or "-",
                 contact_names(m.closed, ea.clusters[0].species) or "-"] for m in matches]
        counts = {st: sum(m.status == st for m in matches) for st in ("same", "changed", "only-in-A", "only-in-B")}
        print(f"# {ea.name}: A = {args.catalog_a} ({len(ea.clusters)}), B = {args.catalog_b} "
              f"({len(eb.clusters)}): " + ", ".join(f"{v} {k}" for k, v in counts.items()))
        print(format_table(["status", "index_A", "index_B", "delta_r", "opened (A numbering)", "closed"], rows))
        print()
    return 0
