"""Every transition state between the catalogued minima of a composition, and what it joins.

A *transition state* (TS) is a stationary point with max|grad| < gradient_tol (the minima's
tolerance, 1e-10) whose full 2N x 2N Hessian has exactly one negative eigenvalue (below
-zero_tol x lambda_max), exactly three zero modes (|lambda| <= zero_tol x lambda_max: two
translations and the rotation) and all others positive: the MS test's tolerances.

Search (ConnectSettings), for every minimum (clusters and variants):
  1. eigenvector following (landscape.saddle) from the minimum pushed `push` along each of its
     2N - 3 non-trivial Hessian modes, both ways;
  2. `perturbations` starts from a Gaussian displacement of the minimum, following the mode
     nearest a random direction (minimum k draws from SeedSequence(seed).spawn(minima)[k]);
  3. a floppy walk per contact (landscape.floppy): the contact taken away, the cluster moved
     along the one floppy mode left until another contact forms, then eigenvector following
     from the highest point of the walk along the walk's direction (`walks`);
  4. for components of the network still apart: a climbing-image nudged elastic band between
     the nearest minima (Delta R) of that component and the global minimum's, then eigenvector
     following from its highest image along the band's tangent.
Connection: from each TS, a step of `descent_step` along +/- its negative eigenvector, then the
tight minimisation (bubble steps capped at `descent_max_step`) and the catalogue's look-up; the
same with `check_step` must end in the same minima (step_agrees).  An end is a catalogued
minimum (index, variant), an MS minimum missing from the catalogue (added to it, found_by =
transition_search), fragmented, or not MS.  Transition states are the same under the
same-minimum rule (landscape.minima_index: label of the contact graph, energy, sorted pair
distances), so a TS found from both of its minima is stored once; a TS whose two ends are the
same minimum (a permutational or mirror copy) is kept and marked degenerate.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field

import numpy as np

from landscape.classify import KNOWN, NEW, Classifier
from landscape.cluster import (FRAGMENTED, MINIMUM, MISSING, UNSTABLE, Catalog, CompositionEntry, End,
                               TransitionState, add_minima)
from landscape.contacts import contact_matrix
from landscape.labels import canonical_form, certificate
from landscape.minima_index import MinimaIndex
from landscape.minimize import minimize
from landscape.network import connected_components
from landscape.parallel import Pool
from landscape.saddle import CONVERGED, follow_mode, nudged_elastic_band, projected_modes, search_batch
from landscape.settings import ConnectSettings, child_rng



def hessian_index(x: np.ndarray, species: np.ndarray, potential, zero_tol: float):
    """(negative, zero, positive) eigenvalue counts of the full Hessian at x (2N,), judged
    relative to lambda_max, and the eigenvalues (ascending)."""
    from landscape.hessian import hessian
    w = np.linalg.eigvalsh(hessian(x, species, *potential.tables()))
    scale = max(abs(w[0]), abs(w[-1]))
    zero = np.abs(w) <= zero_tol * scale
    return int(np.count_nonzero((w < 0) & ~zero)), int(np.count_nonzero(zero)), \
        int(np.count_nonzero((w > 0) & ~zero)), w


def _descend(x, direction, step, classifier, species, max_step):
    m = classifier.minimiser
    y, u, gmax, _, _ = minimize(x + step * direction, species, *classifier.potential.tables(), m.gradient_tol,
                                m.max_iterations, max_step, m.newton_from)
    return y, classifier.classify(y, u, gmax, species)


def _end(outcome) -> End:
    if outcome.kind == KNOWN:
        return End(MINIMUM, outcome.index, outcome.variant, outcome.energy)
    if outcome.kind == NEW:
        return End(MISSING, energy=outcome.energy, certificate=outcome.cluster.certificate, cluster=outcome.cluster)
    return End(FRAGMENTED if outcome.kind == "fragmented" else UNSTABLE, energy=outcome.energy)


def _same_end(a: End, b: End) -> bool:
    if a.kind != b.kind:
        return False
    if a.kind == MINIMUM:
        return (a.index, a.variant) == (b.index, b.variant)
    if a.kind == MISSING:
        return a.certificate == b.certificate and abs(a.energy - b.energy) < 1e-7
    return True


def judge_and_connect(x: np.ndarray, u: float, gmax: float, species: np.ndarray, classifier: Classifier,
                      settings: ConnectSettings, found_by: str, first_start: int) -> TransitionState | None:
    """The TS at x (2N,) with its two descents, or None if x is not a transition state."""
    potential = classifier.potential
    if not gmax < classifier.minimiser.gradient_tol:
        return None
    neg, zero, _, w = hessian_index(x, species, potential, classifier.minimiser.zero_tol)
    if neg != 1 or zero != 3:
        return None
    values, vectors = projected_modes(x, species, *potential.tables())
    v = vectors[:, 0]
    ends, checks, configs = [], [], []
    for sign in (-1.0, 1.0):
        y, outcome = _descend(x, sign * v, settings.descent_step, classifier, species, settings.descent_max_step)
        ends.append(_end(outcome))
        configs.append(y)
        checks.append(_end(_descend(x, sign * v, settings.check_step, classifier, species,
                                    settings.descent_max_step)[1]))
    N = species.shape[0]
    adjacency = contact_matrix(x.reshape(N, 2), species, potential)
    label, order, canonical = canonical_form(x.reshape(N, 2), species, adjacency)
    a0 = contact_matrix(configs[0].reshape(N, 2), species, potential)[np.ix_(order, order)]
    a1 = contact_matrix(configs[1].reshape(N, 2), species, potential)[np.ix_(order, order)]
    pairs = [(i, j) for i in range(N) for j in range(i + 1, N)]
    return TransitionState(canonical, species[order].copy(), float(u), label, w, float(gmax), tuple(ends),
                           [p for p in pairs if a0[p] and not a1[p]], [p for p in pairs if a1[p] and not a0[p]],
                           found_by, all(_same_end(e, c) for e, c in zip(ends, checks)), first_start)


@dataclass(frozen=True)
class SearchTask:
    """Every single-ended search from one minimum."""

    classifier: Classifier
    settings: ConnectSettings
    positions: np.ndarray          # (N, 2) the minimum
    species: np.ndarray            # (N,)
    minimum: int                   # its position among the composition's minima (fixes its seed)
    n_minima: int
    first_start: int               # ordinal of its first start within the composition


def searches_per_minimum(n: int, settings: ConnectSettings) -> int:
    """Start ordinals reserved per minimum: 2(2N-3) mode starts, the perturbations, and one walk
    for each pair that could be a contact (a minimum uses those of its contacts)."""
    return 2 * (2 * n - 3) + settings.perturbations + (n * (n - 1) // 2 if settings.walks else 0)


WALK_SEARCH_ITERATIONS = 200


def saddle_near(x: np.ndarray, tangent: np.ndarray, species: np.ndarray, classifier: Classifier,
                max_iterations: int = 3000):
    """Eigenvector following from x (2N,) uphill along the mode nearest `tangent`, with trust
    radii in units of the well width (a short-ranged well, 0.057 sigma for (30,50), needs steps
    much finer than the single-ended defaults; the fine pair first): (x, U, max|grad|) or None."""
    tables = classifier.potential.tables()
    width = classifier.potential.well_width()
    for trust, trust_max in ((0.04 * width, 0.18 * width), (0.2 * width, 0.9 * width)):
        y, u, g, _, status = follow_mode(x.copy(), tangent, species, *tables, classifier.minimiser.gradient_tol,
                                         max_iterations, trust, trust_max)
        if status == CONVERGED:
            return y, u, g
    return None


def floppy_walk_saddles(x: np.ndarray, species: np.ndarray, classifier: Classifier, settings: ConnectSettings,
                        first_start: int) -> tuple[int, int, int, list]:
    """One floppy walk per contact of the minimum x (2N,), in pair order, and a saddle search
    from the highest point of each walk that ends in a new contact.
    Returns (walks, walks ending in a new contact, of those the ones that gave no TS from a flat
    highest point (a fourth zero Hessian mode there: a plateau, see docs), [TransitionState, ...])."""
    from landscape.contacts import contact_pairs
    from landscape.energy import energy
    from landscape.floppy import NEW_CONTACT, floppy_walk
    potential = classifier.potential
    N = species.shape[0]
    contacts = contact_pairs(contact_matrix(x.reshape(N, 2), species, potential)).astype(np.int64)
    overlap = 0.95 * potential.sigma
    walks = to_contact = plateaus = 0
    found = []
    for c, (i, j) in enumerate(contacts):
        walks += 1
        path, end = floppy_walk(x, species, potential.r_inflection, overlap, i, j,
                                np.delete(contacts, c, axis=0), settings.walk_step, settings.walk_steps)
        if end != NEW_CONTACT:
            continue
        to_contact += 1
        u = np.array([energy(p, species, *potential.tables()) for p in path])
        top = min(max(int(np.argmax(u)), 1), len(path) - 2)
        # a walk's highest point is next to its saddle: eigenvector following converges there in
        # under ten steps (4-7 for (30,50) 3S3L) or, in most other cases, not in thousands
        saddle = saddle_near(path[top], path[top + 1] - path[top - 1], species, classifier, WALK_SEARCH_ITERATIONS)
        ts = None
        if saddle is not None:
            ts = judge_and_connect(*saddle, species, classifier, settings, "floppy-walk",
                                   first_start + i * N + j - (i + 1) * (i + 2) // 2)
            if ts is not None:
                found.append(ts)
        if ts is None and hessian_index(path[top], species, potential, classifier.minimiser.zero_tol)[1] > 3:
            plateaus += 1
    return walks, to_contact, plateaus, found


@dataclass
class SearchResult:
    """What the single-ended searches from one minimum found (transition_states in start order)."""

    converged: int                 # mode and perturbation searches that converged
    transition_states: list
    walks: int = 0
    walks_to_new_contact: int = 0
    walks_on_plateaus: int = 0


def search_from_minimum(task: SearchTask) -> SearchResult:
    """Every single-ended search from one minimum (floppy_walk_saddles for the walks)."""
    s, species, potential = task.settings, task.species, task.classifier.potential
    x = task.positions.ravel().copy()
    values, vectors = projected_modes(x, species, *potential.tables())
    starts, directions, kinds = [], [], []
    for k in range(vectors.shape[1]):
        for sign in (1.0, -1.0):
            starts.append(x + s.push * sign * vectors[:, k])
            directions.append(sign * vectors[:, k])
            kinds.append("mode")
    rng = child_rng(s.seed, task.minimum)
    for _ in range(s.perturbations):
        starts.append(x + rng.normal(0.0, s.perturbation_size, x.shape))
        directions.append(rng.normal(0.0, 1.0, x.shape))
        kinds.append("perturbation")
    xs, us, gs, status = search_batch(np.array(starts), np.array(directions), species, *potential.tables(),
                                      task.classifier.minimiser.gradient_tol, s.max_iterations, s.trust, s.trust_max)
    found = []
    for k in range(len(starts)):
        if status[k] == CONVERGED:
            ts = judge_and_connect(xs[k], us[k], gs[k], species, task.classifier, s, kinds[k], task.first_start + k)
            if ts is not None:
                found.append(ts)
    walks = to_contact = plateaus = 0
    if s.walks:
        walks, to_contact, plateaus, by_walks = floppy_walk_saddles(x, species, task.classifier, s,
                                                                    task.first_start + len(starts))
        found += by_walks
    return SearchResult(int(np.count_nonzero(status == CONVERGED)), found, walks, to_contact, plateaus)


@dataclass
class ConnectResult:
    """The transition states of one composition and how the search went."""

    key: tuple[int, int]
    transition_states: list
    new_minima: list                               # MS minima the descents found outside the catalogue
    stats: dict = field(default_factory=dict)
    searched: list = field(default_factory=list)   # certificates of the minima searched from, in order


def _band_saddle(ca, cb, species, classifier, settings):
    """A climbing-image band from minimum ca to cb (aligned), coarse then fine, and eigenvector
    following from its highest image along the band's tangent: (x, U, max|grad|) or None."""
    from landscape.distance import align
    tables = classifier.potential.tables()
    al = align(ca.positions, species, cb.positions, species)
    ends = ca.positions.ravel(), al.aligned_b.ravel()
    path = np.array([ends[0] + t * (ends[1] - ends[0]) for t in np.linspace(0, 1, settings.images)])
    nudged_elastic_band(path, species, *tables, 1.0, 2000, 1e-3, 0.02)
    top = nudged_elastic_band(path, species, *tables, 1.0, 3000, 1e-4, 0.002)
    return saddle_near(path[top], path[top + 1] - path[top - 1], species, classifier)


