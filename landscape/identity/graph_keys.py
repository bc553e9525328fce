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

The helpers are inlined (inline="always"), rows are copied element by element, arrays are
allocated by np.empty and filled by hand, and work lists are arrays, not Python lists: each
separately compiled kernel compiles again everything it calls, a slice assignment compiles
numba's shape-mismatch error path, and np.zeros, np.round, np.arange and the list methods are
implementations of their own to compile, so on a first run (an empty numba cache) each costs
a fraction of a second.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def pair_distances(x):
    """x (2N,) -> r (N, N)."""
    N = x.shape[0] // 2
    r = np.empty((N, N))
    for i in range(N):
        r[i, i] = 0.0
        for j in range(i + 1, N):
            dx = x[2 * i] - x[2 * j]
            dy = x[2 * i + 1] - x[2 * j + 1]
            r[i, j] = r[j, i] = np.sqrt(dx * dx + dy * dy)
    return r


@njit(cache=True, inline="always")
def _insertion_sort(values, start, stop):
    """Sort values[start:stop] in place (ascending, NaN last, as np.sort).  A few dozen numbers at
    most: hand-written, because numba's np.sort and argsort kernels cost seconds of compilation on
    a first run."""
    for i in range(start + 1, stop):
        v = values[i]
        j = i - 1
        while j >= start and (values[j] > v or (values[j] != values[j] and v == v)):
            values[j + 1] = values[j]
            j -= 1
        values[j + 1] = v


@njit(cache=True, inline="always")
def fingerprint_of(r, species):
    """Sorted pair distances per species-pair kind (SS, then SL, then LL), r (N, N) -> (N(N-1)/2,)."""
    N = species.shape[0]
    out = np.empty(N * (N - 1) // 2)
    start = 0
    for kind in range(3):
        stop = start
        for i in range(N):
            for j in range(i + 1, N):
                if species[i] + species[j] == kind:
                    out[stop] = r[i, j]
                    stop += 1
        _insertion_sort(out, start, stop)
        start = stop
    return out


@njit(cache=True, inline="always")
def _connected(adjacency):
    N = adjacency.shape[0]
    seen = np.empty(N, dtype=np.bool_)
    for j in range(N):
        seen[j] = j == 0
    # breadth first: reached[:count] seen so far, reached[done:count] not yet expanded
    # (arrays, not a list used as a stack: numba's list methods cost a first run seconds)
    reached = np.empty(N, dtype=np.int64)
    reached[0] = 0
    count = 1
    done = 0
    while done < count:
        i = reached[done]
        done += 1
        for j in range(N):
            if adjacency[i, j] and not seen[j]:
                seen[j] = True
                reached[count] = j
                count += 1
    return count == N


@njit(cache=True, inline="always")
def _order_criteria(r, species, r_contact):
    """(adjacency (N, N) uint8, contact numbers (N,), sums of distances rounded to 1e-6 (N,) int64)."""
    N = species.shape[0]
    adjacency = np.empty((N, N), dtype=np.uint8)
    degree = np.empty(N, dtype=np.int64)
    rounded = np.empty(N, dtype=np.int64)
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
    return adjacency, degree, rounded


@njit(cache=True, inline="always")
def _key_order(species, degree, rounded):
    """The bubbles in key order: by species, then contact number, then rounded distance sum, ties in
    index order (a stable insertion sort on the three criteria, most significant first)."""
    N = species.shape[0]
    order = np.empty(N, dtype=np.int64)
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
    return order


@njit(cache=True, inline="always")
def _key_in_order(adjacency, order):
    N = order.shape[0]
    key = np.empty(N * N, dtype=np.uint8)
    for a in range(N):
        for b in range(N):
            key[a * N + b] = adjacency[order[a], order[b]]
    return key


@njit(cache=True, inline="always")
def graph_key(r, species, r_contact):
    """(connected, key (N*N,) uint8, order (N,)) of one configuration: r (N, N) pair distances,
    r_contact (2, 2) contact distances per species pair.  key is the contact matrix in `order`."""
    adjacency, degree, rounded = _order_criteria(r, species, r_contact)
    order = _key_order(species, degree, rounded)
    return _connected(adjacency), _key_in_order(adjacency, order), order


@njit(cache=True)
def relabelled_keys(x, species, r_contact, most):
    """The graph keys of configuration x (2N,) under every numbering of its bubbles: (K, N*N)
    uint8, row 0 graph_key's own.  A renumbering changes the key only through the last
    criterion of the order, the stored order among bubbles that agree on species, contact
    number and rounded sum of distances (a tie group), so the keys are the contact matrix
    in each order that permutes bubbles within tie groups.  All are keys of one coloured graph
    (the same certificate).  Where more than `most` such orders exist (large tie groups:
    highly symmetric clusters), only row 0."""
    N = species.shape[0]
    adjacency, degree, rounded = _order_criteria(pair_distances(x), species, r_contact)
    order = _key_order(species, degree, rounded)
    # tie groups: runs of order[start[g]:start[g + 1]] agreeing on every criterion, g < groups
    # (arrays rather than lists: numba's list methods cost a first run seconds)
    start = np.empty(N + 1, dtype=np.int64)
    start[0] = 0
    groups = 0
    for a in range(1, N):
        i, j = order[a - 1], order[a]
        if species[i] != species[j] or degree[i] != degree[j] or rounded[i] != rounded[j]:
            groups += 1
            start[groups] = a
    groups += 1
    start[groups] = N
    count = 1
    for g in range(groups):
        for k in range(2, start[g + 1] - start[g] + 1):
            count *= k
            if count > most:
                return _key_in_order(adjacency, order).reshape(1, N * N)
    keys = np.empty((count, N * N), dtype=np.uint8)
    permuted = np.empty(N, dtype=np.int64)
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
            for k in range(size):                 # the group's bubbles not yet placed: pool[:left]
                pool[k] = order[a + k]
            left = size
            for pos in range(size):
                radix //= size - pos
                pick = code // radix
                code %= radix
                permuted[a + pos] = pool[pick]
                left -= 1
                for k in range(pick, left):        # take pool[pick] out, keeping the rest in order
                    pool[k] = pool[k + 1]
        key = _key_in_order(adjacency, permuted)
        for c in range(N * N):         # not keys[t] = key: see block_keys
            keys[t, c] = key[c]
    return keys


@njit(cache=True)
def block_keys(xs, species, r_contact):
    """For a block xs (M, 2N): connected (M,), keys (M, N*N) uint8, orders (M, N),
    fingerprints (M, N(N-1)/2)."""
    M = xs.shape[0]
    N = species.shape[0]
    connected = np.empty(M, dtype=np.bool_)
    keys = np.empty((M, N * N), dtype=np.uint8)
    orders = np.empty((M, N), dtype=np.int64)
    fps = np.empty((M, N * (N - 1) // 2))
    for k in range(M):
        r = pair_distances(xs[k])
        c, key, order = graph_key(r, species, r_contact)
        fp = fingerprint_of(r, species)
        connected[k] = c
        # element loops rather than row copies (keys[k] = key): a row copy compiles numba's
        # shape-mismatch error path, seconds on a first run
        for a in range(N * N):
            keys[k, a] = key[a]
        for a in range(N):
            orders[k, a] = order[a]
        for a in range(fp.shape[0]):
            fps[k, a] = fp[a]
    return connected, keys, orders, fps


@njit(cache=True)
def fingerprints_within(a, b, tol):
    """max_k |a_k - b_k| < tol for two fingerprints (False if either holds a NaN)."""
    for k in range(a.shape[0]):
        if not abs(a[k] - b[k]) < tol:
            return False
    return True
