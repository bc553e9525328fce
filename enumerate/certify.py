"""Completeness from the graph side: every candidate contact graph realised, relaxed and looked up.

For each composition, every candidate of enumerate.contact_graphs (connected, not crowded,
planar where crossing contacts are ruled out) is drawn from CertifySettings.embeddings random
starts (landscape.optimisation.embed), each drawing whose contact graph is the candidate's is
relaxed with the catalogue's minimiser and classified (the same look-up as every other search,
landscape.optimisation.classify).  Each candidate ends in one of:

  catalogued    some drawing relaxed to a catalogued minimum with the candidate's graph;
  new           else to an MS minimum with that graph that the catalogue lacks (a finding:
                added with found_by = graphs);
  other_graph   else every MS minimum reached has another graph (the most frequent is kept);
  not_ms        every relaxation left the graph and ended unstable or in pieces;
  not_drawn     no start could be fitted to the graph (no drawing had it as contact graph
                with no pair closer than the closest-approach bound).

The record of a composition (CompositionEntry.graph_certificate) keeps the candidate counts
at each pruning stage, the outcome counts, and the check of the pruning itself: how many
catalogued clusters' contact graphs are among the candidates (all of them, or the pruning is
wrong: they are listed) and how many catalogued clusters were reached from their own graph.
Every MS minimum the relaxations reach that is not catalogued is added, whatever its graph.
"""
from __future__ import annotations

import collections
import datetime as _dt
from dataclasses import dataclass, field

import numpy as np

from enumerate.contact_graphs import CandidateSet, Candidate, DistanceBounds, candidate_sets
from landscape.identity.contacts import contact_matrices
from landscape.identity.minima_index import MinimaIndex
from landscape.model.records import Catalog, CompositionEntry
from landscape.optimisation.classify import KNOWN, NEW, Classifier
from landscape.optimisation.embed import built_starts, embed_batch
from landscape.optimisation.warmup import compile_ahead, group
from landscape.parallel import Pool
from landscape.settings import CertifySettings

OUTCOMES = ("catalogued", "new", "other_graph", "not_ms", "not_drawn")
FOUND_BY = "graphs"


@dataclass
class Realisation:
    """What became of one candidate: its outcome (OUTCOMES), how many of its starts were drawn
    with its graph, the catalogued minima (cluster index, variant) reached with its graph, the
    most frequent other graph reached (a catalogued cluster 'index' or a new minimum's label
    prefix), and every new MS minimum reached (canonical Clusters)."""

    label: str
    rigid: bool
    contacts: int
    outcome: str
    drawn: int
    reached: list = field(default_factory=list)
    other: str = ""
    new: list = field(default_factory=list)


@dataclass
class BlockTask:
    """Candidates [start, start + len(candidates)) of one composition, in label order."""

    key: tuple
    start: int
    candidates: list
    classifier: Classifier
    bounds: DistanceBounds
    settings: CertifySettings


def _disc_starts(rng: np.random.Generator, k: int, n: int) -> np.ndarray:
    """k starts uniform in a disc of radius 0.6 sqrt(n) sigma_LL, shape (k, 2n): the fit from
    these finds drawings the bubble-by-bubble starts (embed.built_starts) do not lead to."""
    radius = 0.6 * np.sqrt(n) * np.sqrt(rng.random((k, n)))
    angle = 2.0 * np.pi * rng.random((k, n))
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1).reshape(k, 2 * n)


def _drawn(xs: np.ndarray, adjacency: np.ndarray, species: np.ndarray, bounds: DistanceBounds,
           potential) -> np.ndarray:
    """Which configurations xs (K, 2N) draw the graph: their contact graph is `adjacency` and no
    pair is closer than the closest-approach bound (no equilibrium has such a pair); shape (K,)."""
    p = xs.reshape(xs.shape[0], -1, 2)
    r = np.linalg.norm(p[:, :, None, :] - p[:, None, :, :], axis=-1)
    idx = np.arange(species.shape[0])
    r[:, idx, idx] = np.inf
    close_enough = (r >= bounds.closest[species[:, None], species[None, :]][None]).all(axis=(1, 2))
    return (contact_matrices(p, species, potential) == adjacency[None]).all(axis=(1, 2)) & close_enough


