"""clusters thermo: harmonic-superposition occupation probabilities and heat capacity against T."""
from __future__ import annotations

import json

import numpy as np

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--temperatures", default="0.01:0.5:50",
                   help="FIRST:LAST:COUNT, k_B T in eps_LL, all > 0 (default 0.01:0.5:50)")
    p.add_argument("--format", default="table", choices=["table", "json", "csv"], help="output format (default table)")


def temperatures(text: str) -> np.ndarray:
    from landscape.errors import InputError
    try:
        first, last, count = text.split(":")
        first, last, count = float(first), float(last), int(count)
    except ValueError:
        raise InputError(f"--temperatures must be FIRST:LAST:COUNT, e.g. 0.01:0.5:50, got {text!r}") from None
    if not (np.isfinite(first) and np.isfinite(last) and 0 < first <= last <= 100 and 1 <= count <= 10000):
        raise InputError(f"--temperatures needs 0 < FIRST <= LAST <= 100 and 1..10000 values, got {text!r}")
    return np.linspace(first, last, count)


def run(args) -> int:
    from landscape.addresses import one_entry
    from landscape.catalog import read_catalog
    from landscape.thermodynamics import heat_capacity, occupation

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    T = temperatures(args.temperatures)
    p = occupation(entry, T, catalog.settings.zero_tol)
    C = heat_capacity(entry, T, catalog.settings.zero_tol)
    if args.format == "json":
        print(json.dumps({"composition": entry.name, "temperatures": T.tolist(), "heat_capacity": C.tolist(),
                          "probability": {str(c.index): p[:, c.index - 1].tolist() for c in entry.clusters}},
                         indent=1))
        return 0
    if args.format == "csv":
        print(",".join(["T", "C"] + [f"p{c.index}" for c in entry.clusters]))
        for t, c, row in zip(T, C, p):
            print(",".join(repr(float(v)) for v in [t, c, *row]))
        return 0
    rows = []
    for t, c, row in zip(T, C, p):
        order = np.argsort(-row)
        rows.append([float(t), float(c), int(order[0] + 1), float(row[order[0]]), int(order[1] + 1),
                     float(row[order[1]])])
    print(format_table(["T", "C/k_B", "most_probable", "p", "second", "p_second"], rows))
    print(f"\nharmonic superposition over the {len(entry.all_minima())} minima of {entry.name} "
          "(docs/definitions.md); --format json or csv gives p_i(T) of every cluster")
    return 0
