"""In-memory catalogue model: one MS cluster, one composition's clusters, one catalogue."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landscape.composition import composition_name
from landscape.potential import Potential

STAT_KEYS = ("candidates", "overlap", "minimisations", "not_converged", "not_converged_soft", "saddle", "marginal",
             "disconnected", "duplicate", "new", "variant", "ambiguous")


def empty_stats() -> dict:
    """Per-composition growth statistics, every key of STAT_KEYS at zero."""
    return {k: 0 for k in STAT_KEYS}


@dataclass
class Cluster:
    """One MS minimum in canonical geometry.

    positions shape (N, 2), species shape (N,) (0 = S, 1 = L), adjacency shape (N, N),
    eigenvalues shape (2N,) ascending.  index is the 1-based position in the
    composition (ascending U/N, ties by certificate); variant 0 is the cluster's
    representative, 1, 2, ... are higher-energy minima with the same certificate.
    """

    positions: np.ndarray
    species: np.ndarray
    energy: float
    certificate: str
    adjacency: np.ndarray
    n_contacts: int
    contact_class: str
    eigenvalues: np.ndarray
    gradient_max: float
    ambiguous: bool
    parents: list[str] = field(default_factory=list)
    found_by: str = "growth"
    index: int = 0
    variant: int = 0

    @property
    def n(self) -> int:
        return int(self.species.shape[0])

    @property
    def energy_per_bubble(self) -> float:
        return self.energy / self.n

    @property
    def ref(self) -> str:
        """How children name this cluster as a parent: '3S2L:4' or '3S2L:4v1'."""
        n_s = int(np.count_nonzero(self.species == 0))
        base = f"{composition_name(n_s, self.n - n_s)}:{self.index}"
        return base if self.variant == 0 else f"{base}v{self.variant}"


@dataclass
class CompositionEntry:
    n_s: int
    n_l: int
    clusters: list[Cluster] = field(default_factory=list)
    variants: list[Cluster] = field(default_factory=list)
    stats: dict = field(default_factory=empty_stats)

    @property
    def name(self) -> str:
        return composition_name(self.n_s, self.n_l)

    @property
    def n(self) -> int:
        return self.n_s + self.n_l

    def class_counts(self) -> dict:
        counts = {"isostatic": 0, "hyperstatic": 0, "hypostatic": 0}
        for c in self.clusters:
            counts[c.contact_class] += 1
        return counts

    def all_minima(self) -> list[Cluster]:
        return self.clusters + self.variants


@dataclass
class Catalog:
    potential: Potential
    settings: dict
    entries: dict = field(default_factory=dict)   # (n_s, n_l) -> CompositionEntry
    meta: dict = field(default_factory=dict)

    @property
    def nmax(self) -> int:
        return max((e.n for e in self.entries.values()), default=0)

    def levels(self) -> list[int]:
        return sorted({e.n for e in self.entries.values()})

    def at(self, n: int) -> list[CompositionEntry]:
        return sorted((e for e in self.entries.values() if e.n == n), key=lambda e: -e.n_s)