def drawings(candidate: Candidate, rng: np.random.Generator, potential, settings: CertifySettings) -> np.ndarray:
    """settings.embeddings fits of the candidate's graph (landscape.optimisation.embed), shape
    (embeddings, 2N): half from starts built bubble by bubble along the graph, half from the disc."""
    species = candidate.species
    target = np.ascontiguousarray(potential.r_min, dtype=np.float64)
    built = (settings.embeddings + 1) // 2
    n = species.shape[0]
    x0s = np.concatenate([built_starts(candidate.adjacency.astype(np.uint8), species, target, rng.random((built, n, 4)),
                                       1e-3 * rng.standard_normal((built, 2 * n))),
                          _disc_starts(rng, settings.embeddings - built, n)])
    apart = np.ascontiguousarray(settings.apart * potential.r_inflection, dtype=np.float64)
    return embed_batch(x0s, candidate.adjacency.astype(np.uint8), species, target, apart, settings.embed_iterations)[0]


def realise(candidate: Candidate, seed_key: tuple, classifier: Classifier, bounds: DistanceBounds,
            settings: CertifySettings) -> Realisation:
    """Draw, relax and classify one candidate (seeded by seed_key: reproducible anywhere)."""
    potential = classifier.potential
    species = candidate.species
    rng = np.random.default_rng(np.random.SeedSequence(settings.seed, spawn_key=seed_key))
    xs = drawings(candidate, rng, potential, settings)
    drawn = _drawn(xs, candidate.adjacency, species, bounds, potential)
    result = Realisation(candidate.label, candidate.rigid, candidate.contacts, "not_drawn", int(drawn.sum()))
    if not drawn.any():
        return result
    ys, us, gs = classifier.quench(np.ascontiguousarray(xs[drawn]), species)
    outcomes = classifier.classify_block(ys, us, gs, species)
    others = collections.Counter()
    new_same = False
    for o in outcomes:
        if o.kind == KNOWN:
            if o.certificate == candidate.label:
                result.reached.append((int(o.index), int(o.variant)))
            else:
                others[str(o.index) + (f"v{o.variant}" if o.variant else "")] += 1
        elif o.kind == NEW:
            o.cluster.found_by = FOUND_BY
            result.new.append(o.cluster)
            if o.cluster.certificate == candidate.label:
                new_same = True
            else:
                others["new:" + o.cluster.certificate[:12]] += 1
    if result.reached:
        result.outcome = "catalogued"
    elif new_same:
        result.outcome = "new"
    elif others:
        result.outcome = "other_graph"
        result.other = others.most_common(1)[0][0]
    else:
        result.outcome = "not_ms"
    result.reached = sorted(set(result.reached))
    return result


@group("drawing", ("landscape.optimisation.embed:built_starts", "landscape.optimisation.embed:embed_batch"))
def _compile_drawing(potential) -> None:
    """The fits of a candidate graph: the dimer's, with the argument types of every candidate's."""
    dimer = candidate_sets(potential, 2, [(1, 1)])[0].candidates[0]
    drawings(dimer, np.random.default_rng(0), potential, CertifySettings(embeddings=2))


# the kernels of a first run, side by side (landscape.optimisation.warmup): the block quench's
# two-lane L-BFGS | the fits, the rest of the block quench and the look-up
CERTIFY = (("batch-lbfgs", ("drawing", "finish", "look-up")),)


def realise_block(task: BlockTask) -> list[Realisation]:
    n_s, n_l = task.key
    return [realise(c, (n_s, n_l, task.start + k), task.classifier, task.bounds, task.settings)
            for k, c in enumerate(task.candidates)]


