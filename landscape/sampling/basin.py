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

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from landscape.identity import known_minima
from landscape.optimisation.classify import FRAGMENTED, KNOWN, UNSTABLE, Classifier
from landscape.model.records import CompositionEntry
from landscape.identity.graph_keys import block_keys
from landscape.identity.known_minima import look_up
from landscape.identity.minima_index import MinimaIndex
from landscape.optimisation.minimize import quench
from landscape.optimisation.warmup import dimer_classifier, group
from landscape.parallel import Pool
from landscape.potentials.pair import Potential
from landscape.settings import GrowthSettings, HoppingSettings, child_rng


@dataclass(frozen=True)
class ChainTask:
    """One basin-hopping chain: its number (which fixes its seed) and its start."""

    classifier: Classifier
    hopping: HoppingSettings
    chain: int
    start_positions: np.ndarray    # (N, 2)
    species: np.ndarray            # (N,)
    start_energy: float
    start_index: int


@dataclass
class ChainResult:
    visits: np.ndarray                       # (steps,) catalogue index of the current state; -k for new cluster k
    first_seen: dict = field(default_factory=dict)   # (index, variant) or ("new", k) -> first step reaching it
    new_clusters: list = field(default_factory=list) # Cluster, in order of discovery
    unstable: int = 0
    fragmented: int = 0


@njit(cache=True)
def hop_until_miss(x, u, current, step, rng, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull,
                   newton_from, step_size, temperature, swap_probability, r_contact, slot_hash, slot_keys, slot_cert,
                   cand_start, cand_energy, cand_fp, cand_item, energy_tol, geometry_tol, item_cluster, visits,
                   first_step, rejected):
    """Steps step, step + 1, ... of one chain from minimum x (2N,) of energy u (catalogue index
    `current`), in the kernel as long as each quench ends fragmented, unconverged or in a
    catalogued minimum (landscape.identity.known_minima.look_up); writes visits (steps,), first_step
    (the first step, 1-based, reaching each item of the index; 0: none) and rejected
    ([unstable, fragmented] counts).  Returns at the first other quench, for the caller to
    classify: (step, x, u, current, quenched y, its U, its max|grad|); step = len(visits)
    when the chain ended without one.  The steps are run_chain's, draw for draw."""
    small = np.nonzero(species == 0)[0]
    large = np.nonzero(species == 1)[0]
    while step < visits.shape[0]:
        y = x.copy()
        if small.size and large.size and rng.random() < swap_probability:
            i = small[rng.integers(0, small.size)]
            j = large[rng.integers(0, large.size)]
            y[2 * i], y[2 * i + 1], y[2 * j], y[2 * j + 1] = x[2 * j], x[2 * j + 1], x[2 * i], x[2 * i + 1]
        else:
            y += rng.normal(0.0, step_size, y.shape)
        y, uy, gy, _ = quench(y, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull, newton_from)
        connected, keys, _, fps, _ = block_keys(y.reshape((1, y.shape[0])), species, r_contact)
        code = look_up(connected[0], gy, gtol, keys[0], fps[0] if connected[0] else np.empty(0), uy,
                       slot_hash, slot_keys, slot_cert, cand_start, cand_energy, cand_fp, cand_item, energy_tol,
                       geometry_tol)
        if code == known_minima.MISS:
            return step, x, u, current, y, uy, gy
        if code == known_minima.NOT_CONVERGED:
            rejected[0] += 1
        elif code == known_minima.FRAGMENTED:
            rejected[1] += 1
        else:
            if first_step[code] == 0:
                first_step[code] = step + 1
            du = uy - u
            if du <= 0.0 or rng.random() < np.exp(-du / temperature):
                x, u, current = y, uy, item_cluster[code]
        visits[step] = current
        step += 1
    return step, x, u, current, x, u, 0.0


