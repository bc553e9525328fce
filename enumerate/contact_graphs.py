"""Every contact graph that could be the contact graph of an MS cluster: the candidates of
`clusters certify`, enumerated exhaustively and pruned by necessary conditions.

A candidate is a connected graph on N vertices coloured S and L (the composition's counts),
up to isomorphism, named by the same pynauty certificate as a catalogued cluster's label
(landscape.identity.labels.certificate).  The conditions that prune it hold for the contact
graph (r_ij < r_infl,ij, landscape.identity.contacts) of ANY configuration in mechanical
equilibrium, so they hold for every MS cluster; each rests on two distance bounds
(DistanceBounds):

  contact   a contact is closer than r_infl,ij (the contact rule);
  closest   no pair of an equilibrium of N bubbles is closer than closest_ij.  Cut the cluster
            by the perpendicular bisector of the pair (i, j): the forces across the cut sum to
            zero, every repulsive crossing pair pushes the two sides apart and every attractive
            one pulls with at most F_max (the largest attraction of any species pair, at
            r_infl).  At most floor(N^2/4) pairs cross, so the repulsion of (i, j) is at most
            (floor(N^2/4) - 1) F_max: closest_ij is the distance at which it reaches that.

The conditions, in the order they are applied:
  crowding   the neighbours of a bubble, in angular order about it, are at least
             theta_min apart (law of cosines with the two bounds); the smallest sum over the
             cyclic order of the neighbours' species must not exceed 2 pi (neighbour_angles);
  planarity  two contacts of an equilibrium cannot cross when the bounds forbid it
             (crossing_closeness: checked numerically for the potential); then the contact
             graph has a crossing-free straight-line drawing and is planar.  Where crossing is
             not ruled out, planarity is not used (the record says so).
Counted, not pruned: candidates with at least 2N - 3 contacts, and of those the generically
rigid ones (generically_rigid: the rank of the rigidity matrix at random positions).  A
hypostatic MS cluster has fewer contacts and is held by the tension of non-contact pairs
within the cutoff, so rigidity is not a necessary condition: every candidate is realised
(enumerate.certify), rigid or not.

Only hereditary conditions prune (they hold for every subset of an equilibrium's bubbles), so
the graphs of N = 8 are grown from the uncoloured connected graphs of N = 7 (networkx's atlas
holds every graph up to 7 vertices) by one vertex joined to each non-empty subset: every
connected graph has a vertex whose removal leaves it connected.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
import pynauty
from scipy.optimize import brentq, minimize

from landscape.errors import InputError
from landscape.identity.labels import certificate
from landscape.potentials.pair import Potential
from landscape.settings import CERTIFY_NMAX

# networkx's atlas holds every graph up to this many vertices; N = CERTIFY_NMAX is grown from it
ATLAS_NMAX = 7
# crossing is taken as ruled out when no crossing configuration comes within this factor of the
# closest-approach bounds (the maximisation is numerical)
CROSSING_MARGIN = 0.98


def pair_force(potential: Potential, r: float, a: int, b: int) -> float:
    """dV/dr of the species pair (a, b) at r (eps_LL / sigma_LL): positive where the pair attracts."""
    A, B = potential.coefficients()
    s = potential.sigma[a, b]
    q = s / r
    return float(potential.eps[a, b] * (-potential.m * A * q**potential.m + potential.n * B * q**potential.n) / r)


@dataclass(frozen=True)
class DistanceBounds:
    """The two distance bounds of N bubbles of one potential, each shape (2, 2) by species
    pair (sigma_LL): contact (a contact is closer) and closest (no pair of an equilibrium is
    closer); max_attraction is F_max (eps_LL / sigma_LL)."""

    n: int
    contact: np.ndarray
    closest: np.ndarray
    max_attraction: float

    @classmethod
    def of(cls, potential: Potential, n: int) -> "DistanceBounds":
        contact = np.array(potential.r_inflection, dtype=float)
        f_max = max(pair_force(potential, contact[a, b], a, b) for a in (0, 1) for b in (0, 1))
        push = max(n * n // 4 - 1, 0) * f_max
        closest = np.zeros((2, 2))
        for a in (0, 1):
            for b in (0, 1):
                r_m = potential.r_min[a, b]
                # the repulsion -V'(r) grows without bound as r -> 0 and is 0 at r_m
                lo = r_m * 0.05
                closest[a, b] = brentq(lambda r: -pair_force(potential, r, a, b) - push, lo, r_m)
        return cls(n, contact, closest, float(f_max))


def neighbour_angles(bounds: DistanceBounds) -> np.ndarray:
    """theta[a, b, c] (radians), shape (2, 2, 2): the smallest angle, seen from a bubble of
    species a, between two of its contacts of species b and c.  With r1 = r_ab, r2 = r_ac in
    [closest, contact) and r_bc >= closest_bc, cos(theta) <= (r1^2 + r2^2 - closest_bc^2) /
    (2 r1 r2); that bound is largest on the box's corners (c1, c2), (c1, d2), (d1, c2)."""
    c, d = bounds.contact, bounds.closest
    theta = np.zeros((2, 2, 2))
    for a, b, e in itertools.product((0, 1), repeat=3):
        D2 = d[b, e] ** 2
        cos_max = max((r1 * r1 + r2 * r2 - D2) / (2.0 * r1 * r2)
                      for r1, r2 in ((c[a, b], c[a, e]), (c[a, b], d[a, e]), (d[a, b], c[a, e])))
        theta[a, b, e] = math.acos(min(1.0, max(-1.0, cos_max)))
    return theta


