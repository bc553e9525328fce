"""Every speed figure where a user waits, each beside its baseline, in one run.

    python benchmarks/speed.py [--eleven] [--skip build,writes,quench,scaling]

Runs in turn, each in a process of its own, and prints their tables:
  build.py     the first `clusters build` (N <= 7) with an empty private numba cache, against
               the same build warm, and the first `clusters connect` of it against connect warm;
  writes.py    each small write (sample, completeness record, transition states) against the
               whole read-and-rewrite every write cost before, by catalogue size, and the whole
               `clusters sample --runs 10` command;
  quench.py    the classified sample's marginal rate per core against pele's bare quench at
               pele's default tolerance (rms gradient 1e-4) and at 1e-6 (pele if importable);
  scaling.py   every size to N = 10 grown and checked, wall time and peak memory per size
               (--eleven: to N = 11, about 15 minutes on 2 cores);
then a summary: cold / warm, write / whole rewrite, sample / pele, N <= 10 (or 11) in all.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def run(script: str, *args: str) -> str:
    start = time.perf_counter()
    out = subprocess.run([sys.executable, os.path.join(HERE, script), *args], check=True,
                         capture_output=True, text=True).stdout
    print(f"## {script} {' '.join(args)}  ({time.perf_counter() - start:.0f} s)\n{out}", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eleven", action="store_true", help="scaling to N = 11 (about 15 minutes on 2 cores)")
    ap.add_argument("--skip", default="", help="comma list of parts to leave out")
    args = ap.parse_args()
    skip = set(filter(None, args.skip.split(",")))
    summary = []
    if "build" not in skip:
        out = run("build.py")
        ratio = re.search(r"^first build / warm build: .*$", out, re.M)      # per round, and their median
        if ratio:
            summary.append(ratio.group(0))
        connects = [float(m.group(1)) for m in re.finditer(r"^connect (?:first|warm)\s+([\d.]+)", out, re.M)]
        if len(connects) == 2:
            summary.append(f"first connect / warm connect: {connects[0]:.1f} s / {connects[1]:.1f} s = "
                           f"{connects[0] / connects[1]:.1f}x")
    if "writes" not in skip:
        out = run("writes.py")
        for m in re.finditer(r"^\s*(\S+\.h5)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", out, re.M):
            small = [float(m.group(k)) for k in (4, 5, 6)]
            summary.append(f"{m.group(1)} ({m.group(2)} MB): a small write {min(small):.3f}-{max(small):.3f} s "
                           f"against the whole rewrite {m.group(3)} s; `clusters sample --runs 10` {m.group(7)} s")
    if "quench" not in skip:
        out = run("quench.py")
        for m in re.finditer(r"^(\S+)\s+ratio marginal sample/pele at (\S+) \(1 core\)\s+([\d.]+)", out, re.M):
            summary.append(f"{m.group(1)}: classified sample (marginal) / pele's bare quench at tol {m.group(2)}: "
                           f"{m.group(3)}")
        if "pele not available" in out:
            summary.append("pele not importable: no comparison (pip install pele)")
    if "scaling" not in skip:
        out = run("scaling.py", *(["--nmax", "11"] if args.eleven else ["--ten"]))
        rows = [m.groups() for m in re.finditer(r"^\s+(\d+)\s+\d+\s+(\d+)\s+\d+\s+\d+\s+\d+\s+([\d.]+)\s+([\d.]+)"
                                                r"\s+[\d.]+\s+\d+\s+[\d.]+\s+([\d.]+)", out, re.M)]
        if rows:
            total = sum(float(g) + float(c) for _, _, g, c, _ in rows)
            n, clusters, *_, peak = rows[-1]
            summary.append(f"every size to N = {n} grown and checked: {total:.0f} s in all, {clusters} clusters at "
                           f"N = {n}, peak {float(peak):.0f} MB")
    print("## summary")
    for line in summary:
        print(line)


if __name__ == "__main__":
    main()