def _double_ended(entry, classifier, settings, index, found, start_ordinal):
    """Band searches between each component still apart from cluster 1's and the nearest
    minima (Delta R) of the other components, until one component is left or a round brings
    nothing new; adds to found.  Returns (bands tried, new TS)."""
    from landscape.distance import align
    tried = hits = 0
    species = entry.clusters[0].species
    for _ in range(len(entry.clusters)):
        parts = connected_components(entry, found)
        if len(parts) < 2:
            break
        progress = False
        for part in parts[1:]:
            others = set().union(*(q for q in parts if q is not part))
            pairs = sorted(((align(entry.clusters[a - 1].positions, species, entry.clusters[b - 1].positions,
                                   species).distance, a, b) for a in part for b in others))[:settings.pairs]
            for _, a, b in pairs:
                tried += 1
                saddle = _band_saddle(entry.clusters[a - 1], entry.clusters[b - 1], species, classifier, settings)
                if saddle is None:
                    continue
                ts = judge_and_connect(*saddle, species, classifier, settings, "double-ended", start_ordinal + tried)
                if ts is not None and index.add(ts)[1]:
                    found.append(ts)
                    hits += 1
                    progress = True
                    break
        if not progress:
            break
    return tried, hits


def search_tasks(catalog: Catalog, entry: CompositionEntry, settings: ConnectSettings) -> list[SearchTask]:
    """The single-ended searches of one composition, one task per minimum; settings already
    scaled to the potential's well (ConnectSettings.for_well)."""
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
    minima = entry.all_minima()
    per = searches_per_minimum(entry.n, settings)
    return [SearchTask(classifier, settings, c.positions, c.species, k, len(minima), k * per)
            for k, c in enumerate(minima)]


