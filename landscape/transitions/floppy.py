"""Walks along the floppy mode a cluster gets when one contact breaks: numba kernels.

An MS cluster with one contact (i, j) taken away keeps its other contacts at their lengths
only on a set of configurations; where that set is a curve (one floppy mode besides the three
rigid-body motions), the cluster can move along it with r_ij growing until some other pair
comes into contact.  That motion is the rearrangement "one contact breaks, another forms" of
a sticky cluster, and the highest energy along it lies next to the transition state between
the two minima: with a short-ranged well (30,50) the saddle sits on a plateau about one bond
energy up, where eigenvector following from the minimum rarely arrives, and a walk finds it
(landscape.transitions.search starts eigenvector following there).

The walk: the floppy direction is the null vector of the rigidity matrix of the kept contacts
(rows: d(r_ab^2)/dx / 2) stacked with the rigid-body modes; each step moves the largest
bubble displacement by `step` along it (the sign keeping r_ij growing at the start, then the
previous direction), and Gauss-Newton returns the kept contacts to their lengths (to 1e-13
in r^2).  Conventions as in landscape.potentials.energy.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.optimisation.lapack import least_squares, singular_values_vectors
from landscape.optimisation.minimize import dot, max_abs
from landscape.transitions.saddle import rigid_modes

# how a walk ended
NEW_CONTACT, NOT_FLOPPY, BRANCH, OVERLAP, TOO_LONG = 0, 1, 2, 3, 4
WALK_ENDS = ("new contact", "not floppy", "branch", "overlap", "too long")


@njit(cache=True)
def rigidity_matrix(x, pairs):
    """(C, 2N): row c is d(|x_a - x_b|^2 / 2)/dx for pair c = (a, b) of pairs (C, 2)."""
    C = pairs.shape[0]
    R = np.zeros((C, x.shape[0]))
    for c in range(C):
        a, b = pairs[c, 0], pairs[c, 1]
        dx = x[2 * a] - x[2 * b]
        dy = x[2 * a + 1] - x[2 * b + 1]
        R[c, 2 * a] = dx
        R[c, 2 * a + 1] = dy
        R[c, 2 * b] = -dx
        R[c, 2 * b + 1] = -dy
    return R


@njit(cache=True, inline="always")
def _copy_rows(out, first, rows):
    """out[first:first + len(rows)] = rows, element by element: a slice assignment compiles
    numba's shape-mismatch error path (seconds on a first run)."""
    for r in range(rows.shape[0]):
        for c in range(rows.shape[1]):
            out[first + r, c] = rows[r, c]


@njit(cache=True)
def floppy_modes(x, pairs):
    """Orthonormal rows spanning the motions that keep every pair's length to first order and
    are not rigid-body motions, shape (k, 2N)."""
    D = x.shape[0]
    C = pairs.shape[0]
    M = np.zeros((C + 3, D))
    _copy_rows(M, 0, rigidity_matrix(x, pairs))
    _copy_rows(M, C, rigid_modes(x))
    sv, Vt = singular_values_vectors(M)
    tol = 1e-8 * sv[0]
    rank = 0
    for s in sv:
        if s > tol:
            rank += 1
    return Vt[rank:].copy()


@njit(cache=True)
def _squared_lengths(x, pairs):
    out = np.empty(pairs.shape[0])
    for c in range(pairs.shape[0]):
        a, b = pairs[c, 0], pairs[c, 1]
        out[c] = (x[2 * a] - x[2 * b]) ** 2 + (x[2 * a + 1] - x[2 * b + 1]) ** 2
    return out


@njit(cache=True)
def floppy_walk(x0, species, contact, overlap, i, j, pairs, step, max_steps):
    """Walk from x0 (2N,) along the one floppy mode of the contacts `pairs` (C, 2) (all but
    (i, j)), r_ij growing, until a pair other than (i, j) and those comes within `contact`
    (2, 2; the contact distance per species pair), some pair closer than `overlap` (2, 2), or
    max_steps.  Returns (path (k, 2N), starting with x0; how it ended, one of WALK_ENDS)."""
    D = x0.shape[0]
    N = D // 2
    path = np.empty((max_steps + 1, D))
    for c in range(D):
        path[0, c] = x0[c]
    x = x0.copy()
    target = _squared_lengths(x, pairs)
    kept = np.zeros((N, N), dtype=np.bool_)
    for c in range(pairs.shape[0]):
        kept[pairs[c, 0], pairs[c, 1]] = True
        kept[pairs[c, 1], pairs[c, 0]] = True
    kept[i, j] = True
    kept[j, i] = True
    previous = np.zeros(D)
    for k in range(max_steps):
        null = floppy_modes(x, pairs)
        if null.shape[0] != 1:
            return path[:k + 1].copy(), NOT_FLOPPY if k == 0 else BRANCH
        v = null[0].copy()
        if k == 0:
            sign = (x[2 * i] - x[2 * j]) * (v[2 * i] - v[2 * j]) + (x[2 * i + 1] - x[2 * j + 1]) * (v[2 * i + 1] - v[2 * j + 1])
        else:
            sign = dot(v, previous)
        if sign < 0.0:
            v = -v
        biggest = 0.0
        for a in range(N):
            biggest = max(biggest, np.sqrt(v[2 * a] ** 2 + v[2 * a + 1] ** 2))
        x = x + (step / biggest) * v
        for _ in range(30):       # back onto the constraint curve
            residual = _squared_lengths(x, pairs) - target
            if residual.shape[0] == 0 or max_abs(residual) < 1e-13:   # no contact left to keep (N = 2)
                break
            R = 2.0 * rigidity_matrix(x, pairs)
            x = x - least_squares(R, residual)
        previous = v
        for c in range(D):
            path[k + 1, c] = x[c]
        overlapping = touching = False     # one pass over the pairs; an overlap ends the walk first
        for a in range(N):
            for b in range(a + 1, N):
                r = np.sqrt((x[2 * a] - x[2 * b]) ** 2 + (x[2 * a + 1] - x[2 * b + 1]) ** 2)
                if r < overlap[species[a], species[b]]:
                    overlapping = True
                elif not kept[a, b] and r < contact[species[a], species[b]]:
                    touching = True
        if overlapping:
            return path[:k + 2].copy(), OVERLAP
        if touching:
            return path[:k + 2].copy(), NEW_CONTACT
    return path, TOO_LONG
