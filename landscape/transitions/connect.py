"""Every transition state of a composition: the searches of all its minima joined.

connect runs the single-ended searches of landscape.transitions.search from every minimum (all
compositions' searches in one map), then per composition (finish_composition):
  - deduplication: transition states are the same under the same-minimum rule
    (landscape.identity.minima_index: label of the contact graph, energy, sorted pair
    distances), so a TS found from both of its minima is stored once; a TS whose two ends are
    the same minimum (a permutational or mirror copy) is kept and marked degenerate;
  - the double-ended stage: for components of the network still apart, a climbing-image
    nudged elastic band between the nearest minima (Delta R) of that component and the
    global minimum's, then eigenvector following from its highest image along the band's tangent;
  - minima the descents found outside the catalogue are added to it (found_by =
    transition_search), the composition renumbered, and every end named in the final numbering;
  - ConnectStats: how the search went, stored with the composition.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import asdict, dataclass, field

import numpy as np

from landscape.identity.minima_index import MinimaIndex
from landscape.model.records import MINIMUM, MISSING, Catalog, CompositionEntry, End, add_minima
from landscape.optimisation.classify import Classifier
from landscape.optimisation.warmup import compile_ahead
from landscape.parallel import Pool
from landscape.settings import ConnectSettings
from landscape.transitions.network import connected_components
from landscape.transitions.saddle import nudged_elastic_band
from landscape.transitions.search import (CONNECT, SearchTask, judge_and_connect, saddle_near, search_from_minimum,
                                          searches_per_minimum)


@dataclass
class ConnectStats:
    """How the connection of one composition went (stored with it, `entry.connect`)."""

    minima: int                                # minima searched from
    starts: int                                # single-ended starts, walks included
    converged: int                             # mode and perturbation searches that converged
    walks: int
    walks_to_new_contact: int
    walks_on_plateaus: int
    transition_states: int
    degenerate: int                            # both ends the same minimum
    new_in_last_10_percent_of_starts: int      # single-ended TS first met in the last tenth of the starts
    components_before_double_ended: int
    components: int                            # of the network, after the double-ended stage
    unconnected_clusters: str                  # indices outside cluster 1's component, space separated
    double_ended_tried: int
    double_ended_found: int
    new_minima: int                            # MS minima the descents added to the catalogue
    step_disagreements: int                    # TS whose check_step descent ended elsewhere
    ran: str                                   # UTC time, ISO 8601

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class ConnectResult:
    """The transition states of one composition and how the search went."""

    key: tuple[int, int]
    transition_states: list
    new_minima: list                               # MS minima the descents found outside the catalogue
    stats: ConnectStats | None = None
    searched: list = field(default_factory=list)   # certificates of the minima searched from, in order
    settings: dict = field(default_factory=dict)   # the settings the search ran with (scaled to the well)

    @property
    def record(self) -> dict:
        """What the catalogue stores as the composition's `connect` attributes."""
        return {**{f"settings_{k}": v for k, v in self.settings.items()}, **self.stats.as_dict()}


def _band_saddle(ca, cb, species, classifier, settings):
    """A climbing-image band from minimum ca to cb (aligned), coarse then fine, and eigenvector
    following from its highest image along the band's tangent: (x, U, max|grad|) or None."""
    from landscape.identity.distance import align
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
    from landscape.identity.distance import align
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
    stats = ConnectStats(
        minima=len(minima), starts=searches * len(minima) + walks, converged=sum(r.converged for r in results),
        walks=walks, walks_to_new_contact=sum(r.walks_to_new_contact for r in results),
        walks_on_plateaus=sum(r.walks_on_plateaus for r in results),
        transition_states=len(found), degenerate=sum(ts.degenerate for ts in found),
        new_in_last_10_percent_of_starts=sum(ts.first_start >= last for ts in found if ts.found_by != "double-ended"),
        components_before_double_ended=before, components=len(parts),
        unconnected_clusters=" ".join(str(i) for p in parts[1:] for i in sorted(p)),
        double_ended_tried=tried, double_ended_found=hits, new_minima=len(missing),
        step_disagreements=sum(not ts.step_agrees for ts in found),
        ran=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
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
        compile_ahead(pool, catalog.potential, CONNECT)     # a first run: the kernels compile side by side
        groups = pool.map_groups(search_from_minimum, plans, chunksize=1)
        for entry, tasks, results in zip(entries, plans, groups):
            result = finish_composition(catalog, entry, used, tasks, results)
            result.settings = used.as_dict()
            entry.transition_states = result.transition_states
            entry.connect = result.record
            out.append(result)
            if progress is not None:
                progress(1)
    return out
