"""Block classification against the reference path, on every shipped catalogue's 3S3L and 3S4L.

    python benchmarks/classify.py [--runs 100000] [--catalogs catalogs/*.h5]

For each catalogue and composition: `runs` quenches from uniform random starts
(box packing 0.3, centroid pull 0.02, seed 0), each classified twice, by
Classifier.classify_block (graph keys, memoised certificates, one numba call per
block of 500) and by Classifier.classify_full (numpy contacts, a pynauty call
per run).  Prints how many outcomes (kind, index, variant, verdict) agree and the
classification rate of each path on one core (the quench itself not included).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.optimisation.classify import LABELS, Classifier
from landscape.model.composition import species_array
from landscape.sampling.quench import BLOCK, box_side


def compare(catalog, key, runs):
    species = species_array(*key)
    classifier = Classifier.for_entry(catalog.entries[key], catalog.potential, catalog.settings)
    rng = np.random.default_rng(0)
    starts = rng.uniform(0.0, box_side(species, catalog.potential, 0.3), (runs, 2 * species.size))
    xs, us, gs = classifier.quench(starts, species, 0.02)
    LABELS.clear()
    t = time.perf_counter()
    fast = []
    for b in range(0, runs, BLOCK):
        fast += classifier.classify_block(xs[b:b + BLOCK], us[b:b + BLOCK], gs[b:b + BLOCK], species)
    t_fast = time.perf_counter() - t
    calls = len(LABELS)
    t = time.perf_counter()
    reference = [classifier.classify_full(x, u, g, species) for x, u, g in zip(xs, us, gs)]
    t_full = time.perf_counter() - t
    same = sum((a.kind, a.index, a.variant, a.verdict) == (b.kind, b.index, b.variant, b.verdict)
               for a, b in zip(fast, reference))
    return same, runs / t_fast, runs / t_full, calls


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--catalogs", nargs="*", default=list(shipped_catalogs().values()))
    args = ap.parse_args()
    print(f"# block vs reference classification, {args.runs} quenches per row, one core")
    print(f"{'catalogue':<22} {'comp.':<6} {'identical':>10} {'block /s':>10} {'reference /s':>13} "
          f"{'speed-up':>9} {'pynauty calls':>14}")
    for path in args.catalogs:
        catalog = read_catalog(path)
        for key in ((3, 3), (3, 4)):
            if key not in catalog.entries:
                continue
            same, fast, full, calls = compare(catalog, key, args.runs)
            print(f"{catalog.potential.name():<22} {catalog.entries[key].name:<6} {same:>5}/{args.runs:<5}"
                  f"{fast:>9.0f} {full:>13.0f} {fast / full:>9.1f} {calls:>14}", flush=True)


if __name__ == "__main__":
    main()
