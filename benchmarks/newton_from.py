"""Where L-BFGS hands over to Newton: the catalogue's minimiser (1e-6) against the check's trials (1e-2).

    python benchmarks/newton_from.py [--runs 3000] [--n 8] [--compositions 4S4L,2S6L,6S2L]

For each shipped catalogue and composition of size n, the two kinds of start the
completeness check minimises: its basin-hopping moves (a catalogued minimum, every
coordinate displaced by a Gaussian of the chains' step size) and its random quenches
(uniform in the box at the check's packing), both with the basin hopping's centroid pull.
Each start is quenched with L-BFGS handing over to Newton at max|grad| < 1e-6 and at
< newton_from (default SurveySettings.newton_from), both to the catalogue's gradient
tolerance.  Printed: how many starts end at a different energy (|dU| > 1e-7: another
minimum, or one of the two runs not converged), the share converged each way, and the
time of the second over the first (the best of three alternating runs).
"""
from __future__ import annotations

import argparse
import glob
import os
import time

import numpy as np

from landscape.optimisation.batch_minimize import quench_batch
from landscape.storage.hdf5 import read_catalog
from landscape.sampling.quench import box_side
from landscape.settings import HoppingSettings, MinimiserSettings, SurveySettings

CATALOGS = os.path.join(os.path.dirname(__file__), "..", "catalogs")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3000)
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--compositions", default="4S4L,2S6L,6S2L")
    ap.add_argument("--newton-from", type=float, default=SurveySettings.newton_from)
    args = ap.parse_args()
    hopping, survey = HoppingSettings(), SurveySettings()
    print(f"# L-BFGS handing over to Newton at 1e-6 (catalogue) and {args.newton_from:g} (check), "
          f"{args.runs} starts each, N = {args.n}")
    print(f"{'catalogue':22s} {'comp':5s} {'starts':6s} {'different end':>14s} {'converged 1e-6':>15s} "
          f"{'converged ' + format(args.newton_from, 'g'):>15s} {'time ratio':>11s}")
    for path in sorted(glob.glob(os.path.join(CATALOGS, "*.h5"))):
        catalog = read_catalog(path)
        tables, m = catalog.potential.tables(), catalog.settings.minimiser
        rng = np.random.default_rng(1)
        for entry in catalog.at(args.n):
            if entry.name not in args.compositions.split(","):
                continue
            minima = entry.all_minima()
            species = np.asarray(minima[0].species, dtype=np.int64)
            x = np.array([np.ravel(c.positions) for c in minima])
            moves = x[rng.integers(0, len(x), args.runs)] + rng.normal(0.0, hopping.step_size, (args.runs, x.shape[1]))
            side = box_side(species, catalog.potential, survey.packing)
            boxes = rng.uniform(0.0, side, (args.runs, x.shape[1]))
            for kind, starts in (("hop", moves), ("random", boxes)):
                best, ends = {}, {}
                for newton_from in (MinimiserSettings.newton_from, args.newton_from):   # load the kernels
                    quench_batch(starts[:2], species, *tables, m.gradient_tol, m.max_iterations, m.max_step,
                                 hopping.pull, newton_from)
                for _ in range(3):
                    for newton_from in (MinimiserSettings.newton_from, args.newton_from):
                        t = time.perf_counter()
                        _, u, g, _ = quench_batch(starts, species, *tables, m.gradient_tol, m.max_iterations,
                                                  m.max_step, hopping.pull, newton_from)
                        best[newton_from] = min(best.get(newton_from, np.inf), time.perf_counter() - t)
                        ends[newton_from] = (u, g < m.gradient_tol)
                (u6, c6), (u2, c2) = ends[MinimiserSettings.newton_from], ends[args.newton_from]
                different = int(np.count_nonzero(np.abs(u6 - u2) > 1e-7))
                ratio = best[args.newton_from] / best[MinimiserSettings.newton_from]
                print(f"{os.path.basename(path):22s} {entry.name:5s} {kind:6s} {different:8d} / {args.runs:<5d}"
                      f"{c6.mean():15.4f} {c2.mean():15.4f} {ratio:11.2f}", flush=True)


if __name__ == "__main__":
    main()
