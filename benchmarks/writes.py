"""What a write costs against the size of the catalogue it goes into.

    python benchmarks/writes.py [--repeat 3]

For copies of shipped catalogues (and of the largest one made bigger by a stored sample of
many unknown minima in one N = 9 composition, so that the size axis reaches tens of MB), each
of the three small writes every user makes, through storage.updates.update_catalog (lock,
re-read, merge, atomic write):
  sample   a 10-run sample of 3S3L,
  record   a completeness record of 3S3L,
  ts       the transition states of 3S3L stored again,
against the whole-file read and rewrite each of them cost before writes became incremental
(`full`: read every composition, write every composition).  Then the fixed cost of the
command a user runs, `clusters sample FILE --composition 3S3L --runs 10 --protocol quench`,
as wall time of the whole process (start-up, imports, read, 10 quenches, write).
Best of --repeat, seconds.
"""
from __future__ import annotations

import argparse
import copy
import os
import shutil
import subprocess
import sys
import tempfile
import time
from types import SimpleNamespace

import numpy as np

from landscape.model.records import Sample
from landscape.storage.hdf5 import read_catalog, shipped_catalogs, write_catalog
from landscape.storage.updates import merge_completeness, merge_samples, merge_transition_states, update_catalog

KEY = (3, 3)


def enlarged(source: str, out: str, unknown: int) -> str:
    """A copy of `source` with a sample of `unknown` stored unknown minima in its largest N = 9
    composition (written whole, so it starts compacted)."""
    catalog = read_catalog(source)
    key = max((k for k in catalog.entries if sum(k) == 9), key=lambda k: len(catalog.entries[k].clusters))
    entry = catalog.entries[key]
    rng = np.random.default_rng(0)
    K = len(entry.clusters)
    entry.samples["benchmark-bulk"] = Sample(
        name="benchmark-bulk", protocol="quench", parameters={}, seed=0, runs=unknown,
        counts=np.zeros(K, dtype=np.int64), n_unstable=0, n_fragmented=0, n_unknown=unknown,
        unknown_positions=rng.normal(size=(unknown, 9, 2)), unknown_certificates=["0" * 16] * unknown)
    catalog.entries = dict(catalog.entries)
    write_catalog(catalog, out)
    return out


def one_write(path: str, kind: str, i: int) -> None:
    computed = read_catalog(path, lazy=True)
    entry = computed.entries[KEY]
    if kind == "sample":
        sample = copy.copy(next(iter(entry.samples.values())))
        sample.name = f"benchmark-{i}"
        merge = merge_samples(path, KEY, {sample.name: sample}, [c.certificate for c in entry.clusters])
    elif kind == "record":
        record = dict(entry.completeness, benchmark_write=i)
        merge = merge_completeness(path, [SimpleNamespace(key=KEY, record=record, new_minima=[])])
    else:
        result = SimpleNamespace(key=KEY, searched=[c.certificate for c in entry.all_minima()], new_minima=[],
                                 transition_states=entry.transition_states, record=dict(entry.connect))
        merge = merge_transition_states(path, [result])
    update_catalog(path, merge, computed)


def full(path: str) -> None:
    catalog = read_catalog(path)
    catalog.entries = dict(catalog.entries)     # a plain dict: every composition written again
    write_catalog(catalog, path)


def best(fn, repeat: int) -> float:
    times = []
    for i in range(repeat):
        start = time.perf_counter()
        fn(i)
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--unknown", type=int, default=300_000,
                    help="unknown minima in the enlarged file's bulk sample (300,000: about 43 MB more)")
    args = ap.parse_args()
    shipped = shipped_catalogs()
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for name in ("lj30-50_jkr", "lj12-6_jkr"):
            files.append(shutil.copy(shipped[name], os.path.join(tmp, name + ".h5")))
        files.append(enlarged(shipped["lj12-6_jkr"], os.path.join(tmp, "lj12-6_jkr_enlarged.h5"), args.unknown))
        print(f"{'file':>24} {'MB':>6} {'full':>7} {'sample':>7} {'record':>7} {'ts':>7} {'command':>8}")
        for path in files:
            full(path)       # current format, compacted: the state after any earlier whole write
            size = os.path.getsize(path) / 1e6
            t_full = best(lambda i: full(path), args.repeat)
            t = {kind: best(lambda i: one_write(path, kind, i + 100 * k), args.repeat)
                 for k, kind in enumerate(("sample", "record", "ts"))}
            cmd = [sys.executable, "-m", "landscape.cli", "sample", path, "--composition", "3S3L", "--runs", "10",
                   "--protocol", "quench", "--quiet"]

            def command(i):
                subprocess.run(cmd + ["--name", f"benchmark-cmd-{i}"], check=True, stdout=subprocess.DEVNULL)
            t_cmd = best(command, args.repeat)
            print(f"{os.path.basename(path):>24} {size:6.1f} {t_full:7.3f} {t['sample']:7.3f} {t['record']:7.3f} "
                  f"{t['ts']:7.3f} {t_cmd:8.2f}")
        print("full: read and rewrite every composition (each write's cost before incremental writes); "
              "sample/record/ts: one update_catalog; command: the whole `clusters sample --runs 10` process")


if __name__ == "__main__":
    main()
