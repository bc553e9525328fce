"""clusters html: the catalogue as a static, browsable site (no server, no network)."""
from __future__ import annotations


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--out", required=True, help="folder for the site (replaced if it holds an earlier site)")


def run(args) -> int:
    import os

    from landscape.storage.hdf5 import read_catalog
    from landscape.views.site import write_site

    catalog = read_catalog(args.catalog)
    pages = write_site(catalog, args.out)
    print(f"wrote {pages} pages to {args.out}; open {os.path.join(args.out, 'index.html')} in a browser")
    return 0
