"""The completeness check: basin hopping over every composition, adding what growth missed.

For each composition, the chains of landscape.basin run against the catalogue;
every MS minimum they reach that is not catalogued is added (found_by =
basin_hopping) and the composition renumbered (landscape.cluster.add_minima).
What the check did is stored with the composition (entry.completeness, the
complete_* attributes of the file): every basin-hopping setting, the steps, how
many catalogued clusters were visited, the step at which the last distinct
minimum was first reached, and what was added.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

from landscape.basin import hop
from landscape.cluster import Catalog, CompositionEntry, add_minima
from landscape.settings import HoppingSettings


@dataclass
class CompositionCheck:
    """What the check of one composition found: its record and the minima it added."""

    key: tuple[int, int]
    record: dict
    new_minima: list


def check_composition(catalog: Catalog, entry: CompositionEntry, hopping: HoppingSettings,
                      workers: int = 1) -> CompositionCheck:
    """Basin hopping on one composition; adds new minima and appends the check's record to the
    entry's completeness history."""
    report = hop(entry, catalog.potential, catalog.settings, hopping, workers)
    known_clusters = {k[0] for k in report.visited_known}
    new = report.new_clusters
    catalogued_labels = {c.certificate for c in entry.all_minima()}
    n_new_clusters = len({c.certificate for c in new} - catalogued_labels)
    n_new_variants = len(new) - sum(1 for c in new if c.certificate not in catalogued_labels)
    catalogued_before = len(entry.clusters)
    if new:
        add_minima(catalog, (entry.n_s, entry.n_l), new)
    record = {
        **{f"bh_{k}": v for k, v in hopping.as_dict().items()},
        "steps_total": hopping.steps * hopping.chains,
        "catalogued_clusters": catalogued_before,
        "catalogued_minima": report.catalogued,
        "visited_catalogued_clusters": len(known_clusters),
        "unvisited_clusters": " ".join(str(c.index) for c in entry.clusters if c.index not in known_clusters),
        "visited_catalogued_minima": len(report.visited_known),
        "visited_distinct_minima": len(report.first_seen),
        "last_new_step": report.last_new_step,
        "new_clusters": n_new_clusters,
        "new_variants": n_new_variants,
        "rejected_unstable_trials": report.unstable,
        "rejected_fragmented_trials": report.fragmented,
        "ran": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    entry.record_completeness(record)
    return CompositionCheck((entry.n_s, entry.n_l), record, list(new))


def run_completeness(catalog: Catalog, entries: list[CompositionEntry], hopping: HoppingSettings,
                     workers: int = 1, progress: bool = False) -> list[CompositionCheck]:
    """check_composition for each entry, in order."""
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(entries), unit="composition", desc="basin hopping", leave=False)
    records = []
    try:
        for entry in entries:
            records.append(check_composition(catalog, entry, hopping, workers))
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    return records
