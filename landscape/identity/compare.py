"""Matching the clusters of one composition across two catalogues (two potentials, say).

A cluster of A whose certificate occurs in B is 'same'.  The rest of A and of
B are then paired greedily by ascending Delta R (each cluster used once);
a pair closer than `threshold` (sigma_LL) is 'changed', with the contacts
that opened and closed under the optimal superposition; what remains is
'only-in-A' or 'only-in-B'.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landscape.model.records import CompositionEntry
from landscape.identity.distance import align

SAME, CHANGED, ONLY_A, ONLY_B = "same", "changed", "only-in-A", "only-in-B"


@dataclass
class Match:
    status: str
    index_a: int | None
    index_b: int | None
    delta_r: float = np.nan
    opened: list = field(default_factory=list)   # contacts of A absent in B: (i, j) in A's numbering
    closed: list = field(default_factory=list)   # contacts of B absent in A


def _contact_changes(a, b, alignment):
    perm = alignment.permutation
    adj_b = b.adjacency[np.ix_(perm, perm)]   # B's contacts in A's bubble numbering
    n = a.n
    opened = [(i, j) for i in range(n) for j in range(i + 1, n) if a.adjacency[i, j] and not adj_b[i, j]]
    closed = [(i, j) for i in range(n) for j in range(i + 1, n) if adj_b[i, j] and not a.adjacency[i, j]]
    return opened, closed


SAME_THRESHOLD = 0.6     # sigma_LL: a closer pair is 'changed', not different clusters


def compare_entries(a: CompositionEntry, b: CompositionEntry, threshold: float = SAME_THRESHOLD) -> list[Match]:
    matches = []
    by_label_b = {c.certificate: c for c in b.clusters}
    left_a, used_b = [], set()
    for ca in a.clusters:
        cb = by_label_b.get(ca.certificate)
        if cb is not None:
            al = align(ca.positions, ca.species, cb.positions, cb.species)
            matches.append(Match(SAME, ca.index, cb.index, al.distance))
            used_b.add(cb.index)
        else:
            left_a.append(ca)
    left_b = [cb for cb in b.clusters if cb.index not in used_b]
    pairs = []
    for ca in left_a:
        for cb in left_b:
            al = align(ca.positions, ca.species, cb.positions, cb.species)
            pairs.append((al.distance, ca.index, cb.index, ca, cb, al))
    pairs.sort(key=lambda p: (p[0], p[1], p[2]))
    taken_a, taken_b = set(), set()
    for d, ia, ib, ca, cb, al in pairs:
        if d >= threshold or ia in taken_a or ib in taken_b:
            continue
        opened, closed = _contact_changes(ca, cb, al)
        matches.append(Match(CHANGED, ia, ib, d, opened, closed))
        taken_a.add(ia)
        taken_b.add(ib)
    for ca in left_a:
        if ca.index not in taken_a:
            nearest = min((p[0] for p in pairs if p[1] == ca.index), default=np.nan)
            matches.append(Match(ONLY_A, ca.index, None, nearest))
    for cb in left_b:
        if cb.index not in taken_b:
            nearest = min((p[0] for p in pairs if p[2] == cb.index), default=np.nan)
            matches.append(Match(ONLY_B, None, cb.index, nearest))
    order = {SAME: 0, CHANGED: 1, ONLY_A: 2, ONLY_B: 3}
    matches.sort(key=lambda m: (order[m.status], m.index_a or 0, m.index_b or 0))
    return matches


def rank_by_distance(positions: np.ndarray, species: np.ndarray, entry: CompositionEntry) -> list:
    """Every cluster of the entry with its Delta R to a given configuration (positions (N, 2),
    species (N,)), nearest first: [(delta_r, Cluster), ...]."""
    ranked = [(align(positions, species, c.positions, c.species).distance, c) for c in entry.clusters]
    return sorted(ranked, key=lambda t: t[0])
