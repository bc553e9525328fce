"""clusters identify: which catalogued cluster is each configuration of a CSV or extxyz file."""
from __future__ import annotations

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("file", help="CSV of species,x,y (one cluster) or extxyz (one or many frames)")
    p.add_argument("--scale", type=float, default=1.0, help="multiply the coordinates by this to reach sigma_LL")
    p.add_argument("--relax", action="store_true", default=True,
                   help="relax with the catalogue's minimiser first (default)")
    p.add_argument("--no-relax", dest="relax", action="store_false", help="judge the configuration as it is")
    p.add_argument("--add", action="store_true", help="add MS clusters missing from the catalogue to it")


def run(args) -> int:
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.coordinates import read_frames
    from landscape.analysis.identify import identify
    from landscape.storage.updates import merge_minima, update_catalog

    catalog = read_catalog(args.catalog, lazy=True)
    frames = read_frames(args.file, args.scale)
    rows, found, hints = [], [], set()
    for k, (positions, species) in enumerate(frames, start=1):
        r = identify(catalog, positions, species, args.relax)
        what = {"known": f"cluster {r.index}" + (f" variant {r.variant}" if r.variant else ""),
                "new": "MS, not in the catalogue", "fragmented": "fragmented", "unstable": "not MS"}[r.kind]
        rows.append([k, r.composition, what, r.verdict or "-", r.energy, r.delta_r_before, r.delta_r_after,
                     r.cluster.certificate if r.cluster is not None else "-"])
        if r.cluster is not None:
            found.append(((sum(species == 0), sum(species == 1)), r.cluster))
        if r.hint:
            hints.add(r.hint)
    print(format_table(["frame", "composition", "identified as", "verdict", "energy", "delta_r_before",
                        "delta_r_after", "new certificate"], rows))
    for h in sorted(hints):
        print(f"hint: {h}")
    if found and args.add:
        merge = merge_minima(args.catalog, found)
        update_catalog(args.catalog, merge, computed=catalog)
        if merge.added:
            print(f"added {len(merge.added)} MS clusters to {args.catalog} (found_by = identify)")
        if len(merge.added) < len(found):
            print(f"{len(found) - len(merge.added)} of them the catalogue holds already (another "
                  f"command added them meanwhile, or two frames are one cluster): nothing to add for those")
    elif found:
        print(f"{len(found)} MS clusters are not in the catalogue: --add adds them")
    return 0
