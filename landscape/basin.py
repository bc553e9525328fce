"""Basin hopping over the MS clusters of one composition.

One chain: from the current minimum, displace every bubble by a Gaussian step
(std `step_size`, sigma_LL), or with probability `swap_probability` swap the
positions of a random S and a random L bubble; minimise (optionally first with
the harmonic centroid pull of energy.energy_gradient_pulled, then without);
classify the minimum against the catalogue; accept it with the Metropolis rule
on U at temperature `temperature` (eps_LL).  A trial that ends in no MS
cluster (unstable, or fragmented) is rejected and counted.

Chains are independent; chain c draws its random numbers from
SeedSequence(seed).spawn(chains)[c], so results depend on the seed and the
number of chains but never on the number of worker processes.
"""
from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, asdict

import numpy as np

from landscape.classify import FRAGMENTED, KNOWN, UNSTABLE, Classifier
from landscape.cluster import Cluster, CompositionEntry, fingerprint, same_minimum
from landscape.minimize import quench_batch
from landscape.potential import Potential


@dataclass(frozen=True)
class HoppingSettings:
    steps: int = 2000                # steps per chain
    chains: int = 8
    step_size: float = 0.35          # sigma_LL
    temperature: float = 0.3         # eps_LL
    swap_probability: float = 0.1
    pull: float = 0.02               # centroid pull before the tight minimisation; 0 = none
    seed: int = 0

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class ChainResult:
    visits: np.ndarray                       # (steps,) catalogue index of the current state; -k for new cluster k
    first_seen: dict = field(default_factory=dict)   # (index, variant) or ("new", k) -> first step reaching it
    new_clusters: list = field(default_factory=list) # Cluster, in order of discovery
    unstable: int = 0
    fragmented: int = 0


def _position(found: list, cluster: Cluster, energy_tol: float, geometry_tol: float) -> int:
    """1-based position of the same minimum (certificate, then cluster.same_minimum) in found, else 0."""
    fp = fingerprint(cluster.positions, cluster.species)
    for k, other in enumerate(found, start=1):
        if other.certificate == cluster.certificate and same_minimum(
                other.energy, fingerprint(other.positions, other.species), cluster.energy, fp,
                energy_tol, geometry_tol):
            return k
    return 0


def run_chain(task) -> ChainResult:
    entry, potential, catalog_settings, hopping, chain, start = task
    seed_seq = np.random.SeedSequence(hopping.seed).spawn(hopping.chains)[chain]
    rng = np.random.default_rng(seed_seq)
    classifier = Classifier(entry, potential, catalog_settings)
    tables = potential.tables()
    gtol = classifier.gradient_tol
    species = start.species.copy()
    x = start.positions.ravel().copy()
    u = start.energy
    current = start.index
    result = ChainResult(np.zeros(hopping.steps, dtype=np.int64))
    small = np.nonzero(species == 0)[0]
    large = np.nonzero(species == 1)[0]
    for step in range(hopping.steps):
        y = x.copy()
        if small.size and large.size and rng.random() < hopping.swap_probability:
            i, j = rng.choice(small), rng.choice(large)
            y[2 * i:2 * i + 2], y[2 * j:2 * j + 2] = x[2 * j:2 * j + 2].copy(), x[2 * i:2 * i + 2].copy()
        else:
            y += rng.normal(0.0, hopping.step_size, y.shape)
        xs, us, gs, _ = quench_batch(y[None, :], species, *tables, gtol, 10000, 0.1, hopping.pull)
        outcome = classifier.classify(xs[0], us[0], gs[0], species)
        if outcome.kind == UNSTABLE:
            result.unstable += 1
        elif outcome.kind == FRAGMENTED:
            result.fragmented += 1
        else:
            if outcome.kind == KNOWN:
                key, state = (outcome.index, outcome.variant), outcome.index
            else:
                k = _position(result.new_clusters, outcome.cluster, classifier.energy_tol, classifier.geometry_tol)
                if k == 0:
                    outcome.cluster.found_by = "basin_hopping"
                    result.new_clusters.append(outcome.cluster)
                    k = len(result.new_clusters)
                key, state = ("new", k), -k
            result.first_seen.setdefault(key, step + 1)
            du = us[0] - u
            if du <= 0.0 or rng.random() < np.exp(-du / hopping.temperature):
                x, u, current = xs[0], us[0], state
        result.visits[step] = current
    return result


@dataclass
class HoppingReport:
    """Merged result of all chains for one composition."""

    settings: HoppingSettings
    visits: np.ndarray                # (chains, steps)
    first_seen: dict                  # key -> earliest step over chains
    new_clusters: list                # distinct minima not in the catalogue (Cluster)
    unstable: int
    fragmented: int
    catalogued: int                   # minima (clusters + variants) in the catalogue

    @property
    def visited_known(self) -> set:
        return {k for k in self.first_seen if k[0] != "new"}

    @property
    def last_new_step(self) -> int:
        return max(self.first_seen.values(), default=0)


def hop(entry: CompositionEntry, potential: Potential, catalog_settings: dict,
        hopping: HoppingSettings, workers: int = 1) -> HoppingReport:
    """Run every chain of one composition and merge them in chain order."""
    starts = entry.clusters
    tasks = [(entry, potential, catalog_settings, hopping, c, starts[c % len(starts)])
             for c in range(hopping.chains)]
    if workers > 1 and hopping.chains > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork")) as pool:
            results = list(pool.map(run_chain, tasks))
    else:
        results = [run_chain(t) for t in tasks]
    energy_tol = catalog_settings.get("energy_tol", 1e-7)
    geometry_tol = catalog_settings.get("geometry_tol", 1e-5)
    first_seen: dict = {}
    new_clusters: list = []
    visits = np.zeros((hopping.chains, hopping.steps), dtype=np.int64)
    for c, r in enumerate(results):
        local_to_global = {}
        for k, cluster in enumerate(r.new_clusters, start=1):
            g = _position(new_clusters, cluster, energy_tol, geometry_tol)
            if g == 0:
                new_clusters.append(cluster)
                g = len(new_clusters)
            local_to_global[k] = g
        visits[c] = [-local_to_global[-v] if v < 0 else v for v in r.visits]
        for key, step in r.first_seen.items():
            if key[0] == "new":
                key = ("new", local_to_global[key[1]])
            first_seen[key] = min(step, first_seen.get(key, step))
    return HoppingReport(hopping, visits, first_seen, new_clusters,
                         sum(r.unstable for r in results), sum(r.fragmented for r in results),
                         len(entry.all_minima()))
