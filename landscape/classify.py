"""From a configuration to a catalogued cluster: minimise, test, label, and look up.

`relax` is the one path from a starting configuration to an MS Cluster (used by
growth, basin hopping and every sampling protocol).  `Classifier` looks a
minimum up in one composition of a catalogue: by certificate, then by
cluster.same_minimum (energy and sorted pair distances), the rule growth uses.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.cluster import Cluster, CompositionEntry, fingerprint, same_minimum
from landscape.contacts import contact_matrix, is_connected
from landscape.labels import canonical_form, certificate
from landscape.minimize import minimize
from landscape.potential import Potential
from landscape.stability import GRADIENT_TOL, STABLE, ZERO_TOL, assess

# outcome kinds of Classifier.classify
KNOWN, NEW, FRAGMENTED, UNSTABLE = "known", "new", "fragmented", "unstable"


def cluster_from_minimum(x: np.ndarray, u: float, gmax: float, species: np.ndarray, report) -> Cluster:
    """Canonical Cluster of an MS minimum x, shape (2N,), with its StabilityReport."""
    N = species.shape[0]
    label, order, canonical = canonical_form(x.reshape(N, 2), species, report.adjacency)
    return Cluster(canonical, species[order].copy(), float(u), label, report.adjacency[np.ix_(order, order)],
                   report.n_contacts, report.contact_class, report.eigenvalues, float(gmax), report.ambiguous)


def relax(x0: np.ndarray, species: np.ndarray, potential: Potential, gradient_tol: float = GRADIENT_TOL,
          zero_tol: float = ZERO_TOL, max_iterations: int = 10000, max_step: float = 0.1):
    """Minimise x0, shape (2N,), and judge it.  Returns (verdict, Cluster or None)."""
    x, u, gmax, _, _ = minimize(x0, species, *potential.tables(), gradient_tol, max_iterations, max_step)
    report = assess(x, species, potential, gmax, gradient_tol, zero_tol)
    if report.verdict != STABLE:
        return report.verdict, None
    return STABLE, cluster_from_minimum(x, u, gmax, species, report)


@dataclass
class Outcome:
    kind: str                     # known / new / fragmented / unstable
    index: int = 0                # catalogue index when known
    variant: int = 0
    energy: float = np.nan
    verdict: str = ""             # the stability verdict when not MS
    cluster: Cluster | None = None  # the canonical cluster when new


class Classifier:
    """Looks minima up in one composition of a catalogue."""

    def __init__(self, entry: CompositionEntry, potential: Potential, settings: dict):
        self.potential = potential
        self.gradient_tol = settings.get("gradient_tol", GRADIENT_TOL)
        self.zero_tol = settings.get("zero_tol", ZERO_TOL)
        self.energy_tol = settings.get("energy_tol", 1e-7)
        self.geometry_tol = settings.get("geometry_tol", 1e-5)
        self.by_label: dict[str, list[tuple[Cluster, np.ndarray]]] = {}
        for c in entry.all_minima():
            self.by_label.setdefault(c.certificate, []).append((c, fingerprint(c.positions, c.species)))

    def classify(self, x: np.ndarray, u: float, gmax: float, species: np.ndarray) -> Outcome:
        """Outcome of a minimised configuration x, shape (2N,), with energy u and max|grad| gmax."""
        N = species.shape[0]
        adjacency = contact_matrix(x.reshape(N, 2), species, self.potential)
        if not is_connected(adjacency):
            return Outcome(FRAGMENTED, energy=u, verdict="disconnected")
        if not gmax < self.gradient_tol:
            return Outcome(UNSTABLE, energy=u, verdict="not_converged")
        label = certificate(adjacency, species)
        known = self.by_label.get(label, ())
        if known:
            fp = fingerprint(x.reshape(N, 2), species)
            for c, c_fp in known:
                if same_minimum(c.energy, c_fp, u, fp, self.energy_tol, self.geometry_tol):
                    # the same minimum as a catalogued MS one (the same rule as growth's)
                    return Outcome(KNOWN, c.index, c.variant, u)
        report = assess(x, species, self.potential, gmax, self.gradient_tol, self.zero_tol)
        if report.verdict == "disconnected":
            return Outcome(FRAGMENTED, energy=u, verdict=report.verdict)
        if report.verdict != STABLE:
            return Outcome(UNSTABLE, energy=u, verdict=report.verdict)
        return Outcome(NEW, energy=u, cluster=cluster_from_minimum(x, u, gmax, species, report))
