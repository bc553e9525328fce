"""The one answer to "is this the same minimum?": certificate, then energy and geometry.

Two minima of one composition are the same minimum iff they have the same
certificate (the label of their contact graph), their energies agree within
`energy_tol` and their fingerprints (sorted pair distances per species pair)
within `geometry_tol`.  Same certificate but otherwise different: a *variant*
of that cluster.  Growth, classification and basin hopping all ask a
`MinimaIndex`; the tolerances are the catalogue's (GrowthSettings).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


_NO_CONTACTS = np.zeros((2, 2))     # fingerprint's contact distances: unused by the fingerprint


def fingerprint(positions: np.ndarray, species: np.ndarray) -> np.ndarray:
    """Sorted pair distances per species-pair type (SS, SL, LL): invariant under rigid
    motions, mirror images and relabelling.  positions (N, 2), species (N,) -> (N(N-1)/2,)."""
    from landscape.identity.graph_keys import block_keys   # numba: loaded when first needed
    # a block of one: the kernel that gives a classifier its fingerprints, so the same bits, and
    # one kernel less to compile on a first run (the contact distances only matter to the keys)
    x = np.ascontiguousarray(positions, dtype=np.float64).reshape(1, -1)
    return block_keys(x, np.asarray(species, dtype=np.int64), _NO_CONTACTS)[3][0]


def fingerprint_of_minimum(minimum) -> np.ndarray:
    """fingerprint(minimum.positions, minimum.species), kept on the object after the first call
    (a worker computes it, and it travels with the minimum)."""
    fp = minimum.__dict__.get("_fingerprint")
    if fp is None:
        fp = minimum.__dict__["_fingerprint"] = fingerprint(minimum.positions, minimum.species)
    return fp


def keep_fingerprint(minimum, fp: np.ndarray) -> None:
    """Give a minimum the fingerprint computed for it elsewhere (in a worker), so that
    fingerprint_of_minimum does not compute it again."""
    minimum.__dict__["_fingerprint"] = fp


def same_minimum(energy_a: float, fingerprint_a: np.ndarray, energy_b: float, fingerprint_b: np.ndarray,
                 energy_tol: float, geometry_tol: float) -> bool:
    """Two minima with one certificate are the same minimum iff their energies agree
    within energy_tol and their fingerprints within geometry_tol (else: variants)."""
    if not abs(energy_a - energy_b) < energy_tol:
        return False
    from landscape.identity.graph_keys import fingerprints_within   # numba: loaded when first needed
    return fingerprints_within(fingerprint_a, fingerprint_b, geometry_tol)


@dataclass(frozen=True)
class LeanMinimum:
    """What MinimaIndex.lean keeps of a minimum."""

    certificate: str
    energy: float
    index: int
    variant: int


class MinimaIndex:
    """Minima of one composition by certificate, in the order they were added.

    `items` is that order; `add` and `find` answer with a 0-based position in it.
    Each item is any object with `certificate`, `energy`, `positions`, `species`
    (a landscape.model.records.Cluster)."""

    def __init__(self, energy_tol: float, geometry_tol: float, minima=()):
        self.energy_tol = energy_tol
        self.geometry_tol = geometry_tol
        self.items: list = []
        self._by_label: dict[str, list[tuple[int, np.ndarray]]] = {}
        for m in minima:
            self.add(m)

    @classmethod
    def of(cls, minima, settings) -> "MinimaIndex":
        """Index of `minima` under the tolerances of a GrowthSettings."""
        return cls(settings.energy_tol, settings.geometry_tol, minima)

    def __len__(self) -> int:
        return len(self.items)

    def has_label(self, certificate: str) -> bool:
        return certificate in self._by_label

    def find(self, certificate: str, energy: float, positions: np.ndarray, species: np.ndarray) -> int:
        """Position of the same minimum, or -1.  positions (N, 2), species (N,)."""
        if certificate not in self._by_label:
            return -1
        return self.find_fingerprint(certificate, energy, fingerprint(positions, species))

    def find_fingerprint(self, certificate: str, energy: float, fp: np.ndarray) -> int:
        """find, with the fingerprint already computed."""
        for k, other_fp in self._by_label.get(certificate, ()):
            if same_minimum(self.items[k].energy, other_fp, energy, fp, self.energy_tol, self.geometry_tol):
                return k
        return -1

    def add(self, minimum) -> tuple[int, bool]:
        """Add a minimum unless the same one is here.  Returns (position, added)."""
        fp = fingerprint_of_minimum(minimum)
        k = self.find_fingerprint(minimum.certificate, minimum.energy, fp)
        if k >= 0:
            return k, False
        self._by_label.setdefault(minimum.certificate, []).append((len(self.items), fp))
        self.items.append(minimum)
        return len(self.items) - 1, True

    def lean(self) -> "MinimaIndex":
        """A copy that answers has_label / find like this one but keeps of each minimum only
        what a look-up returns (certificate, energy, index, variant): what a worker needs, at
        a tenth of the pickle."""
        out = MinimaIndex(self.energy_tol, self.geometry_tol)
        out.items = [LeanMinimum(m.certificate, float(m.energy), getattr(m, "index", 0), getattr(m, "variant", 0))
                     for m in self.items]
        out._by_label = {label: list(known) for label, known in self._by_label.items()}
        return out

    def by_certificate(self) -> dict[str, list[tuple[int, np.ndarray]]]:
        """certificate -> [(position in items, fingerprint), ...], in the order find tries them
        (read it, do not change it)."""
        return self._by_label

    def grouped(self) -> list:
        """Every minimum, grouped by certificate in order of the first of each certificate."""
        return [self.items[k] for known in self._by_label.values() for k, _ in known]
