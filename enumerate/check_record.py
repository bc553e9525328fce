"""The completeness check's record, read back: its saturation curves and the report's rows.

A check (enumerate.completeness) stores one record per composition (a dict, the latest
kept with the entry and the earlier ones in its history); this module reads them without the kernels, so
`clusters counts --checks` and the plots need no numba compilation.
"""
from __future__ import annotations

import numpy as np

from landscape.errors import InputError
from landscape.model.records import Catalog, CompositionEntry

SATURATION_POINTS = 50


def shown_curves(entry: CompositionEntry) -> dict | None:
    """The completeness record whose curves the entry shows, or None: its strongest check
    (`completeness`: the most trials, the latest among equals) when that has saturation curves,
    else the latest record in its history that has them."""
    with_curves = [r for r in entry.completeness_history + [entry.completeness] if "saturation_bh_trials" in r]
    return with_curves[-1] if with_curves else None


def checked_entries(catalog: Catalog, path: str, n: int | None = None, chosen: list | None = None) -> list:
    """The compositions with saturation curves: of `chosen`, or every one of size n (default: the
    largest checked size).  InputError when there are none."""
    if chosen is None:
        sizes = sorted({e.n for e in catalog.entries.values() if shown_curves(e)})
        n = n if n is not None else (sizes[-1] if sizes else None)
        chosen = catalog.at(n) if n in catalog.levels() else []
    entries = [e for e in chosen if shown_curves(e)]
    if not entries:
        raise InputError(f"{path}: no saturation curves for that selection; run 'clusters complete' "
                         "(or a build with --complete) first")
    return entries


def saturation_curve(first_seen: list[int], trials: int) -> tuple[list[int], list[int]]:
    """(trials t, distinct minima reached within the first t trials) at up to SATURATION_POINTS
    evenly spaced t ending at `trials`; first_seen: the trial (1-based) each minimum was first reached."""
    grid = np.unique(np.linspace(0, trials, SATURATION_POINTS + 1).round().astype(np.int64)[1:])
    reached = np.searchsorted(np.sort(np.asarray(first_seen, dtype=np.int64)), grid, side="right")
    return [int(t) for t in grid], [int(k) for k in reached]


def tail_of_curve(trials: list[int], reached: list[int], fraction: float = 0.2) -> int:
    """Distinct minima first reached in the last `fraction` of the trials of a saturation curve
    (0: the search reached nothing new over its tail)."""
    t = np.asarray(trials)
    before = np.asarray(reached)[t <= (1.0 - fraction) * t[-1]]
    return int(reached[-1] - (before[-1] if before.size else 0))


REPORT_HEADERS = ["N", "composition", "minima", "bh_reached", "q_reached", "neither", "bh_new", "q_new", "nb_new",
                    "bh_last_new", "q_last_new", "bh_tail", "q_tail", "nb_tail"]


def report_rows(entries, records) -> list[list]:
    """One row per check record: minima before it, catalogued minima basin hopping and the
    quenches reached and neither did, minima each search added (nb: the neighbourhood survey,
    '-' where it did not run), the trial of each search's last first-reach (bh: step per chain),
    and the distinct minima each first reached in the last fifth of its trials (tail; the survey's:
    in the last fifth of its copies of each catalogued minimum, '-' for records made before the survey kept its curve)."""
    rows = []
    for e, r in zip(entries, records):
        q = bool(r["quench_runs"])
        rows.append([e.n, e.name, r["minima_before"], r["visited_catalogued_minima"],
                     r.get("quench_visited_catalogued_minima", "-"), r.get("catalogued_reached_by_neither", "-"),
                     r["added_by_basin_hopping"], r["added_by_quench_only"] if q else "-",
                     r.get("added_by_neighbourhood_only", "-"),
                     f"{r['last_new_step']}/{r['bh_steps']}", f"{r['quench_last_new_run']}/{r['quench_runs']}" if q else "-",
                     tail_of_curve(r["saturation_bh_trials"], r["saturation_bh_minima"]),
                     tail_of_curve(r["saturation_quench_trials"], r["saturation_quench_minima"]) if q else "-",
                     tail_of_curve(r["saturation_nbhd_copies"], r["saturation_nbhd_minima"])
                     if r.get("saturation_nbhd_copies") else "-"])
    return rows