@dataclass
class CompositionCertificate:
    """One composition's result: its record and the new minima to add (distinct by the
    same-minimum rule)."""

    key: tuple
    record: dict
    new_minima: list
    realisations: list


def _record(entry: CompositionEntry, cset: CandidateSet, realisations: list, settings: CertifySettings,
            bounds: DistanceBounds, new_minima: list) -> dict:
    outcome = collections.Counter(r.outcome for r in realisations)
    rigid_outcome = collections.Counter(r.outcome for r in realisations if r.rigid)
    laman_outcome = collections.Counter(r.outcome for r in realisations if r.rigid and r.contacts == 2 * entry.n - 3)
    labels = cset.labels
    missing = sorted({c.certificate for c in entry.clusters} - labels)
    reached = {idx for r in realisations if r.outcome == "catalogued" for idx, v in r.reached if v == 0}
    minima_reached = {iv for r in realisations for iv in r.reached}
    return {
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **{f"settings_{k}": v for k, v in settings.as_dict().items() if k not in ("block", "nmax")},
        **{f"graphs_{k}": int(v) for k, v in cset.counts.items()},
        "planarity_applied": bool(cset.planarity_applied),
        "crossing_closeness": float(cset.crossing_closeness),
        "closest_SS": float(bounds.closest[0, 0]), "closest_SL": float(bounds.closest[0, 1]),
        "closest_LL": float(bounds.closest[1, 1]),
        **{f"outcome_{k}": int(outcome.get(k, 0)) for k in OUTCOMES},
        **{f"rigid_outcome_{k}": int(rigid_outcome.get(k, 0)) for k in OUTCOMES},
        **{f"laman_outcome_{k}": int(laman_outcome.get(k, 0)) for k in OUTCOMES},
        "clusters": len(entry.clusters),
        "clusters_among_candidates": len(entry.clusters) - sum(c.certificate in missing for c in entry.clusters),
        "missing_graphs": missing,
        "clusters_reached": len(reached),
        "clusters_not_reached": sorted(c.index for c in entry.clusters if c.index not in reached),
        "minima_reached": len(minima_reached),
        "minima": len(entry.all_minima()),
        "new_minima": len(new_minima),
    }


def certify(catalog: Catalog, entries: list[CompositionEntry], settings: CertifySettings = CertifySettings(),
            workers: int = 1, progress=None) -> list[CompositionCertificate]:
    """The graph-side certificate of each entry (every composition's blocks in one map).
    progress(candidates_done) is called in the parent as blocks finish."""
    potential = catalog.potential
    sizes = sorted({e.n for e in entries})
    plans = []
    for n in sizes:
        chosen = [e for e in entries if e.n == n]
        sets = candidate_sets(potential, n, [(e.n_s, e.n_l) for e in chosen], settings.seed)
        bounds = DistanceBounds.of(potential, n)
        for e, cset in zip(chosen, sets):
            classifier = Classifier.for_entry(e, potential, catalog.settings)
            blocks = [BlockTask((e.n_s, e.n_l), k, cset.candidates[k:k + settings.block], classifier, bounds,
                                settings)
                      for k in range(0, len(cset.candidates), settings.block)]
            plans.append((e, cset, bounds, blocks))
    out = []
    with Pool(workers) as pool:
        compile_ahead(pool, potential, CERTIFY)     # a first run: the kernels compile side by side
        groups = pool.map_groups(realise_block, [blocks for *_, blocks in plans], chunksize=None)
        for (e, cset, bounds, blocks), results in zip(plans, groups):
            realisations = [r for block in results for r in block]
            if progress is not None:
                progress(len(realisations))
            index = MinimaIndex.of(e.all_minima(), catalog.settings)
            fresh = [m for r in realisations for m in r.new if index.add(m)[1]]
            out.append(CompositionCertificate((e.n_s, e.n_l), _record(e, cset, realisations, settings, bounds,
                                                                      fresh), fresh, realisations))
    return out