def smallest_turn(theta_a: np.ndarray, n_s: int, n_l: int) -> float:
    """The smallest sum of the angular gaps between cyclically consecutive neighbours of one
    bubble, over every cyclic order of n_s S and n_l L neighbours (theta_a = theta[a], shape
    (2, 2)).  With b species boundaries (even, 2 <= b <= 2 min(n_s, n_l)) the order has
    n_s - b/2 SS gaps, n_l - b/2 LL gaps and b SL gaps; the sum is linear in b."""
    k = n_s + n_l
    if k < 2:
        return 0.0
    if n_s == 0:
        return k * theta_a[1, 1]
    if n_l == 0:
        return k * theta_a[0, 0]
    sums = [(n_s - b // 2) * theta_a[0, 0] + (n_l - b // 2) * theta_a[1, 1] + b * theta_a[0, 1]
            for b in (2, 2 * min(n_s, n_l))]
    return min(sums)


def crowded(adjacency: np.ndarray, species: np.ndarray, theta: np.ndarray) -> bool:
    """Does some bubble have more contacts than fit around it (smallest_turn > 2 pi)?"""
    for i in range(adjacency.shape[0]):
        nb = species[adjacency[i].astype(bool)]
        n_l = int(nb.sum())
        if smallest_turn(theta[species[i]], nb.size - n_l, n_l) > 2.0 * math.pi + 1e-12:
            return True
    return False


def _crossing_scores(params: np.ndarray, c_ac: float, c_bd: float, d_sides) -> np.ndarray:
    """min over the four sides of side / closest_side for diagonals A-C and B-D crossing at the
    origin; params shape (K, 5) of (u, t, v, w, phi) in [0, 1]^4 x [0, pi] (clipped there):
    |AC| = u c_ac split t : 1 - t at the crossing, |BD| = v c_bd split w : 1 - w, phi the angle
    between them.  A = (-a, 0), C = (a', 0), B = b (cos phi, sin phi), D = -b' (cos phi, sin phi)."""
    return np.minimum.reduce(_crossing_sides(params, c_ac, c_bd, d_sides))


def _sides(q: np.ndarray, c_ac: float, c_bd: float, d_sides) -> np.ndarray:
    """The four sides over their closest-approach bounds, shape (4,), of one (u, t, v, w, phi)."""
    return np.array([side[0] for side in _crossing_sides(q[None, :], c_ac, c_bd, d_sides)])


def _crossing_sides(params: np.ndarray, c_ac: float, c_bd: float, d_sides) -> list:
    """AB, BC, CD, DA over their closest-approach bounds for params (K, 5) (see _crossing_scores)."""
    p = np.clip(params, 0.0, [1.0, 1.0, 1.0, 1.0, math.pi])
    u, t, v, w, phi = p.T
    a, a2 = u * t * c_ac, u * (1.0 - t) * c_ac
    b, b2 = v * w * c_bd, v * (1.0 - w) * c_bd
    cos, sin = np.cos(phi), np.sin(phi)
    return [np.hypot(-a - b * cos, b * sin) / d_sides[0], np.hypot(b * cos - a2, b * sin) / d_sides[1],
            np.hypot(a2 + b2 * cos, b2 * sin) / d_sides[2], np.hypot(-b2 * cos + a, b2 * sin) / d_sides[3]]


def _square_colourings() -> list[tuple]:
    """The species (s_A, s_B, s_C, s_D) of a quadrilateral's corners in cyclic order, one per
    class under its eight symmetries (the problem is the same for each member of a class)."""
    def images(t):
        for k in range(4):
            r = t[k:] + t[:k]
            yield r
            yield r[::-1]
    return sorted({min(images(t)) for t in itertools.product((0, 1), repeat=4)})


def crossing_closeness(bounds: DistanceBounds, seed: int = 0, samples: int = 50_000, starts: int = 8) -> float:
    """How close two contacts (A-C and B-D, four distinct bubbles, any species) can come to
    crossing in an equilibrium: the largest smallest ratio of each of the four sides of the
    quadrilateral ABCD to its closest-approach bound, over crossing configurations with both
    diagonals at most their contact bound, over every assignment of species.  Found by a
    random search, then from its best `starts` points the smooth form (maximise z with every
    side ratio >= z) by SLSQP.  Below 1 crossing is impossible; the search is numerical, so
    crossing is taken as ruled out (and planarity applied) only below CROSSING_MARGIN."""
    c, d = bounds.contact, bounds.closest
    rng = np.random.default_rng(seed)
    best = 0.0
    box = [(0.0, 1.0)] * 4 + [(0.0, math.pi), (0.0, None)]
    for sa, sb, sc, sd in _square_colourings():
        c_ac, c_bd = c[sa, sc], c[sb, sd]
        d_sides = (d[sa, sb], d[sb, sc], d[sc, sd], d[sd, sa])
        p = rng.random((samples, 5)) * np.array([1.0, 1.0, 1.0, 1.0, math.pi])
        scores = _crossing_scores(p, c_ac, c_bd, d_sides)
        best = max(best, float(scores.max()))
        for start in p[np.argsort(scores)[-starts:]]:
            x0 = np.append(start, _crossing_scores(start[None, :], c_ac, c_bd, d_sides)[0])
            res = minimize(lambda y: -y[5], x0, method="SLSQP", bounds=box,
                           constraints=[{"type": "ineq", "fun": lambda y: _sides(y[:5], c_ac, c_bd, d_sides) - y[5]}],
                           options={"ftol": 1e-12, "maxiter": 300})
            best = max(best, float(_crossing_scores(res.x[None, :5], c_ac, c_bd, d_sides)[0]))
    return float(best)


def generically_rigid(adjacency: np.ndarray, seed: int = 0) -> bool:
    """Is the graph generically rigid in 2D?  The rank of its rigidity matrix (one row per
    edge, shape (E, 2N)) at random positions is 2N - 3 exactly when it is; a draw that is
    not generic can only lower the rank, so the larger of two draws is taken."""
    N = adjacency.shape[0]
    if N < 2:
        return True
    i, j = np.nonzero(np.triu(adjacency, 1))
    if i.size < 2 * N - 3:
        return False
    rng = np.random.default_rng(seed)
    rank = 0
    for _ in range(2):
        p = rng.random((N, 2))
        R = np.zeros((i.size, 2 * N))
        d = p[i] - p[j]
        rows = np.arange(i.size)
        R[rows, 2 * i], R[rows, 2 * i + 1] = d[:, 0], d[:, 1]
        R[rows, 2 * j], R[rows, 2 * j + 1] = -d[:, 0], -d[:, 1]
        rank = max(rank, int(np.linalg.matrix_rank(R)))
    return rank == 2 * N - 3


def _nauty(adjacency: np.ndarray) -> pynauty.Graph:
    N = adjacency.shape[0]
    return pynauty.Graph(N, adjacency_dict={i: [int(j) for j in np.nonzero(adjacency[i])[0] if j > i]
                                            for i in range(N)})


def connected_graphs(n: int) -> list[np.ndarray]:
    """Every connected graph on n vertices (1 <= n <= CERTIFY_NMAX) up to isomorphism, as
    boolean adjacency matrices (n, n)."""
    if not 1 <= n <= CERTIFY_NMAX:
        raise InputError(f"contact graphs are enumerated for 1 <= N <= {CERTIFY_NMAX}, got N = {n}")
    if n <= ATLAS_NMAX:
        return [nx.to_numpy_array(g, dtype=bool) for g in nx.graph_atlas_g()
                if g.number_of_nodes() == n and nx.is_connected(g)]
    seen, out = set(), []
    for small in connected_graphs(n - 1):
        for mask in range(1, 2 ** (n - 1)):
            adj = np.zeros((n, n), dtype=bool)
            adj[:n - 1, :n - 1] = small
            joined = np.array([(mask >> k) & 1 for k in range(n - 1)], dtype=bool)
            adj[n - 1, :n - 1] = joined
            adj[:n - 1, n - 1] = joined
            key = pynauty.certificate(_nauty(adj))
            if key not in seen:
                seen.add(key)
                out.append(adj)
    return out


def colourings(adjacency: np.ndarray, n_s: int) -> list[np.ndarray]:
    """The distinct ways to make n_s of the graph's vertices S (the rest L), up to the graph's
    automorphisms: one species vector (N,) per orbit of n_s-subsets."""
    N = adjacency.shape[0]
    generators = pynauty.autgrp(_nauty(adjacency))[0]
    subsets = [frozenset(s) for s in itertools.combinations(range(N), n_s)]
    parent = {s: s for s in subsets}

    def find(s):
        while parent[s] is not s:
            parent[s] = parent[parent[s]]
            s = parent[s]
        return s

    for g in generators:
        for s in subsets:
            a, b = find(s), find(frozenset(g[v] for v in s))
            if a is not b:
                parent[a] = b
    reps = sorted({find(s) for s in subsets}, key=sorted)
    out = []
    for s in reps:
        species = np.ones(N, dtype=np.int64)
        species[list(s)] = 0
        out.append(species)
    return out


@dataclass
class Candidate:
    """One candidate contact graph: adjacency (N, N) bool with the S vertices first, species
    (N,), its label (the certificate a catalogued cluster with this contact graph has), and
    whether it has at least 2N - 3 contacts and is generically rigid."""

    adjacency: np.ndarray
    species: np.ndarray
    label: str
    contacts: int
    rigid: bool


@dataclass
class CandidateSet:
    """The candidates of one composition and the counts at each stage: connected coloured
    graphs, those not crowded, those planar (the candidates; = not crowded when planarity is
    not applied), with >= 2N - 3 contacts, generically rigid; and the minimally rigid (Laman:
    2N - 3 contacts, rigid) among the connected graphs and among the candidates."""

    n_s: int
    n_l: int
    planarity_applied: bool
    crossing_closeness: float
    counts: dict = field(default_factory=dict)
    candidates: list = field(default_factory=list)

    @property
    def labels(self) -> set:
        return {c.label for c in self.candidates}


def _ordered(adjacency: np.ndarray, species: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The graph with its S vertices first (stable)."""
    order = np.argsort(species, kind="stable")
    return adjacency[np.ix_(order, order)], species[order]


def candidate_sets(potential: Potential, n: int, compositions: list[tuple[int, int]] | None = None,
                   seed: int = 0) -> list[CandidateSet]:
    """The CandidateSet of each composition (n_S, n_L) of N = n (default: all n + 1)."""
    compositions = compositions or [(n - k, k) for k in range(n + 1)]
    bounds = DistanceBounds.of(potential, n)
    theta = neighbour_angles(bounds)
    closeness = crossing_closeness(bounds, seed) if n >= 4 else 0.0
    planarity = closeness < CROSSING_MARGIN
    graphs = connected_graphs(n)
    planar = [nx.check_planarity(nx.from_numpy_array(g.astype(np.int8)))[0] for g in graphs]
    # colour-blind properties, once per graph
    contacts = [int(np.triu(g, 1).sum()) for g in graphs]
    rigids = [generically_rigid(g, seed) for g in graphs]
    lamans = [c == 2 * n - 3 and r for c, r in zip(contacts, rigids)]
    out = []
    for n_s, n_l in compositions:
        s = CandidateSet(n_s, n_l, planarity, closeness, {"connected": 0, "uncrowded": 0, "planar": 0, "iso_or_more": 0,
                                                          "rigid": 0, "laman_connected": 0, "laman": 0})
        for g, is_planar, edges, rigid, laman in zip(graphs, planar, contacts, rigids, lamans):
            for species in colourings(g, n_s):
                s.counts["connected"] += 1
                s.counts["laman_connected"] += laman
                if crowded(g, species, theta):
                    continue
                s.counts["uncrowded"] += 1
                if planarity and not is_planar:
                    continue
                s.counts["planar"] += 1
                adj, sp = _ordered(g, species)
                s.counts["iso_or_more"] += edges >= 2 * n - 3
                s.counts["rigid"] += rigid
                s.counts["laman"] += laman
                s.candidates.append(Candidate(adj, sp, certificate(adj, sp), edges, rigid))
        s.candidates.sort(key=lambda c: c.label)
        out.append(s)
    return out


def laman_count(n: int) -> int:
    """How many connected graphs on n vertices are minimally rigid (2n - 3 edges, generically
    rigid: Laman graphs), uncoloured and unpruned; OEIS A227117 counts them."""
    return sum(1 for g in connected_graphs(n)
               if int(np.triu(g, 1).sum()) == 2 * n - 3 and generically_rigid(g))
