"""Configuration-space distance Delta R between two clusters of one composition.

    Delta R = min sqrt( sum_i |x_i^a - (Q x_{p(i)}^b + t)|^2 )

over translations t, rotations and reflections Q, and permutations p that map
each bubble to one of the same species.  Exact: every species-preserving
permutation is tried (N_S! N_L! of them, 144 for 3S4L, 5040 at most for a
monodisperse N = 7), both handednesses, and for each the optimal translation
(centroids together) and rotation (2D Procrustes, closed form) are used.

Beyond EXACT_LIMIT permutations (a monodisperse N >= 9) the exhaustive search
would take minutes and gigabytes; there the permutation is found by
alternating optimal assignment (Hungarian, per species) and optimal rotation
from 72 starting angles in both handednesses, and the result is marked as not
exact: an upper bound on Delta R that is tight unless the clusters are far apart.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from landscape.errors import InputError


@dataclass
class Alignment:
    distance: float
    permutation: np.ndarray   # (N,): bubble permutation[i] of b sits on bubble i of a
    reflected: bool
    aligned_b: np.ndarray     # (N, 2): b after the optimal motion, in a's bubble order
    exact: bool = True        # False: found by the assignment search (an upper bound)


EXACT_LIMIT = 50_000          # most permutations tried exhaustively (8! = 40,320)


def permutation_count(species: np.ndarray) -> int:
    """N_S! N_L!: the species-preserving permutations."""
    return int(np.prod([math.factorial(int(np.count_nonzero(species == s))) for s in np.unique(species)]))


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
    if permutation_count(species_a) > EXACT_LIMIT:
        return _align_by_assignment(a, A, B, np.asarray(species_a), base)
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


def rotation_angle(A: np.ndarray, P: np.ndarray) -> float:
    """The angle theta whose rotation of P (N, 2) best matches A (N, 2)."""
    dot = np.sum(A * P)
    cross = np.sum(A[:, 0] * P[:, 1] - A[:, 1] * P[:, 0])
    return float(np.arctan2(-cross, dot))


def rotate(P: np.ndarray, theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return P @ np.array([[c, s], [-s, c]])


def _align_by_assignment(a, A, B, species, base) -> Alignment:
    from scipy.optimize import linear_sum_assignment

    groups = [np.nonzero(species == s)[0] for s in np.unique(species)]
    best = None
    for reflected in (False, True):
        Bm = (B * np.array([1.0, -1.0]) if reflected else B)[base]   # species order of a
        for theta in np.linspace(0.0, 2.0 * np.pi, 72, endpoint=False):
            perm = np.arange(len(species))
            for _ in range(50):
                R = rotate(Bm, theta)
                new = np.empty_like(perm)
                for g in groups:
                    cost = ((A[g, None, :] - R[None, g, :]) ** 2).sum(-1)
                    rows, cols = linear_sum_assignment(cost)
                    new[g[rows]] = g[cols]
                theta = rotation_angle(A, Bm[new])
                if np.array_equal(new, perm):
                    break
                perm = new
            d2 = float(np.sum((A - rotate(Bm[perm], theta)) ** 2))
            if best is None or d2 < best[0] - 1e-14:
                best = (d2, base[perm], reflected, theta)
    d2, perm, reflected, theta = best
    Bm = B * np.array([1.0, -1.0]) if reflected else B
    aligned = rotate(Bm[perm], theta) + a.mean(axis=0)
    return Alignment(float(np.sqrt(np.sum((a - aligned) ** 2))), perm, reflected, aligned, exact=False)


def delta_r(a, species_a, b, species_b) -> float:
    """Delta R in sigma_LL."""
    return align(a, species_a, b, species_b).distance
