"""Exhaustive growth: every MS cluster of size N from every MS cluster of size N - 1.

Start from the three dimers (SS, SL, LL at r_m).  For each composition
(n_S, n_L) at size N, take every minimum (representatives and variants) of
(n_S - 1, n_L) and add an S, and of (n_S, n_L - 1) and add an L, at every
candidate site of sites.py; reject overlaps; minimise; keep what passes the MS
test of landscape.optimisation.stability; identify by certificate, keeping minima that
share a certificate but differ in geometry as variants.

Results do not depend on the number of workers: tasks are formed and merged
in a fixed order, and each candidate is minimised independently.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enumerate.sites import contact_sites, overlaps
from landscape.optimisation.classify import Relaxer, relax
from landscape.optimisation.warmup import compile_ahead
from landscape.model.records import (Catalog, Cluster, CompositionEntry, empty_stats, index_minima, minima_arrays,
                               minima_from_arrays)
from landscape.model.composition import compositions_of, species_array
from landscape.errors import InputError
from landscape.identity.minima_index import MinimaIndex, fingerprint_of_minimum, keep_fingerprint
from landscape.parallel import Pool
from landscape.potentials.pair import Potential
from landscape.settings import NMAX_DEFAULT, GrowthSettings


@dataclass(frozen=True)
class GrowTask:
    """Every candidate from one parent minimum and one added species."""

    positions: np.ndarray      # (N-1, 2) the parent, canonical geometry
    species: np.ndarray        # (N-1,)
    new_species: int           # 0 = S, 1 = L
    potential: Potential
    settings: GrowthSettings


def grow_from_parent(task: GrowTask):
    """Worker: (rejection counts, the MS clusters reached, in order of first arrival, as
    cluster.minima_arrays, their fingerprints (K, N(N-1)/2), how many candidates reached each)
    for one parent and one added species."""
    positions, species, potential, settings = task.positions, task.species, task.potential, task.settings
    r_min = potential.r_min
    counts = empty_stats()
    found = []
    child_species = np.append(species, task.new_species).astype(np.int64)
    relax_child = Relaxer(child_species, potential, settings)
    sites = contact_sites(positions, species, task.new_species, r_min, settings.single_directions)
    overlapping = overlaps(sites, positions, species, task.new_species, r_min, settings.overlap_factor)
    for site, overlap in zip(sites, overlapping):
        counts["candidates"] += 1
        if overlap:
            counts["overlap"] += 1
            continue
        counts["minimisations"] += 1
        verdict, cluster = relax_child(np.concatenate([positions.ravel(), site]))
        if cluster is None:
            counts[verdict] += 1
        else:
            found.append(cluster)
    # the Relaxer answers a minimum met again with the same Cluster object: send each once with its
    # count, and its fingerprint, so that the parent's merge (one process for all workers) does
    # the least work; stacked arrays, as the file holds them, pickle in a fraction of the time
    # of Cluster objects (some fifteen small objects each)
    reached: dict[int, list] = {}
    for cluster in found:
        reached.setdefault(id(cluster), [cluster, 0])[1] += 1
    clusters = [c for c, _ in reached.values()]
    return (counts, minima_arrays(clusters, len(child_species)),
            np.array([fingerprint_of_minimum(c) for c in clusters]), [k for _, k in reached.values()])


# ---------------------------------------------------------------- bookkeeping

class _Merger:
    """Collects the minima of one composition, separating geometric variants."""

    def __init__(self, settings: GrowthSettings):
        self.index = MinimaIndex.of((), settings)
        self.counts = {"duplicate": 0, "new": 0, "variant": 0, "ambiguous": 0}

    def add(self, cluster: Cluster, parent_ref: str, times: int = 1):
        """Add a cluster reached `times` times from one parent (the same as adding it that often)."""
        had_label = self.index.has_label(cluster.certificate)
        k, added = self.index.add(cluster)
        if not added:
            other = self.index.items[k]
            if parent_ref not in other.parents:
                other.parents.append(parent_ref)
            self.counts["duplicate"] += times
            return
        self.counts["duplicate"] += times - 1
        cluster.parents = [parent_ref]
        self.counts["variant" if had_label else "new"] += 1
        self.counts["ambiguous"] += int(cluster.ambiguous)

    def entry(self, n_s: int, n_l: int, stats: dict) -> CompositionEntry:
        entry = CompositionEntry(n_s, n_l, stats=stats)
        entry.clusters, entry.variants = index_minima(self.index.grouped())
        return entry


# ---------------------------------------------------------------- the build

def dimer(n_s: int, n_l: int, potential: Potential, settings: GrowthSettings) -> CompositionEntry:
    species = species_array(n_s, n_l)
    x0 = np.array([0.0, 0.0, potential.r_min[species[0], species[1]], 0.0])
    verdict, cluster = relax(x0, species, potential, settings.minimiser)
    merger = _Merger(settings)
    stats = empty_stats()
    stats["candidates"] = stats["minimisations"] = 1
    if cluster is None:
        stats[verdict] += 1
    else:
        merger.add(cluster, "dimer")
    stats.update(merger.counts)
    return merger.entry(n_s, n_l, stats)


def planned(nmax: int, requested: list[tuple[int, int]] | None) -> list[tuple[int, int]]:
    """Every composition a build of nmax (and the requested compositions) grows."""
    return [k for n, keys in sorted(needed_compositions(nmax, requested).items()) for k in keys]


def needed_compositions(nmax: int, requested: list[tuple[int, int]] | None) -> dict[int, list[tuple[int, int]]]:
    """Compositions to build at each size: the requested ones and all their ancestors."""
    if requested is None:
        return {n: compositions_of(n) for n in range(2, nmax + 1)}
    need = {n: set() for n in range(2, nmax + 1)}
    for n_s, n_l in requested:
        need[n_s + n_l].add((n_s, n_l))
    for n in range(nmax, 2, -1):
        for n_s, n_l in need[n]:
            if n_s:
                need[n - 1].add((n_s - 1, n_l))
            if n_l:
                need[n - 1].add((n_s, n_l - 1))
    return {n: sorted(c, key=lambda c: -c[0]) for n, c in need.items()}


def grow(potential: Potential, nmax: int = NMAX_DEFAULT, compositions: list[tuple[int, int]] | None = None,
         settings: GrowthSettings | None = None, workers: int | None = None,
         reuse: Catalog | None = None, progress: bool = False, checkpoint=None, after_level=None) -> Catalog:
    """Build the catalogue of every MS cluster up to size nmax.

    reuse: an earlier catalogue with the same potential and settings; its
    compositions are taken as they are instead of being grown again, and the
    result holds every composition of it (those outside the plan too).
    checkpoint(catalog): called after each newly grown composition with the catalogue
    so far (a build writes it to its file, so a killed build resumes from there).
    after_level(catalog, n): called once size n is complete, before size n + 1 grows from it
    (the build's completeness check, so that what it adds at n is grown from too).
    """
    settings = settings or GrowthSettings()
    if reuse is not None and (reuse.potential != potential or reuse.settings != settings):
        raise InputError(f"cannot extend a catalogue of other parameters ({reuse.potential})")
    catalog = Catalog(potential, settings)
    plan = needed_compositions(nmax, compositions)
    reused = reuse.entries if reuse is not None else {}
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=sum(len(c) for c in plan.values()), unit="composition", desc="growing", leave=False)
    try:
        with Pool(workers) as pool:
            compile_ahead(pool, potential)      # a first run: the kernels compile side by side
            for n in range(2, nmax + 1):
                # every composition of this size in one map: they grow from size n - 1 only
                todo = [k for k in plan[n] if k not in reused] if n > 2 else []
                plans = [_composition_tasks(catalog, n_s, n_l, potential, settings) for n_s, n_l in todo]
                groups = pool.map_groups(grow_from_parent, [tasks for tasks, _ in plans])
                refs = dict(zip(todo, (refs for _, refs in plans)))
                for n_s, n_l in plan[n]:
                    if (n_s, n_l) in reused:
                        catalog.entries[(n_s, n_l)] = reused[(n_s, n_l)]
                    elif n == 2:
                        catalog.entries[(n_s, n_l)] = dimer(n_s, n_l, potential, settings)
                    else:
                        catalog.entries[(n_s, n_l)] = _merge_composition(n_s, n_l, refs[(n_s, n_l)], next(groups),
                                                                         settings)
                    if checkpoint is not None and (n_s, n_l) not in reused:
                        checkpoint(catalog)
                    if bar is not None:
                        bar.set_postfix_str(f"N={n} {n_s}S{n_l}L: {len(catalog.entries[(n_s, n_l)].clusters)}")
                        bar.update()
                if after_level is not None:
                    after_level(catalog, n)
    finally:
        if bar is not None:
            bar.close()
    for key, entry in reused.items():
        catalog.entries.setdefault(key, entry)
    return catalog


def _composition_tasks(catalog: Catalog, n_s: int, n_l: int, potential: Potential,
                       settings: GrowthSettings) -> tuple[list[GrowTask], list[str]]:
    """The growth tasks of one composition (every minimum of each parent composition, with the
    species it lacks) and the parents' references, in order."""
    tasks, refs = [], []
    for parent_key, new_species in (((n_s - 1, n_l), 0), ((n_s, n_l - 1), 1)):
        parent = catalog.entries.get(parent_key)
        if parent is None:
            continue
        for p in parent.all_minima():
            tasks.append(GrowTask(p.positions, p.species, new_species, potential, settings))
            refs.append(p.ref)
    return tasks, refs


def _merge_composition(n_s: int, n_l: int, refs: list[str], results: list, settings: GrowthSettings
                       ) -> CompositionEntry:
    """The composition's entry from its tasks' results, merged in task order."""
    stats = empty_stats()
    merger = _Merger(settings)
    for ref, (counts, arrays, fingerprints, reached) in zip(refs, results):
        for k, v in counts.items():
            stats[k] += v
        for cluster, fingerprint, times in zip(minima_from_arrays(arrays), fingerprints, reached):
            keep_fingerprint(cluster, fingerprint)
            merger.add(cluster, ref, times)
    stats.update(merger.counts)
    return merger.entry(n_s, n_l, stats)
