"""The peripheral gap of the paper's cluster 5 against the well width Delta(m, n).

Reference: among the hyperstatic 3S3L clusters of (12,6) (same mixing rule),
the one with a contact between two small bubbles that both lie on the
convex hull (the periphery); that pair (the most stretched, if several) is
the one that closes for long-ranged attraction.  In
another potential (or size ratio) its closed form is the cluster with the same
certificate, its open form the cluster whose contact graph is the same without
that pair's contact; the pair is carried over by the optimal superposition.
Then, as in the paper,
    delta = (D - dS) / dS,
D the distance of that pair, dS (dL) the mean distance of contacting S-S
(L-L) pairs in that cluster.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.model.records import Cluster, CompositionEntry
from landscape.identity.contacts import distances
from landscape.identity.distance import align
from landscape.errors import InputError
from landscape.potentials.pair import Potential


@dataclass
class GapResult:
    potential: Potential
    index: int            # the cluster in this potential's catalogue
    pair: tuple           # the two small bubbles, in that cluster's stored order
    D: float
    dS: float
    dL: float
    delta_r: float        # Delta R to the (12,6) reference cluster
    form: str             # "closed" (same certificate) or "open" (nearest other certificate, pair open)

    @property
    def delta(self) -> float:
        return (self.D - self.dS) / self.dS

    @property
    def dL_over_dS(self) -> float:
        return self.dL / self.dS


def reference_cluster(entry: CompositionEntry, potential: Potential) -> tuple[Cluster, tuple]:
    """The (12,6) hyperstatic cluster closing on two small peripheral bubbles, and that pair."""
    from scipy.spatial import ConvexHull

    best = None
    for c in entry.clusters:
        if c.contact_class != "hyperstatic":
            continue
        hull = set(ConvexHull(c.positions).vertices.tolist())
        r = distances(c.positions)
        for i in range(c.n):
            for j in range(i + 1, c.n):
                if not (c.adjacency[i, j] and c.species[i] == 0 and c.species[j] == 0 and {i, j} <= hull):
                    continue
                stretch = r[i, j] / potential.r_min[0, 0]
                if best is None or stretch > best[0]:
                    best = (stretch, c, (i, j))
    if best is None:
        raise InputError(f"{entry.name} of the reference potential has no hyperstatic cluster closing on two "
                         "small peripheral bubbles")
    return best[1], best[2]


def _mean_contact(c: Cluster, s: int) -> float:
    r = distances(c.positions)
    mask = c.adjacency & (c.species[:, None] == s) & (c.species[None, :] == s)
    return float(r[mask].mean()) if mask.any() else np.nan


def follow_gap(reference: Cluster, pair: tuple, entry: CompositionEntry, potential: Potential) -> list[GapResult]:
    """The reference cluster in another potential: its closed form (the reference's contact graph, the
    pair in contact) and its open form (the same graph without the pair's contact), where either is
    a catalogued cluster; identified by certificate, the pair located by the optimal superposition."""
    from landscape.identity.labels import certificate

    opened = reference.adjacency.copy()
    opened[pair[0], pair[1]] = opened[pair[1], pair[0]] = 0
    out = []
    for form, cert in (("closed", reference.certificate), ("open", certificate(opened, reference.species))):
        for c in entry.clusters:
            if c.certificate == cert:
                al = align(reference.positions, reference.species, c.positions, c.species)
                i, j = int(al.permutation[pair[0]]), int(al.permutation[pair[1]])
                D = float(np.hypot(*(c.positions[i] - c.positions[j])))
                out.append(GapResult(potential, c.index, (i, j), D, _mean_contact(c, 0), _mean_contact(c, 1),
                                     al.distance, form))
                break
    return out


def entry_for(potential: Potential, key: tuple[int, int], folder: str = "catalogs", workers: int | None = None,
              notice=None) -> CompositionEntry:
    """One composition for a potential: from its catalogue in `folder` when that holds it,
    else grown now (notice(message) is told which)."""
    import os

    from enumerate.grow import grow
    from landscape.storage.hdf5 import default_path, read_catalog
    from landscape.model.composition import NMAX_LIMIT, composition_name

    if sum(key) > NMAX_LIMIT:
        raise InputError(f"composition {composition_name(*key)} has N = {sum(key)} > {NMAX_LIMIT}")
    from landscape.storage.hdf5 import shipped_catalogs

    path = default_path(potential, folder)
    if not os.path.exists(path):     # outside a checkout: the catalogue shipped with the package
        path = shipped_catalogs().get(potential.name(), path)
    if os.path.exists(path):
        catalog = read_catalog(path)
        if key in catalog.entries:
            return catalog.entries[key]
    if notice is not None:
        notice(f"# {path} not found: growing {composition_name(*key)} for {potential.name()} now")
    return grow(potential, sum(key), [key], workers=workers).entries[key]
