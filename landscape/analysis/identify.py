"""Which catalogued cluster is a user's configuration?  (`clusters identify`)

Each configuration (positions in sigma_LL after --scale) is relaxed with the catalogue's
minimiser, or taken as it is, then judged by the MS test and looked up with the same-minimum
rule.  Answers: a catalogued cluster (index, variant), an MS minimum missing from the
catalogue (a finding), or why it is not an MS cluster (not a minimum, a saddle, marginal,
fragmented).  Delta R to the matched cluster is reported before and after relaxing, and a hint
is given when the nearest-neighbour distances are far from contact (wrong units).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landscape.optimisation.classify import KNOWN, NEW, Classifier
from landscape.model.records import Catalog
from landscape.model.composition import composition_name
from landscape.storage.coordinates import closest_pair
from landscape.identity.distance import align
from landscape.potentials.energy import energy_gradient
from landscape.errors import InputError
from landscape.optimisation.minimize import max_abs


@dataclass
class Identification:
    composition: str
    kind: str                  # known / new / fragmented / unstable
    index: int = 0
    variant: int = 0
    verdict: str = ""          # the MS test's verdict when not MS
    delta_r_before: float = np.nan
    delta_r_after: float = np.nan
    energy: float = np.nan
    cluster: object = None     # the new Cluster, for kind 'new'
    hint: str = ""


def units_hint(positions: np.ndarray, species: np.ndarray, potential) -> str:
    """A hint when the nearest-neighbour distances are far from the contact distance r_m."""
    d = np.sqrt(((positions[:, None] - positions[None]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    ratio = float(np.median(d.min(axis=1) / potential.r_min[species, species]))
    if 0.7 < ratio < 1.5:
        return ""
    return (f"nearest-neighbour distances are {ratio:.3g} x the contact distance r_m: the coordinates look "
            f"like they are not in sigma_LL units (try --scale {1 / ratio:.3g})")


def identify(catalog: Catalog, positions: np.ndarray, species: np.ndarray, relax: bool = True) -> Identification:
    """positions (N, 2) in sigma_LL, species (N,)."""
    n_s = int(np.count_nonzero(species == 0))
    key = (n_s, len(species) - n_s)
    name = composition_name(*key)
    if key not in catalog.entries:
        raise InputError(f"the catalogue has no composition {name} (N = {len(species)})")
    entry = catalog.entries[key]
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    x = positions.ravel().astype(float)
    hint = units_hint(positions, species, catalog.potential)
    i, j, r2 = closest_pair(positions)
    grad = np.empty_like(x)
    u = energy_gradient(x, species, *catalog.potential.tables(), grad) if r2 > 0.0 else math.inf
    if not math.isfinite(u):   # not a configuration any minimiser can start from
        raise InputError(f"the energy of the {name} configuration is not finite: bubbles {i + 1} and {j + 1} "
                         f"are {math.sqrt(r2):.3g} sigma_LL apart")
    if relax:
        xs, us, gs = classifier.quench(x[None, :], species)
        y, u, g = xs[0], us[0], gs[0]
    else:
        y, g = x, max_abs(grad)
    outcome = classifier.classify(y, u, g, species)
    result = Identification(name, outcome.kind, energy=float(u), verdict=outcome.verdict, hint=hint)
    target = None
    if outcome.kind == KNOWN:
        result.index, result.variant = outcome.index, outcome.variant
        target = next(c for c in entry.all_minima() if (c.index, c.variant) == (outcome.index, outcome.variant))
    elif outcome.kind == NEW:
        result.cluster = outcome.cluster
        result.cluster.found_by = "identify"
        target = outcome.cluster
    if target is not None:
        result.delta_r_before = align(target.positions, target.species, positions, species).distance
        result.delta_r_after = align(target.positions, target.species, y.reshape(-1, 2), species).distance
    return result
