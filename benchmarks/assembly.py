"""Protocol 2 predicted by the assembly chain (landscape.sampling.assembly) against protocol 2 run.

    python benchmarks/assembly.py [--catalogs lj12-6_jkr,lj30-50_jkr] [--composition 3S3L]
                                  [--orders LLLSSS,SSSLLL,LSLSLS,random] [--t0 0.2] [--runs 2000]
                                  [--chain-runs 2000] [--workers 2] [--timing]

For each shipped catalogue and order: the chain's prediction (--chain-runs insertions per insertion step, seed 1) and a
protocol-2 sample of --runs runs (seed 0) made now with the same settings; their total
variation beside the 95 % quantile of the total variation that sampling alone gives (a
multinomial draw of the sample's size against the chain's bootstrap redraws: Assembly.noise), the fragmented shares, and then, insertion by
insertion, the chain's states against the protocol's own runs stopped there (check_levels):
the first insertion whose states differ beyond noise is the step the model gets wrong, and
the states listed are where.  --timing: the chain for every composition N <= 7 of the first
catalogue (random order) on --workers processes, wall time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from landscape.model.composition import composition_name, parse_composition
from landscape.sampling.assembly import RUNS, check_levels, predict_insertion
from landscape.sampling.protocols import sample_protocol
from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.settings import InsertionSettings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalogs", default="lj12-6_jkr,lj30-50_jkr")
    ap.add_argument("--composition", default="3S3L")
    ap.add_argument("--orders", default="LLLSSS,SSSLLL,LSLSLS,random")
    ap.add_argument("--t0", type=float, default=0.2)
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--chain-runs", type=int, default=RUNS)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timing", action="store_true")
    args = ap.parse_args()
    key = parse_composition(args.composition)
    for name in args.catalogs.split(","):
        catalog = read_catalog(shipped_catalogs()[name], lazy=True)
        entry = catalog.entries[key]
        print(f"# {name} {args.composition}, t0 = {args.t0}, chain {args.chain_runs} runs per insertion, "
              f"protocol {args.runs} runs")
        print(f"{'order':>8} {'chain s':>8} {'protocol s':>10} {'TV':>6} {'noise95':>7} {'frag chain':>10} "
              f"{'frag protocol':>13}  first level beyond noise")
        for order in args.orders.split(","):
            settings = InsertionSettings(order=order, t0=args.t0)
            start = time.perf_counter()
            chain = predict_insertion(catalog, key, settings, runs=args.chain_runs, seed=1, workers=args.workers)
            t_chain = time.perf_counter() - start
            start = time.perf_counter()
            sample = sample_protocol(entry, catalog.potential, catalog.settings, settings, args.runs, 0, "check",
                                     args.workers)
            t_protocol = time.perf_counter() - start
            tv = 0.5 * float(np.abs(sample.probability - chain.probability).sum())
            noise = chain.noise(sample.classified)
            levels = check_levels(catalog, chain, settings, runs=1000, seed=2)
            off = next((lv for lv in levels if lv.total_variation > lv.noise), None)
            where = "none" if off is None else (
                f"after insertion {off.insertion}: TV {off.total_variation:.3f} (noise {off.noise:.3f}); "
                + "; ".join(f"{s} {p:.3f} vs {m:.3f}" for s, p, m in off.states[:3]))
            print(f"{order:>8} {t_chain:8.1f} {t_protocol:10.1f} {tv:6.3f} {noise:7.3f} {chain.fragmented:10.3f} "
                  f"{sample.n_fragmented / sample.runs:13.3f}  {where}")
    if args.timing:
        name = args.catalogs.split(",")[0]
        catalog = read_catalog(shipped_catalogs()[name], lazy=True)
        keys = sorted((k for k in catalog.entries if 2 <= sum(k) <= 7), key=lambda k: (sum(k), -k[0]))
        start = time.perf_counter()
        for k in keys:
            predict_insertion(catalog, k, InsertionSettings(t0=args.t0), runs=args.chain_runs, seed=1,
                              workers=args.workers)
        print(f"# {name}: the chain (random order) for all {len(keys)} compositions N <= 7 "
              f"({', '.join(composition_name(*k) for k in keys[:2])}, ...): {time.perf_counter() - start:.1f} s "
              f"on {args.workers} workers")


if __name__ == "__main__":
    main()
