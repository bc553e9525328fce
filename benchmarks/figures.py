"""What a gallery figure costs per panel: seconds and bytes of `clusters plot --kind gallery`.

    python benchmarks/figures.py [--catalog lj12-6_jkr] [--compositions 3S3L,3S5L,4S4L]

Prints one row per composition (clusters, seconds, MB, and both per cluster); the per-panel
figures are what landscape.views.plots.GALLERY_COST uses to warn before a large gallery.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

from landscape.storage.addresses import parse_compositions
from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.views.plots import gallery


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default="lj12-6_jkr")
    ap.add_argument("--compositions", default="3S3L,3S5L,4S4L")
    args = ap.parse_args()
    catalog = read_catalog(resolve_catalog(args.catalog))
    print(f"# gallery PNGs of {args.catalog}, {os.cpu_count()} cores")
    print(f"{'composition':>11} {'clusters':>8} {'s':>7} {'MB':>6} {'s/cluster':>9} {'kB/cluster':>10}")
    with tempfile.TemporaryDirectory() as folder:
        for key in parse_compositions(args.compositions):
            entry = catalog.entries[key]
            out = os.path.join(folder, f"{entry.name}.png")
            t = time.perf_counter()
            gallery(catalog, entry, out)
            seconds, size = time.perf_counter() - t, os.path.getsize(out)
            k = len(entry.clusters)
            print(f"{entry.name:>11} {k:>8} {seconds:>7.1f} {size / 1e6:>6.1f} {seconds / k:>9.3f} {size / 1e3 / k:>10.1f}")


if __name__ == "__main__":
    main()
