"""Protocol 1 (cooled Langevin MD) throughput on 3S3L: runs per second at R = 0.1 and 0.01, one and two cores.

    python benchmarks/protocol1.py [--runs 2000] [--potential 12,6]
"""
from __future__ import annotations

import argparse
import time

from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.potentials.pair import Potential, parse_exponents
from landscape.sampling.protocols import sample_protocol
from landscape.settings import CoolingSettings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--potential", default="12,6")
    args = ap.parse_args()
    potential = Potential(*parse_exponents(args.potential))
    catalog = read_catalog(resolve_catalog(potential.name()))
    entry = catalog.entries[(3, 3)]
    # compile / load the kernels first
    sample_protocol(entry, potential, catalog.settings, CoolingSettings(), 4, 0, "warm", workers=1)
    print(f"# protocol 1, 3S3L, LJ({args.potential}) {potential.mixing}, open boundaries, T0 = 0.2, dt = 0.005")
    print(f"{'rate':>6} {'workers':>7} {'runs':>6} {'MD steps/run':>12} {'wall s':>8} {'runs/s':>8} "
          f"{'10k runs s':>10} {'classified':>10}")
    for rate in (0.1, 0.01):
        runs = args.runs if rate == 0.1 else max(1000, args.runs // 2)  # >= 4 blocks of 250: both cores busy
        for workers in (1, 2):
            t = time.perf_counter()
            s = sample_protocol(entry, potential, catalog.settings, CoolingSettings(rate=rate), runs, 1, "bench",
                                workers=workers)
            wall = time.perf_counter() - t
            steps = int(round(0.2 / (rate * 0.005)))
            print(f"{rate:>6} {workers:>7} {runs:>6} {steps:>12} {wall:8.2f} {runs / wall:8.0f} "
                  f"{10000 / (runs / wall):10.1f} {s.classified:>10}")


if __name__ == "__main__":
    main()
