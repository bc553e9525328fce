"""Rewrite catalogues in the current file format (checksums, provenance), in place.

    python -m landscape.analysis.upgrade FILE [FILE ...]

Each file is read, its transition states polished where their stored coordinates miss the
gradient tolerance (transitions.search.polish_stationary: a TS found in one frame keeps
max|grad| < gradient_tol only to round-off once moved into the canonical frame; `connect`
now polishes before it stores), and written back through the locked update, so a command
writing the same file meanwhile is not lost.  Nothing else changes.
"""
from __future__ import annotations

import sys

import numpy as np

from landscape.model.records import Catalog
from landscape.potentials.energy import gradient
from landscape.storage.hdf5 import read_catalog
from landscape.storage.updates import update_catalog
from landscape.transitions.search import hessian_index, polish_stationary


def polish_transition_states(catalog: Catalog) -> int:
    """Polish, in place, every stored TS whose stored coordinates miss the gradient tolerance;
    returns how many.  A TS that polishing would move by more than 1e-8 sigma_LL, change in
    energy by 1e-9 eps_LL, or turn into anything but an index-1 saddle is left as it is."""
    tol, tables, done = catalog.settings.minimiser, catalog.potential.tables(), 0
    for entry in catalog.entries.values():
        for ts in entry.transition_states:
            x = ts.positions.ravel().copy()
            if np.abs(gradient(x, ts.species, *tables)).max() < tol.gradient_tol:
                continue
            y, u, gmax = polish_stationary(x, ts.species, catalog.potential, tol.gradient_tol, tol.zero_tol)
            neg, zero, _, w = hessian_index(y, ts.species, catalog.potential, tol.zero_tol)
            if gmax < tol.gradient_tol and (neg, zero) == (1, 3) and np.abs(y - x).max() < 1e-8 \
                    and abs(u - ts.energy) < 1e-9:
                ts.positions, ts.energy, ts.gradient_max, ts.eigenvalues = y.reshape(-1, 2), u, gmax, w
                done += 1
    return done


def upgrade(path: str) -> int:
    """Rewrite one file in the current format; returns the transition states polished."""
    polished = []

    def merge(current):
        polished.append(polish_transition_states(current))
        return current

    update_catalog(path, merge, computed=read_catalog(path), check_parameters=False)
    return polished[-1]


def main(argv=None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    for path in paths:
        print(f"{path}: rewritten in the current format; {upgrade(path)} transition states polished")
    return 0


if __name__ == "__main__":
    sys.exit(main())
