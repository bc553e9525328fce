"""Contacts, contact classes and gaps.

A pair (i, j) is in contact iff r_ij < r_infl,ij, the inflection point of the
attractive tail (beyond it a pair adds no stiffness).  N_c^iso = 2N - 3.
"""
from __future__ import annotations

import numpy as np

from landscape.potentials.pair import Potential

ISOSTATIC, HYPERSTATIC, HYPOSTATIC = "isostatic", "hyperstatic", "hypostatic"
CONTACT_RULE = "r_ij < r_infl,ij = r_m ((m+1)/(n+1))^(1/(m-n))"


def distances(positions: np.ndarray) -> np.ndarray:
    """Pair distances, shape (N, N), from positions shape (N, 2)."""
    diff = positions[:, None, :] - positions[None, :, :]
    return np.sqrt((diff**2).sum(-1))


def contact_matrix(positions: np.ndarray, species: np.ndarray, potential: Potential) -> np.ndarray:
    """Boolean adjacency, shape (N, N), zero diagonal."""
    r = distances(positions)
    limit = potential.r_inflection[species[:, None], species[None, :]]
    adjacency = r < limit
    np.fill_diagonal(adjacency, False)
    return adjacency


def contact_matrices(positions: np.ndarray, species: np.ndarray, potential: Potential) -> np.ndarray:
    """contact_matrix of many configurations of one species vector: positions (M, N, 2) ->
    boolean (M, N, N), zero diagonals."""
    r = np.linalg.norm(positions[:, :, None, :] - positions[:, None, :, :], axis=-1)
    adjacency = r < potential.r_inflection[species[:, None], species[None, :]]
    idx = np.arange(species.shape[0])
    adjacency[:, idx, idx] = False
    return adjacency


def contact_pairs(adjacency: np.ndarray) -> np.ndarray:
    """(i, j) with i < j, shape (N_c, 2)."""
    i, j = np.nonzero(np.triu(adjacency, 1))
    return np.stack([i, j], axis=1)


def contact_names(pairs, species: np.ndarray) -> str:
    """Pairs (i, j) of stored positions as 'S0-L3 S1-S2' (species letter and position)."""
    return " ".join(f"{'SL'[species[i]]}{i}-{'SL'[species[j]]}{j}" for i, j in pairs)


def parse_contact_names(text: str) -> list[tuple[int, int]]:
    """The inverse of contact_names: 'S0-L3 S1-S2' -> [(0, 3), (1, 2)]."""
    return [tuple(int(part[1:]) for part in pair.split("-")) for pair in text.split()]


def is_connected(adjacency: np.ndarray) -> bool:
    """One connected piece?  Breadth-first over the boolean adjacency (N <= 10: a few steps)."""
    seen = np.zeros(adjacency.shape[0], dtype=bool)
    seen[0] = True
    frontier = seen.copy()
    while frontier.any():
        reached = adjacency[frontier].any(axis=0) & ~seen
        seen |= reached
        frontier = reached
    return bool(seen.all())


def contact_class(n_contacts: int, n_bubbles: int) -> str:
    iso = 2 * n_bubbles - 3
    if n_contacts == iso:
        return ISOSTATIC
    return HYPERSTATIC if n_contacts > iso else HYPOSTATIC


def normalised_gaps(positions: np.ndarray, species: np.ndarray, potential: Potential) -> np.ndarray:
    """delta = (D - d_ref)/d_ref for every pair, shape (N, N); NaN on contacts and the diagonal.

    d_ref of a pair of species (a, b) is the mean contact distance of (a, b)
    pairs in the same cluster (the paper's (D - dS)/dS), or r_m of (a, b)
    if the cluster has no such contact.
    """
    r = distances(positions)
    adjacency = contact_matrix(positions, species, potential)
    delta = np.full_like(r, np.nan)
    for a in (0, 1):
        for b in (0, 1):
            pair = (species[:, None] == a) & (species[None, :] == b)
            in_contact = r[pair & adjacency]
            d_ref = in_contact.mean() if in_contact.size else potential.r_min[a, b]
            gap = pair & ~adjacency
            delta[gap] = (r[gap] - d_ref) / d_ref
    np.fill_diagonal(delta, np.nan)
    return delta
