"""clusters counts: the number of clusters per N and composition, by contact class."""
from __future__ import annotations

from landscape.cli._common import counts_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")


def run(args) -> int:
    from landscape.catalog import read_catalog

    catalog = read_catalog(args.catalog)
    p = catalog.potential
    print(f"# {args.catalog}: LJ({p.m:g},{p.n:g}) {p.mixing} mixing, ratio {p.ratio:g}, cutoff {p.cutoff:g} sigma_ij")
    print(counts_table(catalog))
    return 0
