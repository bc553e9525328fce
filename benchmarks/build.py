"""Time a full all-composition catalogue build, cold (empty numba cache) and warm; then the first connect.

    python benchmarks/build.py [--nmax 7] [--potential 12,6] [--mixing jkr] [--workers K] [--no-connect] [--repeat 3]

The cold build (an emptied private numba cache folder) and two warm ones, --repeat rounds:
the ratio of each round's cold build to its faster warm one, and their median.

The growth alone (--no-complete); with --nmax 8 or more also the default build,
which checks each size (basin hopping, random quenches, the neighbourhood survey) before the next grows:
once to compile the check's kernels, then warm.

Then `clusters connect` of the built file twice, each on a fresh copy: first (its own kernels
compiling, the build's cached, as for a user whose second command it is), then warm.
Prints wall time, minimisations and candidates per second, and peak memory.
"""
from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from landscape.storage.hdf5 import read_catalog


def run_build(potential: str, mixing: str, workers: int, out: str, cache: str, nmax: int = 7,
              complete: bool = False) -> tuple[float, int]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    cmd = [sys.executable, "-m", "landscape.cli", "build", "--potential", potential, "--mixing", mixing,
           "--workers", str(workers), "--out", out, "--quiet", "--nmax", str(nmax),
           "--complete" if complete else "--no-complete"]
    if os.path.exists(out):
        os.remove(out)
    start = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return wall, peak_kb


def run_connect(built: str, workers: int, cache: str) -> float:
    """Wall time of `clusters connect` on a fresh copy of the built file."""
    copy = built.replace(".h5", "-connect.h5")
    shutil.copy(built, copy)
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "landscape.cli", "connect", copy, "--workers", str(workers), "--quiet"],
                   env=env, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    os.remove(copy)
    return wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--potential", default="12,6")
    ap.add_argument("--mixing", default="jkr")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--nmax", type=int, default=7)
    ap.add_argument("--no-connect", action="store_true", help="leave out the first connect")
    ap.add_argument("--repeat", type=int, default=3,
                    help="rounds of (cold, warm, warm), each from an emptied cache folder (default 3): this "
                         "machine's speed drifts between runs, so the ratio is given per round and as the median")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bench.h5")
        cache = os.path.join(tmp, "numba-cache")
        rows = []
        ratios = []
        runs = []
        for r in range(args.repeat):
            suffix = f", round {r + 1}" if args.repeat > 1 else ""
            runs += [(f"cold (compiling){suffix}", False, r > 0), ("warm", False, False), ("warm", False, False)]
        if args.nmax >= 8:
            # the check's kernels (basin hopping's steps, the look-up) are not compiled by a growth
            runs += [("check's kernels compiling", True, False), ("warm, with the check", True, False)]
        for label, complete, empty_cache in runs:
            if empty_cache:
                shutil.rmtree(cache, ignore_errors=True)
            wall, peak = run_build(args.potential, args.mixing, args.workers, out, cache, args.nmax, complete)
            catalog = read_catalog(out)
            mins = sum(e.stats["minimisations"] for e in catalog.entries.values())
            cands = sum(e.stats["candidates"] for e in catalog.entries.values())
            rows.append((label, wall, mins, mins / wall, cands / wall, peak / 1024))
        for r in range(args.repeat):
            cold, warm_a, warm_b = (row[1] for row in rows[3 * r:3 * r + 3])
            ratios.append(cold / min(warm_a, warm_b))
        connects = [] if args.no_connect else [run_connect(out, args.workers, cache) for _ in range(2)]
    print(f"# full build N <= {args.nmax}, all compositions, LJ({args.potential}) {args.mixing}, "
          f"{args.workers} workers, {os.cpu_count()} cores; wall time includes interpreter start")
    print(f"{'run':<27} {'wall s':>8} {'minimisations':>14} {'min/s':>9} {'cand/s':>9} {'peak MiB':>9}")
    for label, wall, mins, mps, cps, mem in rows:
        print(f"{label:<27} {wall:8.2f} {mins:14d} {mps:9.0f} {cps:9.0f} {mem:9.0f}")
    print("first build / warm build: " + ", ".join(f"{x:.2f}x" for x in ratios)
          + (f" (median {statistics.median(ratios):.2f}x)" if len(ratios) > 1 else ""))
    for label, wall in zip(("connect first", "connect warm"), connects):
        print(f"{label:<27} {wall:8.2f}")
    if connects:
        print(f"first connect / warm connect: {connects[0] / connects[1]:.2f}x")


if __name__ == "__main__":
    main()
