"""The graph-side certificate of a shipped catalogue, timed: every composition up to --nmax.

    python benchmarks/certify.py [--catalog catalogs/lj12-6_jkr.h5] [--nmax 7] [--workers K]

Runs `clusters certify` on a copy of the catalogue (the shipped file is not changed) for each
N from 2 to nmax, and prints per N the wall time, the candidates, what they relaxed to and how
many catalogued clusters were reached from their own graph, with the totals; then, for the
all-L composition (the monodisperse case), how the Laman graphs fare: planar, drawn, relaxed
to a catalogued cluster with their own graph.  With --project
it also times the enumeration of N + 1 alone and projects the realisation from the N row.
"""
from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

from landscape.cli import main
from landscape.parallel import default_workers
from landscape.storage.hdf5 import read_catalog


def main_():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default=os.path.join(os.path.dirname(__file__), "..", "catalogs", "lj12-6_jkr.h5"))
    ap.add_argument("--nmax", type=int, default=7)
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--project", action="store_true", help="time the enumeration of nmax + 1 and project its run")
    args = ap.parse_args()
    rows, laman = [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "c.h5")
        shutil.copy(args.catalog, path)
        for n in range(2, args.nmax + 1):
            start = time.perf_counter()
            assert main(["certify", path, "--n", str(n), "--workers", str(args.workers), "--quiet"]) == 0
            wall = time.perf_counter() - start
            level = read_catalog(path).at(n)
            recs = [e.graph_certificate for e in level]
            alone = [e.graph_certificate for e in level if e.n_s == 0]
            if alone:
                r = alone[0]
                laman.append((n, r["graphs_laman_connected"], r["graphs_laman"],
                              r["graphs_laman"] - r["laman_outcome_not_drawn"], r["laman_outcome_catalogued"]))
            rows.append((n, wall, sum(r["graphs_planar"] for r in recs), sum(r["outcome_catalogued"] for r in recs),
                         sum(r["outcome_new"] for r in recs), sum(r["outcome_other_graph"] for r in recs),
                         sum(r["outcome_not_ms"] for r in recs), sum(r["outcome_not_drawn"] for r in recs),
                         sum(r["clusters"] for r in recs), sum(r["clusters_among_candidates"] for r in recs),
                         sum(r["clusters_reached"] for r in recs), sum(r["new_minima"] for r in recs)))
    name = os.path.basename(args.catalog)
    print(f"\n# clusters certify {name}, N = 2..{args.nmax}, {args.workers} workers, {os.cpu_count()} cores")
    head = ("N", "wall s", "candidates", "catalogued", "new", "other", "not_ms", "not_drawn", "clusters",
            "graph_cand", "reached", "added")
    print("  ".join(f"{h:>10}" for h in head))
    for r in rows:
        print("  ".join(f"{v:>10.1f}" if isinstance(v, float) else f"{v:>10}" for v in r))
    total = [sum(r[k] for r in rows) for k in range(1, len(head))]
    print("  ".join([f"{'all':>10}", f"{total[0]:>10.1f}"] + [f"{v:>10}" for v in total[1:]]))
    print("\n# the all-L composition (one species: the monodisperse case): minimally rigid (Laman) graphs")
    print(f"{'N':>3} {'Laman (A227117)':>16} {'planar':>7} {'drawn':>6} {'to own-graph cluster':>21}")
    for n, total, planar, drawn, own in laman:
        print(f"{n:>3} {total:>16} {planar:>7} {drawn:>6} {own:>21}")
    if args.project:
        from enumerate.contact_graphs import candidate_sets
        cat = read_catalog(args.catalog)
        start = time.perf_counter()
        sets = candidate_sets(cat.potential, args.nmax + 1)
        enum = time.perf_counter() - start
        count = sum(len(s.candidates) for s in sets)
        per = rows[-1][1] / max(rows[-1][2], 1)
        print(f"\n# N = {args.nmax + 1}: {count} candidates enumerated in {enum:.0f} s; at the N = {args.nmax} rate "
              f"({per * 1000:.1f} ms per candidate, {args.workers} workers) the realisation takes about "
              f"{count * per / 60:.0f} min")


if __name__ == "__main__":
    main_()
