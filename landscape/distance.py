"""Configuration-space distance Delta R between two clusters of one composition.

    Delta R = min sqrt( sum_i |x_i^a - (Q x_{p(i)}^b + t)|^2 )

over translations t, rotations and reflections Q, and permutations p that map
each bubble to one of the same species.  Exact: every species-preserving
permutation is tried (N_S! N_L! of them, 144 for 3S4L, 5040 at most for a
monodisperse N = 7), both handednesses, and for each the optimal translation
(centroids together) and rotation (2D Procrustes, closed form) are used.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from landscape.errors import InputError


@dataclass
class Alignment:
    distance: float
    permutation: np.ndarray   # (N,): bubble permutation[i] of b sits on bubble i of a
    reflected: bool
    aligned_b: np.ndarray     # (N, 2): b after the optimal motion, in a's bubble order


def _permutations(species: np.ndarray) -> np.ndarray:
    """All species-preserving permutations of species (N,), shape (P, N)."""
    groups = [np.nonzero(species == s)[0] for s in np.unique(species)]
    perms = []
    for parts in itertools.product(*[itertools.permutations(g) for g in groups]):
        p = np.empty(len(species), dtype=np.int64)
        for g, part in zip(groups, parts):
            p[g] = part
        perms.append(p)
    return np.array(perms)


def align(a: np.ndarray, species_a: np.ndarray, b: np.ndarray, species_b: np.ndarray) -> Alignment:
    """Best superposition of cluster b onto cluster a; positions (N, 2), species (N,)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.shape != b.shape or sorted(species_a) != sorted(species_b):
        raise InputError("Delta R needs two clusters of the same composition")
    # give b the same species order as a, then permute within species
    order_b = np.argsort(species_b, kind="stable")
    order_a = np.argsort(species_a, kind="stable")
    base = np.empty_like(order_b)
    base[order_a] = order_b            # b bubble base[i] has the species of a bubble i
    A = a - a.mean(axis=0)
    B = b - b.mean(axis=0)
    perms = base[_permutations(species_a)]          # (P, N)
    best = None
    for reflected in (False, True):
        Bm = B * np.array([1.0, -1.0]) if reflected else B
        P = Bm[perms]                                 # (P, N, 2)
        dot = np.einsum("nk,pnk->p", A, P)
        cross = np.einsum("n,pn->p", A[:, 0], P[:, :, 1]) - np.einsum("n,pn->p", A[:, 1], P[:, :, 0])
        # rotating P by theta maximises sum A.(R P) at theta = atan2(-cross, dot), value hypot(dot, cross)
        value = np.hypot(dot, cross)
        d2 = np.sum(A**2) + np.sum(B**2) - 2.0 * value
        k = int(np.argmin(d2))
        if best is None or d2[k] < best[0] - 1e-14:
            theta = np.arctan2(-cross[k], dot[k])
            best = (d2[k], perms[k], reflected, theta)
    d2, perm, reflected, theta = best
    c, s = np.cos(theta), np.sin(theta)
    Bm = B * np.array([1.0, -1.0]) if reflected else B
    aligned = Bm[perm] @ np.array([[c, s], [-s, c]]) + a.mean(axis=0)
    # recomputed from coordinates: the expanded form above cancels badly near zero
    distance = float(np.sqrt(np.sum((a - aligned) ** 2)))
    return Alignment(distance, perm, reflected, aligned)


def delta_r(a, species_a, b, species_b) -> float:
    """Delta R in sigma_LL."""
    return align(a, species_a, b, species_b).distance
