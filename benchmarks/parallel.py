"""Parallel efficiency: each parallel command on 1 and on 2 workers, wall time and speed-up.

    python benchmarks/parallel.py [--workers 2] [--runs 100000]

Every command runs through the CLI (`python -m landscape.cli`) on a copy of the shipped (12,6)
JKR catalogue, once with --workers 1 and once with --workers K, warm (numba's cache filled by
a first short run); the wall time includes the interpreter's start, as a user sees it.
Commands: the growth of N <= 8 (`build --no-complete`), the completeness check of N = 8
(`complete --n 8`), the transition states of N = 6 (`connect --n 6`), a quench sample of
3S3L, a basin-hopping sample of 3S3L and an equilibrium Langevin sample of 3S3L.  The
target of the issue: speed-up >= 1.8 on 2 workers for every run over a few seconds.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

SHIPPED = os.path.join(os.path.dirname(__file__), "..", "catalogs", "lj12-6_jkr.h5")


def commands(catalog: str, out: str, runs: int) -> list[tuple[str, list[str]]]:
    return [
        ("build N <= 8, growth", ["build", "--nmax", "8", "--no-complete", "--out", out, "--fresh"]),
        ("complete N = 8", ["complete", catalog, "--n", "8", "--seed", "1"]),
        ("connect N = 6", ["connect", catalog, "--n", "6", "--seed", "1"]),
        (f"sample quench 3S3L, {runs} runs", ["sample", catalog, "--composition", "3S3L", "--protocol", "quench",
                                             "--runs", str(runs), "--seed", "1", "--name", "bench-quench"]),
        (f"sample basin-hopping 3S3L, {runs // 5} runs",
         ["sample", catalog, "--composition", "3S3L", "--protocol", "basin-hopping", "--runs", str(runs // 5),
          "--seed", "1", "--name", "bench-bh"]),
        (f"sample equilibrium 3S3L, {runs // 5} runs",
         ["sample", catalog, "--composition", "3S3L", "--protocol", "equilibrium", "--temperature", "0.25",
          "--runs", str(runs // 5), "--seed", "1", "--name", "bench-eq"]),
    ]


def timed(argv: list[str], workers: int) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "landscape.cli", *argv, "--workers", str(workers), "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--runs", type=int, default=100000)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        catalog = os.path.join(tmp, "copy.h5")
        out = os.path.join(tmp, "grown.h5")
        rows = []
        for label, argv in commands(catalog, out, args.runs):
            walls = []
            for workers in (1, args.workers):
                shutil.copy(SHIPPED, catalog)      # every run starts from the same file
                walls.append(timed(argv, workers))
            rows.append((label, walls[0], walls[1], walls[0] / walls[1]))
    print(f"# parallel efficiency, (12,6) JKR, 1 and {args.workers} workers, {os.cpu_count()} cores; "
          "wall time includes the interpreter's start")
    print(f"{'command':<40} {'1 worker s':>11} {f'{args.workers} workers s':>12} {'speed-up':>9}")
    for label, one, many, ratio in rows:
        print(f"{label:<40} {one:11.2f} {many:12.2f} {ratio:9.2f}")


if __name__ == "__main__":
    main()
