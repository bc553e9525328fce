"""Protocol 1 against its models at several cooling rates: basin volume, kinetic (from
equilibrium at T0) and basin_anneal (the gas collapses into the basins, then rearranges as it
cools), with the evaporation estimate against the fragmented share.

    python benchmarks/protocol1_model.py [--runs 4000] [--rates 0.02,0.1,0.5] [--seed 11]

For (12,6) and (30,50) JKR 3S3L (the shipped catalogues: their transition states and quench
samples), protocol 1 (open boundaries, T0 = 0.2) is sampled afresh at each rate in a copy of
the file, and each prediction's total variation from it is printed with the sample's noise
(the total variation two samples of its size would show by chance, by bootstrap).
"""
from __future__ import annotations

import argparse
import os
import shutil
import tempfile

import numpy as np

from landscape.settings import CoolingSettings
from landscape.storage.hdf5 import read_catalog
from landscape.sampling.protocols import sample_protocol
from landscape.thermodynamics.explain import agreement, evaporated_share, predictions

ROOT = os.path.join(os.path.dirname(__file__), "..", "catalogs")


def chance(p: np.ndarray, n: int, seed: int, draws: int = 200) -> float:
    """The mean total variation between p and a multinomial sample of n runs drawn from it."""
    rng = np.random.default_rng(seed)
    return float(np.mean([0.5 * np.abs(rng.multinomial(n, p) / n - p).sum() for _ in range(draws)]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=4000)
    ap.add_argument("--rates", default="0.02,0.1,0.5")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    args = ap.parse_args()
    rates = [float(r) for r in args.rates.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("lj12-6_jkr", "lj30-50_jkr"):
            path = os.path.join(tmp, f"{name}.h5")
            shutil.copy(os.path.join(ROOT, f"{name}.h5"), path)
            catalog = read_catalog(path)
            entry = catalog.entries[(3, 3)]
            basin = entry.samples["quench"]
            for rate in rates:
                settings = CoolingSettings(t0=0.2, rate=rate, boundary="open")
                sample = sample_protocol(entry, catalog.potential, catalog.settings, settings, args.runs, args.seed,
                                         f"p1-R{rate:g}", args.workers)
                pred = predictions(entry, catalog.potential, 0.2, rate, basin)
                tv = {k: agreement(sample, p).total_variation for k, p in pred.items()}
                rows.append((name, rate, sample.classified, chance(sample.probability, sample.classified, args.seed),
                             tv["basin"], tv["kinetic"], tv["basin_anneal"],
                             sample.n_fragmented / sample.runs, evaporated_share(entry, catalog.potential, 0.2, rate,
                                                                                  basin)))
    print(f"\n# protocol 1 (open, T0 = 0.2), 3S3L, {args.runs} runs per rate, seed {args.seed}; total variation of "
          "each prediction from the sample; chance = that of a sample of this size from its own distribution")
    head = ("potential", "rate", "classified", "chance", "basin", "kinetic", "basin_anneal", "fragmented",
            "evaporated")
    print("  ".join(f"{h:>12}" for h in head))
    for r in rows:
        print("  ".join([f"{r[0]:>12}", f"{r[1]:>12g}", f"{r[2]:>12d}"] + [f"{v:>12.3f}" for v in r[3:8]]
                        + [f"{r[8]:>12.2g}"]))


if __name__ == "__main__":
    main()
