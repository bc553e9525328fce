"""Basin-hopping steps and wall time needed to visit every 3S3L cluster, (12,6) and (30,50) JKR.

    python benchmarks/basin.py [--chains 2] [--seeds 5]

Runs chains of growing length (doubling) until every catalogued 3S3L cluster
has been reached by some trial, for several seeds; prints the steps per chain
and the wall time on this machine.
"""
from __future__ import annotations

import argparse
import os
import time

from landscape.sampling.basin import hop
from landscape.settings import HoppingSettings
from landscape.storage.hdf5 import read_catalog, resolve_catalog


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chains", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    args = ap.parse_args()
    print(f"# basin hopping on 3S3L: steps until every catalogued cluster is visited; {args.chains} chains, "
          f"{args.workers} workers, default step size / temperature / swap / pull")
    print(f"{'catalogue':<14} {'seed':>4} {'clusters':>8} {'steps/chain':>11} {'last new step':>13} {'wall s':>8}")
    for name in ("lj12-6_jkr", "lj30-50_jkr"):
        catalog = read_catalog(resolve_catalog(name))
        entry = catalog.entries[(3, 3)]
        for seed in range(args.seeds):
            steps = 50
            start = time.perf_counter()
            while True:
                report = hop(entry, catalog.potential, catalog.settings,
                             HoppingSettings(steps=steps, chains=args.chains, seed=seed), workers=args.workers)
                if {k[0] for k in report.visited_known} == {c.index for c in entry.clusters} or steps > 20000:
                    break
                steps *= 2
            wall = time.perf_counter() - start
            print(f"{name:<14} {seed:>4} {len(entry.clusters):>8} {steps:>11} {report.last_new_step:>13} {wall:8.2f}")


if __name__ == "__main__":
    main()
