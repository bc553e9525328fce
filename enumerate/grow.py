"""Exhaustive growth: every MS cluster of size N from every MS cluster of size N - 1.

Start from the three dimers (SS, SL, LL at r_m).  For each composition
(n_S, n_L) at size N, take every minimum (representatives and variants) of
(n_S - 1, n_L) and add an S, and of (n_S, n_L - 1) and add an L, at every
candidate site of sites.py; reject overlaps; minimise; keep what passes the MS
test of landscape.stability; identify by certificate, keeping minima that
share a certificate but differ in geometry as variants.

Results do not depend on the number of workers: tasks are formed and merged
in a fixed order, and each candidate is minimised independently.
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, asdict
import multiprocessing

import numpy as np

from enumerate.sites import contact_sites, overlaps
from landscape.cluster import (Catalog, Cluster, CompositionEntry, empty_stats, fingerprint, index_minima,
                               same_minimum)
from landscape.composition import compositions_of, species_array
from landscape.classify import relax
from landscape.potential import Potential
from landscape.stability import GRADIENT_TOL, ZERO_TOL


@dataclass(frozen=True)
class GrowthSettings:
    """Every numerical choice of the growth; all recorded in the catalogue."""

    overlap_factor: float = 0.9        # site rejected if closer than this * r_m to a bubble
    single_directions: int = 6         # single-contact sites per bubble
    gradient_tol: float = GRADIENT_TOL
    zero_tol: float = ZERO_TOL
    max_iterations: int = 10000        # L-BFGS iterations per minimisation
    max_step: float = 0.1              # largest bubble displacement per step, sigma_LL
    energy_tol: float = 1e-7           # same minimum: |dU| below this ...
    geometry_tol: float = 1e-5         # ... and sorted pair distances within this

    def as_dict(self) -> dict:
        return asdict(self)


# ---------------------------------------------------------------- one minimum

def _relax(x0: np.ndarray, species: np.ndarray, potential: Potential, settings: GrowthSettings):
    return relax(x0, species, potential, settings.gradient_tol, settings.zero_tol,
                 settings.max_iterations, settings.max_step)


def _grow_task(task):
    """Worker: every candidate from one parent and one added species."""
    positions, species, new_species, potential, settings = task
    r_min = potential.r_min
    counts = empty_stats()
    found = []
    child_species = np.append(species, new_species).astype(np.int64)
    for site in contact_sites(positions, species, new_species, r_min, settings.single_directions):
        counts["candidates"] += 1
        if overlaps(site, positions, species, new_species, r_min, settings.overlap_factor):
            counts["overlap"] += 1
            continue
        counts["minimisations"] += 1
        x0 = np.concatenate([positions.ravel(), site])
        verdict, cluster = _relax(x0, child_species, potential, settings)
        if cluster is None:
            counts[verdict] += 1
        else:
            found.append(cluster)
    return counts, found


# ---------------------------------------------------------------- bookkeeping

class _Merger:
    """Collects minima of one composition by certificate, separating geometric variants."""

    def __init__(self, settings: GrowthSettings):
        self.settings = settings
        self.by_label: dict[str, list[tuple[Cluster, np.ndarray]]] = {}
        self.counts = {"duplicate": 0, "new": 0, "variant": 0, "ambiguous": 0}

    def add(self, cluster: Cluster, parent_ref: str):
        fp = fingerprint(cluster.positions, cluster.species)
        known = self.by_label.setdefault(cluster.certificate, [])
        for other, other_fp in known:
            if same_minimum(other.energy, other_fp, cluster.energy, fp,
                            self.settings.energy_tol, self.settings.geometry_tol):
                if parent_ref not in other.parents:
                    other.parents.append(parent_ref)
                self.counts["duplicate"] += 1
                return
        cluster.parents = [parent_ref]
        self.counts["new" if not known else "variant"] += 1
        self.counts["ambiguous"] += int(cluster.ambiguous)
        known.append((cluster, fp))

    def entry(self, n_s: int, n_l: int, stats: dict) -> CompositionEntry:
        entry = CompositionEntry(n_s, n_l, stats=stats)
        entry.clusters, entry.variants = index_minima([c for known in self.by_label.values() for c, _ in known])
        return entry


# ---------------------------------------------------------------- the build

def dimer(n_s: int, n_l: int, potential: Potential, settings: GrowthSettings) -> CompositionEntry:
    species = species_array(n_s, n_l)
    x0 = np.array([0.0, 0.0, potential.r_min[species[0], species[1]], 0.0])
    verdict, cluster = _relax(x0, species, potential, settings)
    merger = _Merger(settings)
    stats = empty_stats()
    stats["candidates"] = stats["minimisations"] = 1
    if cluster is None:
        stats[verdict] += 1
    else:
        merger.add(cluster, "dimer")
    stats.update(merger.counts)
    return merger.entry(n_s, n_l, stats)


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


def _executor(workers: int):
    if workers <= 1:
        return None
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"))


def grow(potential: Potential, nmax: int = 7, compositions: list[tuple[int, int]] | None = None,
         settings: GrowthSettings | None = None, workers: int | None = None,
         reuse: Catalog | None = None, progress: bool = False) -> Catalog:
    """Build the catalogue of every MS cluster up to size nmax.

    reuse: an earlier catalogue with the same potential and settings; its
    compositions are taken as they are instead of being grown again.
    """
    settings = settings or GrowthSettings()
    workers = workers or os.cpu_count() or 1
    catalog = Catalog(potential, settings.as_dict())
    plan = needed_compositions(nmax, compositions)
    reused = reuse.entries if reuse is not None else {}
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=sum(len(c) for c in plan.values()), unit="composition", desc="growing", leave=False)
    pool = _executor(workers)
    try:
        for n in range(2, nmax + 1):
            for n_s, n_l in plan[n]:
                if (n_s, n_l) in reused:
                    catalog.entries[(n_s, n_l)] = reused[(n_s, n_l)]
                elif n == 2:
                    catalog.entries[(n_s, n_l)] = dimer(n_s, n_l, potential, settings)
                else:
                    catalog.entries[(n_s, n_l)] = _grow_composition(catalog, n_s, n_l, potential, settings, pool)
                if bar is not None:
                    bar.set_postfix_str(f"N={n} {n_s}S{n_l}L: {len(catalog.entries[(n_s, n_l)].clusters)}")
                    bar.update()
    finally:
        if pool is not None:
            pool.shutdown()
        if bar is not None:
            bar.close()
    return catalog


def _grow_composition(catalog: Catalog, n_s: int, n_l: int, potential: Potential,
                      settings: GrowthSettings, pool) -> CompositionEntry:
    tasks, refs = [], []
    for parent_key, new_species in (((n_s - 1, n_l), 0), ((n_s, n_l - 1), 1)):
        parent = catalog.entries.get(parent_key)
        if parent is None:
            continue
        for p in parent.all_minima():
            tasks.append((p.positions, p.species, new_species, potential, settings))
            refs.append(p.ref)
    if pool is None:
        results = map(_grow_task, tasks)
    else:
        results = pool.map(_grow_task, tasks, chunksize=max(1, len(tasks) // 32))
    stats = empty_stats()
    merger = _Merger(settings)
    for ref, (counts, found) in zip(refs, results):
        for k, v in counts.items():
            stats[k] += v
        for cluster in found:
            merger.add(cluster, ref)
    stats.update(merger.counts)
    return merger.entry(n_s, n_l, stats)
