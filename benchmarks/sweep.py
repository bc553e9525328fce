"""A sweep locally and on a loopback Dask cluster of two workers: wall time, and what a grid costs on W workers.

    python benchmarks/sweep.py [--potentials 12,6 30,50] [--mixing jkr] [--ratios 1.0:2.0:11] [--nmax 6]

Runs `clusters sweep` twice on the same grid, into two fresh folders: with --workers 2 (local
processes), then with --scheduler pointing at a distributed.LocalCluster of two single-threaded
worker processes on 127.0.0.1.  Checks that the two sweep.csv are identical, and prints the wall
times, seconds per grid point per worker, and the projection for the default grid (88 points) on
W workers (points are independent: time ~ points x seconds per point / W, plus the table).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time


def sweep(folder, args, extra):
    argv = [sys.executable, "-m", "landscape.cli", "sweep", "--out", folder, "--potentials", *args.potentials,
            "--mixing", args.mixing, "--ratios", args.ratios, "--nmax", str(args.nmax), "--quiet", *extra]
    start = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--potentials", nargs="+", default=["12,6", "30,50"])
    ap.add_argument("--mixing", default="jkr")
    ap.add_argument("--ratios", default="1.0:2.0:11")
    ap.add_argument("--nmax", type=int, default=6)
    args = ap.parse_args()
    from distributed import LocalCluster

    from landscape.analysis.sweep import SweepGrid, parse_ratios
    points = len(SweepGrid(potentials=tuple(tuple(map(int, p.split(","))) for p in args.potentials),
                           mixings=tuple(args.mixing.split(",")), ratios=parse_ratios(args.ratios)).points())
    with tempfile.TemporaryDirectory() as tmp:
        local, remote = os.path.join(tmp, "local"), os.path.join(tmp, "dask")
        t_local = sweep(local, args, ["--workers", "2"])
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            t_dask = sweep(remote, args, ["--scheduler", cluster.scheduler_address])
        same = all(open(os.path.join(a, "sweep.csv")).read() == open(os.path.join(b, "sweep.csv")).read()
                   for a, b in [(local, remote)])
    per_point = t_local * 2 / points
    print(f"# sweep of {points} grid points ({' '.join(args.potentials)}, {args.mixing}, ratios {args.ratios}, "
          f"N <= {args.nmax}), 2 cores")
    print(f"{'run':<32} {'wall s':>8} {'s per point per worker':>23}")
    print(f"{'local, 2 worker processes':<32} {t_local:>8.1f} {t_local * 2 / points:>23.2f}")
    print(f"{'Dask loopback, 2 workers':<32} {t_dask:>8.1f} {t_dask * 2 / points:>23.2f}")
    print(f"Dask / local: {t_dask / t_local:.2f}; sweep.csv identical: {same}")
    print("projected for the default grid (88 points), from the local rate: "
          + ", ".join(f"W = {w}: {88 * per_point / w / 60:.1f} min" for w in (2, 8, 32, 128)))


if __name__ == "__main__":
    main()
