"""Graph-transformation rates over whole networks: cluster 1 to every other cluster.

    python benchmarks/rates.py [--catalog lj12-6_jkr] [--nmax 7] [--temperature 0.1]

For every composition with transition states up to --nmax: the first-passage times from
cluster 1 to each other cluster and back by graph transformation, their agreement with a
dense linear solve, and the worst detailed-balance error of the k_NSS pairs; wall time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.thermodynamics.rates import first_passage, first_passage_linear, members, network


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default="lj12-6_jkr")
    ap.add_argument("--nmax", type=int, default=7)
    ap.add_argument("--temperature", type=float, default=0.1)
    args = ap.parse_args()
    catalog = read_catalog(resolve_catalog(args.catalog))
    entries = [e for n in catalog.levels() if n <= args.nmax for e in catalog.at(n) if e.connect]
    print(f"# {args.catalog}, N <= {args.nmax}, T = {args.temperature}: cluster 1 <-> every other cluster")
    print(f"{'compositions':>12} {'pairs':>6} {'wall s':>7} {'max |GT/linear - 1|':>20} {'max |DB - 1|':>13}")
    t, pairs, dev, db = time.perf_counter(), 0, 0.0, 0.0
    for e in entries:
        net = network(e, catalog.potential, args.temperature)
        one = members(net, [1])
        for c in e.clusters[1:]:
            other = members(net, [c.index])
            forward, backward = first_passage(net, one, other), first_passage(net, other, one)
            pairs += 1
            if np.isfinite(forward.mfpt):
                dev = max(dev, abs(forward.mfpt / first_passage_linear(net, one, other) - 1))
                db = max(db, abs(forward.rate_nss * forward.p_source / (backward.rate_nss * backward.p_source) - 1))
    print(f"{len(entries):>12} {pairs:>6} {time.perf_counter() - t:>7.2f} {dev:>20.2e} {db:>13.2e}")


if __name__ == "__main__":
    main()
