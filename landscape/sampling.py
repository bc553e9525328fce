"""Cluster probabilities by sampling: the quench and basin-hopping protocols.

quench: N bubbles at uniform random positions in a square box of side
    L = sqrt(N pi <sigma^2> / (4 phi)), phi = `packing` (default 0.3, so the
    bubbles cover 30 % of the box); minimise; classify.  Aggregation aid
    (`pull`, default 0.02 eps_LL/sigma_LL^2): a harmonic pull of every bubble
    to the centroid during a first descent, switched off before the tight
    minimisation.  Without it, short-ranged potentials such as (30,50) leave
    most quenches fragmented, because the tail beyond the well is flat; the
    pull shapes the probabilities, so it is recorded with every sample.
basin-hopping: the visit frequencies of basin-hopping chains (landscape.basin).

Runs are drawn in blocks of BLOCK runs; block b uses SeedSequence(seed).spawn(...)[b],
so a sample depends on its seed and size, never on the number of workers.
"""
from __future__ import annotations

import datetime as _dt
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from landscape.basin import HoppingSettings, hop
from landscape.classify import FRAGMENTED, KNOWN, NEW, Classifier
from landscape.cluster import CompositionEntry, Sample
from landscape.composition import species_array
from landscape.minimize import quench_batch
from landscape.potential import Potential

BLOCK = 500
PROTOCOLS = ("quench", "basin-hopping")


def box_side(species: np.ndarray, potential: Potential, packing: float) -> float:
    d = potential.diameters[species]
    return float(np.sqrt(np.pi * np.sum(d**2) / (4.0 * packing)))


class Tally:
    """Counts outcomes of runs against one composition's catalogue."""

    def __init__(self, entry: CompositionEntry):
        self.counts = np.zeros(len(entry.clusters), dtype=np.int64)
        self.unstable = self.fragmented = self.unplaced = 0
        self.unknown: list = []

    def add(self, outcome):
        if outcome.kind == KNOWN:
            self.counts[outcome.index - 1] += 1
        elif outcome.kind == NEW:
            self.unknown.append(outcome.cluster)
        elif outcome.kind == FRAGMENTED:
            self.fragmented += 1
        else:
            self.unstable += 1

    def merge(self, other: "Tally"):
        self.counts += other.counts
        self.unstable += other.unstable
        self.fragmented += other.fragmented
        self.unplaced += other.unplaced
        self.unknown += other.unknown

    def sample(self, name, protocol, parameters, seed, runs, n) -> Sample:
        positions = np.array([c.positions for c in self.unknown]).reshape(-1, n, 2)
        if self.unplaced:
            parameters = dict(parameters, runs_not_placed=self.unplaced)
        return Sample(name, protocol, parameters, seed, runs, self.counts.copy(), self.unstable + self.unplaced,
                      self.fragmented, len(self.unknown), positions, [c.certificate for c in self.unknown],
                      _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))


def _quench_block(task) -> Tally:
    entry, potential, settings, seed, block, n_blocks, runs, packing, pull = task
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(n_blocks)[block])
    species = species_array(entry.n_s, entry.n_l)
    side = box_side(species, potential, packing)
    starts = rng.uniform(0.0, side, (runs, 2 * species.shape[0]))
    classifier = Classifier(entry, potential, settings)
    xs, us, gs, _ = quench_batch(starts, species, *potential.tables(), classifier.gradient_tol, 10000, 0.1, pull)
    tally = Tally(entry)
    for x, u, g in zip(xs, us, gs):
        tally.add(classifier.classify(x, u, g, species))
    return tally


def sample_quench(entry: CompositionEntry, potential: Potential, settings: dict, runs: int, seed: int,
                  name: str, packing: float = 0.3, pull: float = 0.02, workers: int = 1,
                  progress=None) -> Sample:
    n_blocks = -(-runs // BLOCK)
    sizes = [min(BLOCK, runs - b * BLOCK) for b in range(n_blocks)]
    tasks = [(entry, potential, settings, seed, b, n_blocks, sizes[b], packing, pull) for b in range(n_blocks)]
    total = Tally(entry)
    if workers > 1 and n_blocks > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork")) as pool:
            for tally in pool.map(_quench_block, tasks):
                total.merge(tally)
                if progress:
                    progress(BLOCK)
    else:
        for task in tasks:
            total.merge(_quench_block(task))
            if progress:
                progress(BLOCK)
    species = species_array(entry.n_s, entry.n_l)
    parameters = {"packing": packing, "box_side": box_side(species, potential, packing), "pull": pull,
                  "pull_rule": "harmonic pull to the centroid during a first descent, off for the tight minimisation",
                  "block": BLOCK}
    return total.sample(name, "quench", parameters, seed, runs, entry.n)


def sample_basin_hopping(entry: CompositionEntry, potential: Potential, settings: dict,
                         hopping: HoppingSettings, name: str, workers: int = 1) -> Sample:
    """Occupation frequencies of the basin-hopping chains (every step counts once)."""
    report = hop(entry, potential, settings, hopping, workers)
    counts = np.zeros(len(entry.clusters), dtype=np.int64)
    positive = report.visits[report.visits > 0]
    np.add.at(counts, positive - 1, 1)
    unknown = report.new_clusters
    sample = Sample(name, "basin-hopping", hopping.as_dict(), hopping.seed, int(report.visits.size), counts,
                    n_unstable=0, n_fragmented=0, n_unknown=int(np.count_nonzero(report.visits < 0)),
                    unknown_positions=np.array([c.positions for c in unknown]).reshape(-1, entry.n, 2),
                    unknown_certificates=[c.certificate for c in unknown],
                    created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    sample.parameters["rejected_unstable_trials"] = report.unstable
    sample.parameters["rejected_fragmented_trials"] = report.fragmented
    return sample
