"""clusters export: clusters as extxyz (ASE), JSON or CSV."""
from __future__ import annotations

from landscape.cli._common import add_selection


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--format", required=True, choices=["extxyz", "json", "csv"], help="output format")
    add_selection(p)
    p.add_argument("--out", required=True, help="output file (written atomically)")


def run(args) -> int:
    import os

    from landscape.storage.addresses import select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.errors import InputError
    from landscape.views.export import export

    if os.path.isdir(args.out):
        raise InputError(f"--out {args.out!r} is a directory; name a file")
    catalog = read_catalog(args.catalog)
    entries = select_entries(catalog, args.n, args.composition)
    count = export(catalog, entries, args.format, args.out)
    print(f"wrote {count} clusters to {args.out} ({args.format})")
    return 0
