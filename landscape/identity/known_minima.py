"""The catalogued minima of one composition as arrays a numba kernel can search.

Classifier.classify_block finds a quenched minimum in the catalogue in three steps:
graph key (landscape.identity.graph_keys) -> certificate (pynauty, memoised) -> the candidates
with that certificate, in MinimaIndex order -> the first whose energy and
fingerprint agree within the catalogue's tolerances (minima_index.same_minimum).
`KnownMinima` holds the same three steps as arrays:

    slots      the graph keys met so far, sorted by a 64-bit hash of the key (found by
               bisection; the slot keeps the whole key, so a hash collision is a miss, never
               a wrong answer), and the number of each key's certificate among the
               catalogued certificates
    candidates per certificate number, its minima in MinimaIndex order: energy,
               fingerprint, position in MinimaIndex.items

and `look_up` answers inside a kernel with a position in MinimaIndex.items, FRAGMENTED,
NOT_CONVERGED, or MISS: a key not met yet, a certificate with no catalogued minimum, or no
candidate within tolerance.  On a miss the caller takes the full path (pynauty, the MS
test) and, when that finds a catalogued minimum, `learn`s the key, so the next visit is
answered in the kernel.  A key determines its certificate (graph_keys' docstring), and the
candidate test is same_minimum's, in the same order: the answer is the full path's.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.identity.graph_keys import fingerprints_within

FRAGMENTED, NOT_CONVERGED, MISS = -1, -2, -3


@njit(cache=True)
def key_hash(key):
    """64-bit FNV-1a hash of a graph key, shape (N*N,) uint8, as an int64."""
    h = np.uint64(14695981039346656037)
    prime = np.uint64(1099511628211)
    for b in key:
        h = (h ^ np.uint64(b)) * prime
    return np.int64(h)


@njit(cache=True, inline="always")
def first_at_least(values, v):
    """The first position in sorted values (K,) holding v or more (K if none): np.searchsorted's
    left side, written out (numba's np.searchsorted is several implementations to compile on a
    first run)."""
    low = 0
    high = values.shape[0]
    while low < high:
        mid = (low + high) // 2
        if values[mid] < v:
            low = mid + 1
        else:
            high = mid
    return low


@njit(cache=True)
def look_up(connected, gmax, gtol, key, fp, u, slot_hash, slot_keys, slot_cert, cand_start, cand_energy,
            cand_fp, cand_item, energy_tol, geometry_tol):
    """Position in MinimaIndex.items of the catalogued minimum a quenched configuration is, or
    FRAGMENTED (contact graph not connected), NOT_CONVERGED (max|grad| not below gtol), MISS.
    key (N*N,) uint8 and fp (N(N-1)/2,): the configuration's graph key and fingerprint."""
    if not connected:
        return FRAGMENTED
    if not gmax < gtol:
        return NOT_CONVERGED
    h = key_hash(key)
    s = first_at_least(slot_hash, h)
    if s == slot_hash.shape[0] or slot_hash[s] != h:
        return MISS
    for t in range(key.shape[0]):
        if slot_keys[s, t] != key[t]:
            return MISS
    c = slot_cert[s]
    for k in range(cand_start[c], cand_start[c + 1]):
        # minima_index.same_minimum, term for term
        if abs(cand_energy[k] - u) < energy_tol and fingerprints_within(cand_fp[k], fp, geometry_tol):
            return cand_item[k]
    return MISS


@njit(cache=True)
def look_up_block(connected, gs, gtol, keys, fps, us, slot_hash, slot_keys, slot_cert, cand_start, cand_energy,
                  cand_fp, cand_item, energy_tol, geometry_tol):
    """look_up for every configuration of a block: keys (M, N*N), fps (M, F), us, gs (M,) -> (M,)."""
    out = np.empty(keys.shape[0], dtype=np.int64)
    for k in range(keys.shape[0]):
        out[k] = look_up(connected[k], gs[k], gtol, keys[k], fps[k], us[k], slot_hash, slot_keys, slot_cert,
                         cand_start, cand_energy, cand_fp, cand_item, energy_tol, geometry_tol)
    return out


class KnownMinima:
    """The look-up of a MinimaIndex for kernels (see the module docstring).

    index: the composition's MinimaIndex; keys: graph keys (K, N*N) uint8 known to belong
    to certificates, with labels (K,) their certificates."""

    def __init__(self, index, keys: np.ndarray, labels: list[str]):
        self.energy_tol, self.geometry_tol = index.energy_tol, index.geometry_tol
        by_label = index.by_certificate()
        number = {label: c for c, label in enumerate(by_label)}
        self.item_cert = np.zeros(len(index.items), dtype=np.int64)
        self.item_cluster = np.array([getattr(m, "index", 0) for m in index.items], dtype=np.int64)  # catalogue index
        starts, energies, fps, items = [0], [], [], []
        for label, known in by_label.items():
            for k, fp in known:
                self.item_cert[k] = number[label]
                energies.append(index.items[k].energy)
                fps.append(fp)
                items.append(k)
            starts.append(len(items))
        width = fps[0].shape[0] if fps else 0
        self.cand_start = np.asarray(starts, dtype=np.int64)
        self.cand_energy = np.asarray(energies, dtype=np.float64)
        self.cand_fp = np.asarray(fps, dtype=np.float64).reshape(len(items), width)
        self.cand_item = np.asarray(items, dtype=np.int64)
        kept = [(key, number[label]) for key, label in zip(keys, labels) if label in number]
        hashes = np.array([key_hash(key) for key, _ in kept], dtype=np.int64)
        # sorted by hash; of keys sharing a hash the first is kept (the others stay misses)
        _, first = np.unique(hashes, return_index=True)
        self.slot_hash = hashes[first]
        self.slot_keys = (np.array([kept[k][0] for k in first], dtype=np.uint8) if kept
                          else np.zeros((0, 0), dtype=np.uint8))
        self.slot_cert = np.array([kept[k][1] for k in first], dtype=np.int64)

    def arrays(self) -> tuple:
        """The look_up arguments after (connected, gmax, gtol, key, fp, u)."""
        return (self.slot_hash, self.slot_keys, self.slot_cert, self.cand_start, self.cand_energy, self.cand_fp,
                self.cand_item, self.energy_tol, self.geometry_tol)

    def look_up_block(self, connected, gs, gtol, keys, fps, us) -> np.ndarray:
        return look_up_block(connected, gs, gtol, keys, fps, us, *self.arrays())

    def learn(self, key: np.ndarray, position: int) -> None:
        """key (N*N,) uint8 is the graph key of a configuration found to be items[position]."""
        h = key_hash(key)
        s = int(np.searchsorted(self.slot_hash, h))
        if s < self.slot_hash.shape[0] and self.slot_hash[s] == h:
            return          # met before (or a hash collision: that key stays a miss)
        if self.slot_keys.shape[1] != key.shape[0]:
            self.slot_keys = np.zeros((0, key.shape[0]), dtype=np.uint8)
        self.slot_hash = np.insert(self.slot_hash, s, h)
        self.slot_keys = np.insert(self.slot_keys, s, key.astype(np.uint8), axis=0)
        self.slot_cert = np.insert(self.slot_cert, s, self.item_cert[position])
