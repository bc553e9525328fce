"""Mechanical-stability (MS) test (docs/definitions.md): a minimum whose Hessian has exactly
three near-zero eigenvalues (two translations, one rotation), all others
positive, and whose contact graph is connected.

Tolerances (landscape.settings.MinimiserSettings; recorded in every catalogue):
  gradient_tol  max|dU/dx| must be below it (default 1e-10).  This, not the
                Hessian, rejects points stalled on the energy step at r_cut.
  zero_tol      |lambda| <= zero_tol * lambda_max counts as zero (default 1e-8,
                inside the 1e-12..1e-4 window where the verdict is insensitive).
  A point that fails the gradient test is 'not_converged', or
  'not_converged_soft' when a non-trivial eigenvalue is below 1e-4 lambda_max
  (the minimiser stalled in a valley flat to round-off, typical of the very
  short-ranged (30,50) tail).
  The verdict is flagged 'ambiguous' when an eigenvalue lies inside the window
  (1e-12, 1e-4) * lambda_max, i.e. when another threshold in that window could
  change it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.identity.contacts import contact_class, contact_matrix, is_connected
from landscape.potentials.hessian import hessian
from landscape.potentials.pair import Potential
from landscape.settings import MinimiserSettings

STABLE = "stable"
REJECTIONS = ("not_converged", "not_converged_soft", "saddle", "marginal", "disconnected")

AMBIGUOUS_WINDOW = (1e-12, 1e-4)


@dataclass
class StabilityReport:
    verdict: str                 # "stable" or one of REJECTIONS
    eigenvalues: np.ndarray      # shape (2N,), ascending
    adjacency: np.ndarray        # shape (N, N), bool
    n_contacts: int
    contact_class: str
    ambiguous: bool
    smallest_nontrivial: float   # relative to lambda_max
    largest_trivial: float       # relative to lambda_max


def assess(x: np.ndarray, species: np.ndarray, potential: Potential, gradient_max: float,
           settings: MinimiserSettings = MinimiserSettings()) -> StabilityReport:
    """MS verdict of a minimised configuration x, shape (2N,), with max|grad| gradient_max."""
    gradient_tol, zero_tol = settings.gradient_tol, settings.zero_tol
    N = species.shape[0]
    positions = x.reshape(N, 2)
    adjacency = contact_matrix(positions, species, potential)
    n_contacts = int(adjacency.sum() // 2)
    H = hessian(x, species, *potential.tables())
    w = np.linalg.eigvalsh(H)
    lam_max = max(abs(w[0]), abs(w[-1]))
    rel = np.abs(w) / lam_max if lam_max > 0 else np.zeros_like(w)
    order = np.argsort(rel)
    largest_trivial = float(rel[order[2]])
    smallest_nontrivial = float(rel[order[3]]) if w.size > 3 else np.inf
    lo, hi = AMBIGUOUS_WINDOW
    ambiguous = bool(np.any((rel > lo) & (rel < hi)))
    if not gradient_max < gradient_tol:
        # 'soft': the minimiser stopped on a valley flat to round-off (a non-trivial
        # eigenvalue below the ambiguity window), which no threshold would call MS.
        verdict = "not_converged_soft" if smallest_nontrivial < hi else "not_converged"
    elif not is_connected(adjacency):
        verdict = "disconnected"   # before the modes: pieces far apart bring extra zero modes
    elif np.any(w < -zero_tol * lam_max):
        verdict = "saddle"
    elif np.count_nonzero(rel <= zero_tol) != 3:
        verdict = "marginal"
    else:
        verdict = STABLE
    return StabilityReport(verdict, w, adjacency, n_contacts, contact_class(n_contacts, N),
                           ambiguous, smallest_nontrivial, largest_trivial)
