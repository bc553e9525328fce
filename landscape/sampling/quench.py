"""Cluster probabilities by sampling: the quench and basin-hopping protocols.

quench: N bubbles at uniform random positions in a square box of side
    L = sqrt(N pi <sigma^2> / (4 phi)), phi = `packing` (default 0.3, so the
    bubbles cover 30 % of the box); minimise; classify.  Aggregation aid
    (`pull`, default 0.02 eps_LL/sigma_LL^2): a harmonic pull of every bubble
    to the centroid during a first descent, switched off before the tight
    minimisation.  Without it, short-ranged potentials such as (30,50) leave
    most quenches fragmented, because the tail beyond the well is flat; the
    pull shapes the probabilities, so it is recorded with every sample.
basin-hopping: the visit frequencies of basin-hopping chains (landscape.sampling.basin).

Runs are drawn in blocks of BLOCK runs; block b uses SeedSequence(seed).spawn(...)[b],
so a sample depends on its seed and size, never on the number of workers.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from typing import Iterator

import numpy as np

from landscape.sampling.basin import hop
from landscape.optimisation.classify import FRAGMENTED, KNOWN, NEW, Classifier
from landscape.model.records import CompositionEntry, Sample
from landscape.model.composition import species_array
from landscape.errors import InputError
from landscape.optimisation.warmup import QUENCH_SAMPLE, compile_ahead
from landscape.parallel import Pool, stream_tasks
from landscape.potentials.pair import Potential
from landscape.settings import MIN_CLASSIFIED, GrowthSettings, HoppingSettings, QuenchSettings, check_seed, child_rng

BLOCK = 500
PROTOCOLS = ("quench", "basin-hopping")




def check_classified(sample: Sample, min_fraction: float = MIN_CLASSIFIED) -> None:
    """Refuse a sample in which fewer than min_fraction of the runs ended in a catalogued cluster:
    its probabilities would rest on almost nothing (e.g. every run fragmented)."""
    if sample.classified < max(1, min_fraction * sample.runs):
        raise InputError(f"only {sample.classified} of {sample.runs} runs were classified ({sample.n_fragmented} "
                         f"fragmented, {sample.n_unstable} not MS, {sample.n_unknown} MS but not catalogued, "
                         f"{sample.n_not_placed} not placed), below {min_fraction:g} of the runs: not stored "
                         "(--keep-failed stores it anyway)")


def check_sample_name(entry: CompositionEntry, name: str) -> None:
    """A name that is a valid HDF5 group name and not yet taken in the entry."""
    if "/" in name or not name.strip() or name.strip() in (".", "..") or not name.isprintable():
        raise InputError(f"sample name {name!r} is not allowed (no '/', not empty, not '.' or '..')")
    if name in entry.samples:
        raise InputError(f"{entry.name} already has a sample named {name!r}; choose another --name")


def box_side(species: np.ndarray, potential: Potential, packing: float) -> float:
    """Side of the square box (sigma_LL) in which the bubbles cover the area fraction `packing`."""
    d = potential.diameters[species]
    return float(np.sqrt(np.pi * np.sum(d**2) / (4.0 * packing)))


class Tally:
    """Counts outcomes of runs against one composition's n_clusters clusters."""

    def __init__(self, n_clusters: int):
        self.counts = np.zeros(n_clusters, dtype=np.int64)
        self.unstable = self.fragmented = self.unplaced = 0
        self.unknown: list = []
        self.exchange = None             # replica-exchange statistics of an equilibrium chain
        self.batches = None              # (B, n_clusters) counts by batch along an equilibrium chain

    def add(self, outcome):
        if outcome.kind == KNOWN:
            self.counts[outcome.index - 1] += 1
        elif outcome.kind == NEW:
            self.unknown.append(outcome.cluster)
        elif outcome.kind == FRAGMENTED:
            self.fragmented += 1
        else:
            self.unstable += 1

    def add_quenched(self, classifier: Classifier, xs, us, gs, species):
        for outcome in classifier.classify_block(xs, us, gs, species):
            self.add(outcome)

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
        return Sample(name, protocol, parameters, seed, runs, self.counts.copy(), self.unstable,
                      self.fragmented, len(self.unknown), positions, [c.certificate for c in self.unknown],
                      _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), self.unplaced)


@dataclass(frozen=True)
class QuenchBlock:
    """Block `block` of `n_blocks` of a quench sample: `runs` random starts from its own seed."""

    classifier: Classifier
    species: np.ndarray       # (N,)
    seed: int
    block: int
    n_blocks: int
    runs: int
    quench: QuenchSettings


def block_starts(task: QuenchBlock) -> np.ndarray:
    """The block's uniform random starts (runs, 2N), drawn from its own seed."""
    rng = child_rng(task.seed, task.block)
    side = box_side(task.species, task.classifier.potential, task.quench.packing)
    return rng.uniform(0.0, side, (task.runs, 2 * task.species.shape[0]))


def quench_outcomes(task: QuenchBlock) -> list:
    """Worker: the classification Outcome of each run of the block, in run order."""
    xs, us, gs = task.classifier.quench(block_starts(task), task.species, task.quench.pull)
    return task.classifier.classify_block(xs, us, gs, task.species)


def quench_block(task: QuenchBlock) -> Tally:
    tally = Tally(task.classifier.n_clusters)
    for outcome in quench_outcomes(task):
        tally.add(outcome)
    return tally


def quench_blocks(classifier: Classifier, species: np.ndarray, runs: int, seed: int,
                  quench: QuenchSettings) -> Iterator[QuenchBlock]:
    """The blocks of a quench sample of `runs` runs, made as they are taken: the one split every
    quench survey uses."""
    n_blocks = -(-runs // BLOCK)
    return (QuenchBlock(classifier, species, seed, b, n_blocks, min(BLOCK, runs - b * BLOCK), quench)
            for b in range(n_blocks))


def sample_quench(entry: CompositionEntry, potential: Potential, settings: GrowthSettings, runs: int, seed: int,
                  name: str, quench: QuenchSettings = QuenchSettings(), workers: int = 1,
                  progress=None) -> Sample:
    """`runs` quenches from uniform random starts (settings: the catalogue's GrowthSettings).
    progress(k) is called with the number of runs done at each finished block."""
    check_seed(seed)
    classifier = Classifier.for_entry(entry, potential, settings)
    species = species_array(entry.n_s, entry.n_l)
    tasks = quench_blocks(classifier, species, runs, seed, quench)
    total = Tally(len(entry.clusters))
    with Pool(workers) as pool:
        compile_ahead(pool, potential, QUENCH_SAMPLE)     # a first run: the kernels compile side by side
        tallies = stream_tasks(quench_block, tasks, workers,
                               progress=(lambda t: progress(BLOCK)) if progress else None)
        for tally in tallies:
            total.merge(tally)
    parameters = {"packing": quench.packing, "box_side": box_side(species, potential, quench.packing),
                  "pull": quench.pull,
                  "pull_rule": "harmonic pull to the centroid during a first descent, off for the tight minimisation",
                  "block": BLOCK}
    return total.sample(name, "quench", parameters, seed, runs, entry.n)
def hopping_for_runs(runs: int, seed: int, pull: float) -> HoppingSettings:
    """Chains for a basin-hopping sample of about `runs` steps in all: one chain per 1000
    steps, 1 to 8 chains, each of ceil(runs / chains) steps."""
    chains = max(1, min(8, runs // 1000 or 1))
    return HoppingSettings(steps=-(-runs // chains), chains=chains, seed=seed, pull=pull)


def sample_basin_hopping(entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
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
