"""Rerun the concurrent-writer and signal cases of the robustness report and print what happened.

    python benchmarks/robustness.py [--repeat 3]

Each case works on a fresh N <= 4 (12,6) catalogue in a temporary folder and counts: lost
updates (a result a command reported as stored that the file does not hold), orphaned
workers (alive after their parent died), leftover temporary files, tracebacks, and whether
the old file survived an interrupted write.  Linux only (/proc, signals).
"""
from __future__ import annotations

import argparse
import hashlib
import os
import signal
import subprocess
import sys
import tempfile
import time

from landscape.catalog import read_catalog

CLI = [sys.executable, "-m", "landscape.cli"]


def sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except OSError:
        return []


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return False


def start(argv):
    return subprocess.Popen(CLI + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def fresh_catalog(folder, nmax=4, name="c.h5"):
    path = os.path.join(folder, name)
    subprocess.run(CLI + ["build", "--nmax", str(nmax), "--out", path, "--quiet", "--workers", "1"], check=True,
                   stdout=subprocess.DEVNULL)
    return path


def debris(folder):
    return [n for n in os.listdir(folder) if n.endswith(".tmp")]


def concurrent(folder, jobs, check):
    """Start every job at once; check(results) -> number of lost updates."""
    running = [start(j) for j in jobs]
    results = [(p.wait(timeout=600), p.stdout.read(), p.stderr.read()) for p in running]
    tracebacks = sum("Traceback" in err for _, _, err in results)
    return check(results), 0, len(debris(folder)), tracebacks


def sample_job(path, name, runs=3000):
    return ["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", str(runs), "--name", name,
            "--workers", "1"]


def case_two_samplers(folder):
    path = fresh_catalog(folder)
    def check(results):
        have = read_catalog(path).entries[(2, 2)].samples
        return sum(code == 0 and name not in have for (code, _, _), name in zip(results, ("a", "b")))
    return concurrent(folder, [sample_job(path, "a"), sample_job(path, "b")], check)


def case_same_name(folder):
    path = fresh_catalog(folder)
    def check(results):
        stored = sum(code == 0 for code, _, _ in results)
        kept = sum("kept in" in err or "already has a sample" in err for _, _, err in results)
        return 0 if stored == 1 and kept == 1 else 1
    return concurrent(folder, [sample_job(path, "a"), sample_job(path, "a")], check)


def case_sample_beside_complete(folder):
    path = fresh_catalog(folder)
    def check(results):
        c = read_catalog(path)
        lost = int(results[0][0] == 0 and "a" not in c.entries[(2, 2)].samples)
        return lost + int(results[1][0] == 0 and not c.entries[(2, 2)].completeness)
    return concurrent(folder, [sample_job(path, "a"), ["complete", path, "--n", "4", "--steps", "300",
                                                         "--workers", "1"]], check)


def case_sample_beside_build(folder):
    path = fresh_catalog(folder, nmax=3)
    def check(results):
        c = read_catalog(path)
        return int(results[0][0] == 0 and "a" not in c.entries[(1, 1)].samples) + \
            int(results[1][0] == 0 and (3, 2) not in c.entries)
    job = ["sample", path, "--protocol", "quench", "--composition", "1S1L", "--runs", "3000", "--name", "a",
           "--workers", "1"]
    return concurrent(folder, [job, ["build", "--nmax", "5", "--out", path, "--quiet", "--workers", "1"]], check)


def case_two_builds_one_out(folder):
    path = os.path.join(folder, "d.h5")
    def check(results):
        c = read_catalog(path)
        wrote = [code == 0 and "wrote" in out for code, out, _ in results]
        said_conflict = sum("kept in" in err or "other parameters" in err for _, _, err in results)
        return 0 if sum(wrote) == 1 and said_conflict == 1 and c.potential.m in (12, 30) else 1
    return concurrent(folder, [["build", "--nmax", "5", "--out", path, "--quiet", "--workers", "1"],
                               ["build", "--nmax", "5", "--potential", "30,50", "--out", path, "--quiet",
                                "--workers", "1"]], check)


def case_signal(folder, command, how):
    path = fresh_catalog(folder)
    before = sha(path)
    argv = {"build": ["build", "--nmax", "7", "--out", path, "--quiet", "--workers", "2"],
            "complete": ["complete", path, "--steps", "20000", "--chains", "4", "--workers", "2"],
            "sample": ["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "200000",
                       "--name", "s", "--workers", "2"]}[command]
    p = start(argv)
    deadline = time.time() + 60
    while time.time() < deadline and len(children(p.pid)) < 2:
        time.sleep(0.02)
    workers = children(p.pid)
    os.kill(p.pid, how)
    p.wait(timeout=60)
    err = p.stderr.read()
    time.sleep(1.0)
    orphans = sum(alive(w) for w in workers)
    for w in workers:
        if alive(w):
            os.kill(w, signal.SIGKILL)
    damaged = int(sha(path) != before)
    return damaged, orphans, len(debris(folder)), int("Traceback" in err or "Exception ignored" in err)


CASES = [("two samplers, different names", case_two_samplers),
         ("two samplers, same name", case_same_name),
         ("sample beside complete", case_sample_beside_complete),
         ("sample beside a build adding N = 4, 5", case_sample_beside_build),
         ("two builds of other potentials, one --out", case_two_builds_one_out)]
CASES += [(f"{sig.name} of a parallel {cmd}", lambda folder, cmd=cmd, sig=sig: case_signal(folder, cmd, sig))
          for cmd in ("build", "complete", "sample") for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGINT)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"# {args.repeat} runs per case; lost = lost updates (concurrent cases) or a changed old file "
          "(signal cases)")
    print(f"{'case':<44} {'runs':>4} {'lost':>5} {'orphans':>7} {'tmp left':>8} {'tracebacks':>10}")
    for label, case in CASES:
        totals = [0, 0, 0, 0]
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as folder:
                for k, v in enumerate(case(folder)):
                    totals[k] += v
        print(f"{label:<44} {args.repeat:>4} {totals[0]:>5} {totals[1]:>7} {totals[2]:>8} {totals[3]:>10}")


if __name__ == "__main__":
    main()
