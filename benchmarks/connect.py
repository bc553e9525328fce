"""Transition-state search throughput: clusters connect on the shipped (12,6) JKR catalogue.

    python benchmarks/connect.py [--workers 2] [--n7]

Prints, for N <= 6 (and with --n7 for N = 7), the transition states found, the saddle searches
and their rate, beside the growth's minimisations per second on the same machine.
"""
from __future__ import annotations

import argparse
import os
import time

from enumerate.grow import grow
from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.potentials.pair import Potential
from landscape.settings import ConnectSettings
from landscape.transitions.connect import connect


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--n7", action="store_true", help="also every composition of N = 7")
    args = ap.parse_args()
    grow(Potential(12, 6), nmax=4, workers=1)                      # compile the kernels first
    t = time.perf_counter()
    grown = grow(Potential(12, 6), nmax=6, workers=args.workers)
    growth_wall = time.perf_counter() - t
    minimisations = sum(e.stats["minimisations"] for e in grown.entries.values())
    catalog = read_catalog(resolve_catalog("lj12-6_jkr"))
    connect(catalog, [catalog.entries[(2, 2)]], ConnectSettings(), workers=1)   # compile
    rows = []
    for label, sizes in (("N <= 6", range(2, 7)), ("N = 7", [7] if args.n7 else [])):
        entries = [e for n in sizes for e in catalog.at(n) if n in catalog.levels() and e.n >= 3]
        if not entries:
            continue
        t = time.perf_counter()
        results = connect(catalog, entries, ConnectSettings(), workers=args.workers)
        wall = time.perf_counter() - t
        searches = sum(r.stats.starts + r.stats.double_ended_tried for r in results)
        rows.append((label, len(entries), sum(len(r.transition_states) for r in results), searches, wall,
                     sum(r.stats.components > 1 for r in results)))
    print(f"# clusters connect, LJ(12,6) jkr, default settings, {args.workers} workers, {os.cpu_count()} cores")
    print(f"{'sizes':<8} {'comps':>5} {'TS':>6} {'searches':>9} {'wall s':>7} {'searches/s':>10} {'not connected':>13}")
    for label, comps, ts, searches, wall, apart in rows:
        print(f"{label:<8} {comps:>5} {ts:>6} {searches:>9} {wall:7.1f} {searches / wall:10.0f} {apart:>13}")
    print(f"growth N <= 6 on the same machine: {minimisations} minimisations in {growth_wall:.2f} s "
          f"({minimisations / growth_wall:.0f} per second)")


if __name__ == "__main__":
    main()
