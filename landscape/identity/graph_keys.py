"""Numba kernels for classifying quenched configurations in blocks.

For each configuration x, shape (2N,), of a block: the pair distances, whether
the contact graph (r_ij < r_infl,ij, landscape.identity.contacts) is connected, the
fingerprint of landscape.identity.minima_index (sorted pair distances per species pair),
and a *graph key*: the contact matrix with the bubbles put in a fixed order
(species, then contact number, then the sum of distances to all others rounded
to 1e-6 sigma_LL, then the stored order), as N*N bytes.

Why the key is exact: reordering the bubbles gives an isomorphic coloured graph,
so the pynauty certificate of the reordered graph is the certificate of the
original.  A classifier may therefore look the certificate up by key and call
pynauty only for a key it has not met.  The ordering only decides how often
keys repeat: it depends on the geometry, and on how the bubbles were numbered
only among bubbles that tie on every criterion (symmetry-equivalent ones), so
a minimum has few keys, all of which `relabelled_keys` lists; a key missed
(a rounded sum on a rounding boundary) costs an extra pynauty call, never a
wrong label.

block_keys is the one kernel that computes all of this, written out in one body: every
first run (an empty numba cache) compiles it, and numba inlines a helper by deep-copying
its code, so the helpers it had cost more to compile than the loops themselves.  Arrays
are allocated by np.empty and filled by hand, rows are copied element by element, and work
lists are arrays, not Python lists: np.zeros, np.sort, a slice assignment (numba's shape
check) and the list methods are each an implementation of their own to compile.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def block_keys(xs, species, r_contact):
    """For a block xs (M, 2N): connected (M,) bool, keys (M, N*N) uint8, orders (M, N) int64,
    fingerprints (M, N(N-1)/2), ties (M, N) uint8.

    orders[k] lists the bubbles in key order; keys[k] is the contact matrix in that order;
    ties[k, a] = 1 where the bubble at place a agrees with the one at place a - 1 on species,
    contact number and rounded sum of distances (0 at place 0): the runs of ties are the
    groups whose renumbering changes the key (relabelled_keys)."""
    M = xs.shape[0]
    N = species.shape[0]
    connected = np.empty(M, dtype=np.bool_)
    keys = np.empty((M, N * N), dtype=np.uint8)
    orders = np.empty((M, N), dtype=np.int64)
    fps = np.empty((M, N * (N - 1) // 2))
    ties = np.empty((M, N), dtype=np.uint8)
    # work space for one configuration at a time
    r = np.empty((N, N))
    adjacency = np.empty((N, N), dtype=np.uint8)
    degree = np.empty(N, dtype=np.int64)
    rounded = np.empty(N, dtype=np.int64)
    order = np.empty(N, dtype=np.int64)
    seen = np.empty(N, dtype=np.int64)
    reached = np.empty(N, dtype=np.int64)
    for k in range(M):
        # pair distances
        for i in range(N):
            r[i, i] = 0.0
            for j in range(i + 1, N):
                dx = xs[k, 2 * i] - xs[k, 2 * j]
                dy = xs[k, 2 * i + 1] - xs[k, 2 * j + 1]
                r[i, j] = r[j, i] = np.sqrt(dx * dx + dy * dy)
        # contacts, contact numbers, distance sums rounded to 1e-6
        for i in range(N):
            total = 0.0
            contacts = 0
            for j in range(N):
                adjacency[i, j] = 0
                if i != j:
                    total += r[i, j]
                    if r[i, j] < r_contact[species[i], species[j]]:
                        adjacency[i, j] = 1
                        contacts += 1
            degree[i] = contacts
            rounded[i] = np.int64(np.rint(total * 1e6))     # half to even, as np.round
        # key order: by species, contact number, rounded sum, ties in index order (a stable
        # insertion sort on the three criteria, most significant first)
        for i in range(N):
            order[i] = i
        for i in range(1, N):
            a = order[i]
            j = i - 1
            while j >= 0:
                b = order[j]
                if species[b] != species[a]:
                    later = species[b] > species[a]
                elif degree[b] != degree[a]:
                    later = degree[b] > degree[a]
                else:
                    later = rounded[b] > rounded[a]
                if not later:
                    break
                order[j + 1] = b
                j -= 1
            order[j + 1] = a
        # connected: breadth first from bubble 0; reached[:count] seen, reached[done:count] not
        # yet expanded
        for j in range(N):
            seen[j] = j == 0
        reached[0] = 0
        count = 1
        done = 0
        while done < count:
            i = reached[done]
            done += 1
            for j in range(N):
                if adjacency[i, j] and not seen[j]:
                    seen[j] = 1
                    reached[count] = j
                    count += 1
        connected[k] = count == N
        for a in range(N):
            i = order[a]
            orders[k, a] = i
            for b in range(N):
                keys[k, a * N + b] = adjacency[i, order[b]]
            j = order[a - 1] if a > 0 else i
            ties[k, a] = a > 0 and species[i] == species[j] and degree[i] == degree[j] and rounded[i] == rounded[j]
        # fingerprint: the pair distances of each species-pair kind (SS, SL, LL), each kind
        # sorted ascending with NaN last (as np.sort) by insertion: a few dozen numbers
        start = 0
        for kind in range(3):
            stop = start
            for i in range(N):
                for j in range(i + 1, N):
                    if species[i] + species[j] == kind:
                        fps[k, stop] = r[i, j]
                        stop += 1
            for i in range(start + 1, stop):
                v = fps[k, i]
                j = i - 1
                while j >= start and (fps[k, j] > v or (fps[k, j] != fps[k, j] and v == v)):
                    fps[k, j + 1] = fps[k, j]
                    j -= 1
                fps[k, j + 1] = v
            start = stop
    return connected, keys, orders, fps, ties


@njit(cache=True)
def relabelled_keys(x, species, r_contact, most):
    """The graph keys of configuration x (2N,) under every numbering of its bubbles: (K, N*N)
    uint8, row 0 block_keys' own.  A renumbering changes the key only through the last
    criterion of the order, the stored order among bubbles that agree on species, contact
    number and rounded sum of distances (a tie group), so the keys are the contact matrix
    in each order that permutes bubbles within tie groups.  All are keys of one coloured graph
    (the same certificate).  Where more than `most` such orders exist (large tie groups:
    highly symmetric clusters), only row 0."""
    N = species.shape[0]
    _, ordered, _, _, ties = block_keys(x.reshape((1, x.shape[0])), species, r_contact)
    key = ordered[0]
    # tie groups: places start[g]:start[g + 1] of the key order, g < groups
    # (arrays rather than lists: numba's list methods cost a first run seconds)
    start = np.empty(N + 1, dtype=np.int64)
    start[0] = 0
    groups = 0
    for a in range(1, N):
        if not ties[0, a]:
            groups += 1
            start[groups] = a
    groups += 1
    start[groups] = N
    count = 1
    for g in range(groups):
        for k in range(2, start[g + 1] - start[g] + 1):
            count *= k
            if count > most:
                return ordered
    keys = np.empty((count, N * N), dtype=np.uint8)
    permuted = np.empty(N, dtype=np.int64)   # the place in key order each new place takes
    pool = np.empty(N, dtype=np.int64)
    for t in range(count):
        # t in mixed radix (group sizes' factorials), each digit a permutation in Lehmer code
        rest = t
        for g in range(groups):
            a, b = start[g], start[g + 1]
            size = b - a
            radix = 1
            for k in range(2, size + 1):
                radix *= k
            code = rest % radix
            rest //= radix
            for k in range(size):                 # the group's places not yet taken: pool[:left]
                pool[k] = a + k
            left = size
            for pos in range(size):
                radix //= size - pos
                pick = code // radix
                code %= radix
                permuted[a + pos] = pool[pick]
                left -= 1
                for k in range(pick, left):        # take pool[pick] out, keeping the rest in order
                    pool[k] = pool[k + 1]
        for a in range(N):
            for b in range(N):
                keys[t, a * N + b] = key[permuted[a] * N + permuted[b]]
    return keys


@njit(cache=True)
def fingerprints_within(a, b, tol):
    """max_k |a_k - b_k| < tol for two fingerprints (False if either holds a NaN)."""
    for k in range(a.shape[0]):
        if not abs(a[k] - b[k]) < tol:
            return False
    return True