def run_chain(task: ChainTask) -> ChainResult:
    """One chain: the kernel runs every step whose quench it can classify; the others (a minimum
    not catalogued, a graph key not met yet) are classified here and accepted or rejected with
    the same draws."""
    hopping, classifier = task.hopping, task.classifier
    rng = child_rng(hopping.seed, task.chain)
    species = np.asarray(task.species, dtype=np.int64)
    known = classifier.known()
    m = classifier.minimiser
    items = classifier.index.items
    first_step = np.zeros(len(items), dtype=np.int64)
    rejected = np.zeros(2, dtype=np.int64)
    result = ChainResult(np.zeros(hopping.steps, dtype=np.int64))
    found = MinimaIndex(classifier.settings.energy_tol, classifier.settings.geometry_tol)
    first_seen: dict = {}
    x = np.ascontiguousarray(task.start_positions, dtype=np.float64).ravel().copy()
    u = float(task.start_energy)
    current = task.start_index
    step = 0
    while step < hopping.steps:
        step, x, u, current, y, uy, gy = hop_until_miss(
            x, u, current, step, rng, species, *classifier.potential.tables(), m.gradient_tol, m.max_iterations,
            m.max_step, hopping.pull, m.newton_from, hopping.step_size, hopping.temperature, hopping.swap_probability,
            classifier.potential.r_inflection, *known.arrays(), known.item_cluster, result.visits, first_step, rejected)
        if step == hopping.steps:
            break
        outcome = classifier.classify(y, uy, gy, species)
        if outcome.kind == UNSTABLE:
            result.unstable += 1
        elif outcome.kind == FRAGMENTED:
            result.fragmented += 1
        else:
            if outcome.kind == KNOWN:
                key, state = (outcome.index, outcome.variant), outcome.index
            else:
                position, added = found.add(outcome.cluster)
                if added:
                    outcome.cluster.found_by = "basin_hopping"
                k = position + 1
                key, state = ("new", k), -k
            first_seen.setdefault(key, step + 1)
            du = uy - u
            if du <= 0.0 or rng.random() < np.exp(-du / hopping.temperature):
                x, u, current = y, uy, state
        result.visits[step] = current
        step += 1
    for k in np.nonzero(first_step)[0]:
        key = (items[k].index, items[k].variant)
        first_seen[key] = min(int(first_step[k]), first_seen.get(key, hopping.steps + 1))
    # in order of the first visit, as one step-by-step loop would have met them
    result.first_seen = dict(sorted(first_seen.items(), key=lambda item: item[1]))
    result.unstable += int(rejected[0])
    result.fragmented += int(rejected[1])
    result.new_clusters = found.items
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


def chain_tasks(entry: CompositionEntry, classifier: Classifier, hopping: HoppingSettings) -> list[ChainTask]:
    """The chains of one composition, chain c started from cluster c mod K."""
    starts = entry.clusters
    tasks = []
    for c in range(hopping.chains):
        s = starts[c % len(starts)]
        tasks.append(ChainTask(classifier, hopping, c, s.positions, s.species, s.energy, s.index))
    return tasks


def merge_chains(entry: CompositionEntry, settings: GrowthSettings, hopping: HoppingSettings,
                 results: list[ChainResult]) -> HoppingReport:
    """The chains' results, merged in chain order."""
    merged = MinimaIndex(settings.energy_tol, settings.geometry_tol)
    first_seen: dict = {}
    visits = np.zeros((hopping.chains, hopping.steps), dtype=np.int64)
    for c, r in enumerate(results):
        local_to_global = {k: merged.add(cluster)[0] + 1 for k, cluster in enumerate(r.new_clusters, start=1)}
        visits[c] = [-local_to_global[-v] if v < 0 else v for v in r.visits]
        for key, step in r.first_seen.items():
            if key[0] == "new":
                key = ("new", local_to_global[key[1]])
            first_seen[key] = min(step, first_seen.get(key, step))
    return HoppingReport(hopping, visits, first_seen, merged.items,
                         sum(r.unstable for r in results), sum(r.fragmented for r in results),
                         len(entry.all_minima()))


def hop(entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
        hopping: HoppingSettings, workers: int = 1) -> HoppingReport:
    """Run every chain of one composition and merge them in chain order.
    settings: the catalogue's (minimiser, MS test, same-minimum rule)."""
    tasks = chain_tasks(entry, Classifier.for_entry(entry, potential, settings), hopping)
    with Pool(workers) as pool:
        results = list(pool.map(run_chain, tasks, chunksize=1))
    return merge_chains(entry, settings, hopping, results)


# the warm-up group of basin hopping (landscape.optimisation.warmup): one step of one chain on the
# dimer, with the argument types of every chain
@group("hop", ("landscape.sampling.basin:hop_until_miss",))
def _compile_hop(potential: Potential) -> None:
    classifier, x, u, species = dimer_classifier(potential)
    run_chain(ChainTask(classifier, HoppingSettings(steps=1, chains=1), 0, x.reshape(-1, 2), species, u, 1))
