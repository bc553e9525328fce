"""The minimiser's inner costs: one energy + gradient call, and quench_batch with the pull.

    python benchmarks/energy.py [--potential 12,6]

For 3S3L, 3S4L and 4S4L of LJ(m,n) JKR: ns per energy_gradient call at 200 quenched
minima (called from a numba loop, as the minimiser calls it), and quenches per second
of quench_batch over 4000 uniform random starts in a box of side 4 sigma_LL with the
centroid pull 0.02 (the basin-hopping and quench-survey quench), one core, best of three.
Run it with PYTHONPATH pointing at another checkout to compare two versions side by side.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from landscape.potentials.energy import energy_gradient
from landscape.optimisation.batch_minimize import quench_batch
from landscape.potentials.pair import Potential, parse_exponents
from landscape.settings import MinimiserSettings


@njit
def _energy_calls(xs, species, sigma, eps, r_cut, m, n, reps):
    g = np.empty(xs.shape[1])
    total = 0.0
    for _ in range(reps):
        for k in range(xs.shape[0]):
            total += energy_gradient(xs[k], species, sigma, eps, r_cut, m, n, g)
    return total


def best_of_three(f):
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--potential", default="12,6")
    args = ap.parse_args()
    m, n = parse_exponents(args.potential)
    potential = Potential(m=m, n=n)
    tables = potential.tables()
    ms = MinimiserSettings()
    print(f"# minimiser inner costs, {potential.name()}, 1 core")
    print(f"{'composition':12s} {'energy_gradient ns':>19s} {'quench_batch per s':>19s}")
    for n_s, n_l in [(3, 3), (3, 4), (4, 4)]:
        species = np.array([0] * n_s + [1] * n_l, dtype=np.int64)
        starts = np.random.default_rng(0).uniform(0.0, 4.0, (4000, 2 * species.size))

        def quench():
            return quench_batch(starts, species, *tables, ms.gradient_tol, ms.max_iterations, ms.max_step, 0.02,
                                ms.newton_from)

        minima = quench_batch(starts[:200], species, *tables, ms.gradient_tol, ms.max_iterations, ms.max_step,
                              0.02, ms.newton_from)[0]
        _energy_calls(minima, species, *tables, 1)
        t_energy = best_of_three(lambda: _energy_calls(minima, species, *tables, 500))
        t_quench = best_of_three(quench)
        print(f"{n_s}S{n_l}L{'':8s} {t_energy / (500 * len(minima)) * 1e9:19.0f} {len(starts) / t_quench:19.0f}")


if __name__ == "__main__":
    main()
