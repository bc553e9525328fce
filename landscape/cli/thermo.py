"""clusters thermo: harmonic-superposition occupation probabilities and heat capacity against T."""
from __future__ import annotations

import json

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--temperatures", default="0.01:0.5:50",
                   help="FIRST:LAST:COUNT, one value or a comma list; k_B T in eps_LL, each in (0, 100] "
                        "(default 0.01:0.5:50)")
    p.add_argument("--format", default="table", choices=["table", "json", "csv"], help="output format (default table)")


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.thermodynamics.harmonic import heat_capacity, leaders, occupation, parse_temperatures

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    T = parse_temperatures(args.temperatures)
    p = occupation(entry, T, catalog.settings.zero_tol)
    C = heat_capacity(entry, T, catalog.settings.zero_tol)
    if args.format == "json":
        print(json.dumps({"composition": entry.name, "temperatures": list(map(float, T)),
                          "heat_capacity": list(map(float, C)),
                          "probability": {str(c.index): [float(row[c.index - 1]) for row in p]
                                          for c in entry.clusters}},
                         indent=1))
        return 0
    if args.format == "csv":
        print(",".join(["T", "C"] + [f"p{c.index}" for c in entry.clusters]))
        for t, c, row in zip(T, C, p):
            print(",".join(repr(float(v)) for v in [t, c, *row]))
        return 0
    rows = []
    for t, c, row in zip(T, C, p):
        (first, p1), (second, p2) = leaders(row, 2)
        rows.append([float(t), float(c), first, p1, second, p2])
    print(format_table(["T", "C/k_B", "most_probable", "p", "second", "p_second"], rows))
    print(f"\nharmonic superposition over the {len(entry.all_minima())} minima of {entry.name} "
          "(docs/definitions.md); --format json or csv gives p_i(T) of every cluster")
    return 0
