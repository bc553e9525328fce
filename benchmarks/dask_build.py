"""A full build on local processes against the same build on a loopback Dask cluster of two workers.

    python benchmarks/dask_build.py [--nmax 7]

Both builds run from a warm numba cache; the Dask wall time includes connecting to the
scheduler but not starting the cluster; the first Dask run also loads the kernels into each
worker, the second shows the steady state.  The two files are compared cluster by cluster.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def main():
    from distributed import LocalCluster

    from landscape.storage.hdf5 import read_catalog
    from landscape.cli import main as clusters
    from landscape.parallel import use_scheduler

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nmax", type=int, default=7)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        warm = os.path.join(tmp, "warm.h5")
        clusters(["build", "--nmax", "4", "--out", warm, "--quiet"])
        local, remote = os.path.join(tmp, "local.h5"), os.path.join(tmp, "dask.h5")
        t = time.perf_counter()
        clusters(["build", "--nmax", str(args.nmax), "--workers", "2", "--out", local, "--quiet"])
        local_wall = time.perf_counter() - t
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            walls = []
            for _ in range(2):       # the first run also loads the kernels into each worker
                if os.path.exists(remote):
                    os.remove(remote)
                t = time.perf_counter()
                clusters(["build", "--nmax", str(args.nmax), "--scheduler", cluster.scheduler_address, "--out",
                          remote, "--quiet"])
                walls.append(time.perf_counter() - t)
            use_scheduler(None)
        dask_first, dask_wall = walls
        a, b = read_catalog(local), read_catalog(remote)
        same = all([c.certificate for c in a.entries[k].all_minima()] == [c.certificate for c in e.all_minima()]
                   and np.allclose([c.energy for c in a.entries[k].all_minima()], [c.energy for c in e.all_minima()],
                                   atol=1e-12, rtol=0) for k, e in b.entries.items())
    print(f"# build N <= {args.nmax}, LJ(12,6) jkr, {os.cpu_count()} cores")
    print(f"{'backend':<32} {'wall s':>7}")
    print(f"{'local, 2 worker processes':<32} {local_wall:7.2f}")
    print(f"{'Dask LocalCluster, first run':<32} {dask_first:7.2f}")
    print(f"{'Dask LocalCluster, 2 workers':<32} {dask_wall:7.2f}")
    print(f"ratio dask/local {dask_wall / local_wall:.2f}; identical catalogues: {same}")


if __name__ == "__main__":
    main()
