"""Canonical labels and canonical geometry.

Label: the pynauty certificate (hex) of the contact graph with vertices
coloured by species (partition [S vertices, L vertices], in that order).  Two
clusters of one composition are the same cluster iff their labels are equal;
mirror images therefore share a label.

Canonical geometry (fixed rule, recorded in the catalogue):
  1. vertices in nauty's canonical order (S vertices come first);
  2. centroid at the origin;
  3. rotate so that the first vertex (in that order) farther than 1e-6 from the
     centroid lies on the +x axis;
  4. reflect y -> -y if needed so that the first vertex with |y| > 1e-6 has y > 0;
  5. among the orders that the graph's automorphisms allow, take the
     lexicographically smallest flattened coordinate array (entries compared
     with a 1e-7 tolerance).
"""
from __future__ import annotations

import numpy as np
import pynauty

CANONICAL_GEOMETRY_RULE = __doc__.split("Canonical geometry (fixed rule, recorded in the catalogue):")[1].strip()
_TINY = 1e-6
_LEX_TOL = 1e-7


def nauty_graph(adjacency: np.ndarray, species: np.ndarray) -> pynauty.Graph:
    N = adjacency.shape[0]
    neighbours = {i: [int(j) for j in np.nonzero(adjacency[i])[0] if j > i] for i in range(N)}
    colouring = [set(int(i) for i in np.nonzero(species == s)[0]) for s in (0, 1)]
    colouring = [c for c in colouring if c]
    return pynauty.Graph(N, adjacency_dict=neighbours, vertex_coloring=colouring)


def certificate(adjacency: np.ndarray, species: np.ndarray) -> str:
    """Canonical label of the species-coloured contact graph (hex string)."""
    return pynauty.certificate(nauty_graph(adjacency, species)).hex()


def automorphisms(generators: list[list[int]], N: int) -> list[tuple[int, ...]]:
    """Every element of the group the generators span (N <= ~8: small groups)."""
    identity = tuple(range(N))
    group = {identity}
    frontier = [identity]
    gens = [tuple(g) for g in generators]
    while frontier:
        new = []
        for p in frontier:
            for g in gens:
                q = tuple(g[p[i]] for i in range(N))
                if q not in group:
                    group.add(q)
                    new.append(q)
        frontier = new
    return sorted(group)


def _frame(positions: np.ndarray) -> np.ndarray:
    """Centroid to origin, rotation and reflection by the fixed rule; shape (N, 2)."""
    p = positions - positions.mean(axis=0)
    radii = np.hypot(p[:, 0], p[:, 1])
    far = np.nonzero(radii > _TINY)[0]
    if far.size:
        theta = np.arctan2(p[far[0], 1], p[far[0], 0])
        c, s = np.cos(-theta), np.sin(-theta)
        p = p @ np.array([[c, s], [-s, c]])
    off_axis = np.nonzero(np.abs(p[:, 1]) > _TINY)[0]
    if off_axis.size and p[off_axis[0], 1] < 0:
        p[:, 1] *= -1.0
    return p


def _lex_less(a: np.ndarray, b: np.ndarray) -> bool:
    for u, v in zip(a.ravel(), b.ravel()):
        if u < v - _LEX_TOL:
            return True
        if u > v + _LEX_TOL:
            return False
    return False


def canonical_form(positions: np.ndarray, species: np.ndarray, adjacency: np.ndarray):
    """(label, order, canonical positions).

    positions shape (N, 2); order shape (N,) gives the original index of each
    canonical vertex; canonical positions shape (N, 2) = framed positions[order].
    """
    g = nauty_graph(adjacency, species)
    label = pynauty.certificate(g).hex()
    lab = pynauty.canon_label(g)
    generators = pynauty.autgrp(g)[0]
    N = positions.shape[0]
    best_order, best = None, None
    for auto in automorphisms(generators, N):
        order = np.array([auto[v] for v in lab], dtype=np.int64)
        candidate = _frame(positions[order])
        if best is None or _lex_less(candidate, best):
            best_order, best = order, candidate
    return label, best_order, best