def finish_composition(catalog: Catalog, entry: CompositionEntry, settings: ConnectSettings,
                       tasks: list[SearchTask], results: list) -> ConnectResult:
    """From the single-ended searches' results (in task order): deduplicate, the double-ended
    stage, minima missing from the catalogue added, every end in the final numbering.  settings:
    those the searches ran with (scaled to the well)."""
    classifier = tasks[0].classifier if tasks else Classifier.for_entry(entry, catalog.potential, catalog.settings)
    minima = entry.all_minima()
    searched = [c.certificate for c in minima]
    per = searches_per_minimum(entry.n, settings)
    index = MinimaIndex.of((), catalog.settings)
    found = [ts for r in results for ts in r.transition_states if index.add(ts)[1]]
    starts = per * len(minima)          # the range of start ordinals
    before = len(connected_components(entry, found))
    tried, hits = _double_ended(entry, classifier, settings, index, found, starts)
    # minima outside the catalogue: add them (renumbering the composition), then let every end
    # name its minimum in the final numbering
    missing = MinimaIndex.of((), catalog.settings)
    for ts in found:
        for end in ts.ends:
            if end.kind == MINIMUM:
                end.cluster = _lookup(minima, end)
            elif end.kind == MISSING:
                end.cluster.found_by = "transition_search"
                missing.add(end.cluster)
    if len(missing):
        add_minima(catalog, (entry.n_s, entry.n_l), missing.items)
    final = MinimaIndex.of(entry.all_minima(), catalog.settings)
    for ts in found:
        for end in ts.ends:
            if end.cluster is not None:
                c = end.cluster
                hit = final.items[final.find(c.certificate, c.energy, c.positions, c.species)]
                end.kind, end.index, end.variant, end.energy, end.cluster = MINIMUM, hit.index, hit.variant, \
                    hit.energy, None
    parts = connected_components(entry, found)
    last = 0.9 * starts
    walks = sum(r.walks for r in results)
    searches = 2 * (2 * entry.n - 3) + settings.perturbations     # per minimum, besides its walks
    stats = {"minima": len(minima), "starts": searches * len(minima) + walks, "converged": sum(r.converged for r in results),
             "walks": walks, "walks_to_new_contact": sum(r.walks_to_new_contact for r in results),
             "walks_on_plateaus": sum(r.walks_on_plateaus for r in results),
             "transition_states": len(found), "degenerate": sum(ts.degenerate for ts in found),
             "new_in_last_10_percent_of_starts": sum(ts.first_start >= last for ts in found
                                                     if ts.found_by != "double-ended"),
             "components_before_double_ended": before, "components": len(parts),
             "unconnected_clusters": " ".join(str(i) for p in parts[1:] for i in sorted(p)),
             "double_ended_tried": tried, "double_ended_found": hits, "new_minima": len(missing),
             "step_disagreements": sum(not ts.step_agrees for ts in found),
             "ran": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
    found.sort(key=lambda ts: (round(ts.energy, 9), ts.certificate))
    return ConnectResult((entry.n_s, entry.n_l), found, list(missing.items), stats, searched)


def _lookup(minima, end: End):
    """The cluster an end named before any renumbering."""
    for c in minima:
        if (c.index, c.variant) == (end.index, end.variant):
            return c
    raise KeyError((end.index, end.variant))


def connect(catalog: Catalog, entries: list[CompositionEntry], settings: ConnectSettings, workers: int = 1,
            progress=None) -> list[ConnectResult]:
    """Search every TS of each entry (all entries' single-ended searches in one map) and store
    them and the search's statistics on the entry.  MS minima missing from the catalogue are
    added to it (renumbering the composition) and every end refers to the final numbering.
    settings' lengths are for the (12,6) well and are scaled to this potential's
    (ConnectSettings.for_well)."""
    out = []
    used = settings.for_well(catalog.potential.well_width())     # what the search runs with
    plans = [search_tasks(catalog, entry, used) for entry in entries]
    with Pool(workers) as pool:
        groups = pool.map_groups(search_from_minimum, plans, chunksize=1)
        for entry, tasks, results in zip(entries, plans, groups):
            result = finish_composition(catalog, entry, used, tasks, results)
            result.stats = {**{f"settings_{k}": v for k, v in used.as_dict().items()}, **result.stats}
            entry.transition_states = result.transition_states
            entry.connect = result.stats
            out.append(result)
            if progress is not None:
                progress(1)
    return out
