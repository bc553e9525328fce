"""Re-check a catalogue from its own stored positions: every number it holds, recomputed.

For every stored minimum (clusters and variants): the energy (to 1e-10 relative), max|grad|
against the minimiser's tolerance, the MS test (Hessian spectrum, contact class), the
contacts and the certificate; per composition the index order by U/N, that no two stored
minima are the same minimum by the package's rule (landscape.identity.minima_index), that
every variant shares its cluster's certificate, and that every recorded parent exists.  For
every transition state: its energy, its gradient, index 1 by the full Hessian (one negative,
three zero eigenvalues), and with deep=True that both steepest-descent ends reach the stored
minima.  For every sample: its outcomes add up to its runs.  For every completeness record:
its counts are finite and non-negative.

VerifyTask (one composition) is the unit of work of the parallel seam; verify_catalog maps
them and returns one CompositionReport each, with a Failure per item that does not hold.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from landscape.identity.labels import certificate
from landscape.identity.minima_index import MinimaIndex
from landscape.model.records import MINIMUM, Catalog, Cluster, CompositionEntry
from landscape.optimisation.classify import Classifier
from landscape.optimisation.stability import STABLE, assess
from landscape.parallel import map_tasks
from landscape.potentials.energy import energy, gradient
from landscape.potentials.pair import Potential
from landscape.settings import ConnectSettings, GrowthSettings
from landscape.transitions.search import descent_ends, hessian_index

ENERGY_RTOL = 1e-10      # stored against recomputed energy, relative (absolute below |U| = 1)
SPECTRUM_RTOL = 1e-6     # Hessian eigenvalues, relative to lambda_max
_PARENT = re.compile(r"^(\d+S\d+L):(\d+)(?:v(\d+))?$")


@dataclass
class Failure:
    """One item that does not hold: what was checked, the stored and the recomputed value."""

    composition: str
    item: str             # "cluster 5", "cluster 5 variant 1", "TS 12", "sample 'quench'", ...
    what: str             # "energy", "gradient", "MS test", "certificate", ...
    stored: str
    recomputed: str


@dataclass
class CompositionReport:
    composition: str
    n: int
    minima: int
    transition_states: int
    samples: int
    failures: list = field(default_factory=list)


@dataclass(frozen=True)
class VerifyTask:
    entry: CompositionEntry
    potential: Potential
    settings: GrowthSettings
    parents: frozenset        # every cluster reference ('3S2L:4', '3S2L:4v1') of the compositions below
    deep: bool


def _item(c: Cluster) -> str:
    return f"cluster {c.index}" + (f" variant {c.variant}" if c.variant else "")


def _check_minimum(c: Cluster, potential: Potential, settings: GrowthSettings, fail) -> None:
    tables, tol = potential.tables(), settings.minimiser
    x = c.positions.ravel().copy()
    u = float(energy(x, c.species, *tables))
    if not abs(u - c.energy) <= ENERGY_RTOL * max(1.0, abs(c.energy)):
        fail(_item(c), "energy", f"{c.energy:.12g}", f"{u:.12g}")
    gmax = float(np.abs(gradient(x, c.species, *tables)).max())
    if not gmax < tol.gradient_tol:
        fail(_item(c), "gradient", f"max|grad| {c.gradient_max:.3g}", f"{gmax:.3g} (tolerance {tol.gradient_tol:g})")
    report = assess(x, c.species, potential, gmax, tol)
    if report.verdict != STABLE:
        fail(_item(c), "MS test", "stable", report.verdict)
    if report.contact_class != c.contact_class or report.n_contacts != c.n_contacts:
        fail(_item(c), "contact class", f"{c.contact_class} ({c.n_contacts} contacts)",
             f"{report.contact_class} ({report.n_contacts} contacts)")
    if not np.array_equal(report.adjacency, c.adjacency.astype(bool)):
        fail(_item(c), "contacts", f"{int(c.adjacency.sum() // 2)} pairs", f"{int(report.adjacency.sum() // 2)} pairs, "
             f"{int((report.adjacency != c.adjacency.astype(bool)).sum() // 2)} differ")
    scale = float(np.abs(report.eigenvalues).max())
    if not np.allclose(report.eigenvalues, c.eigenvalues, rtol=0, atol=SPECTRUM_RTOL * scale):
        k = int(np.abs(report.eigenvalues - c.eigenvalues).argmax())
        fail(_item(c), "Hessian spectrum", f"lambda_{k} = {c.eigenvalues[k]:.6g}", f"{report.eigenvalues[k]:.6g}")
    label = certificate(report.adjacency, c.species)
    if label != c.certificate:
        fail(_item(c), "certificate", c.certificate[:16] + "...", label[:16] + "...")


def _check_order(entry: CompositionEntry, settings: GrowthSettings, parents: frozenset, fail) -> None:
    order = sorted(entry.clusters, key=lambda c: (round(c.energy_per_bubble, 9), c.certificate))
    for k, c in enumerate(order, start=1):
        if c.index != k:
            fail(_item(c), "index order", f"index {c.index}", f"index {k} by U/N (ties by certificate)")
    by_index = {c.index: c for c in entry.clusters}
    for v in entry.variants:
        rep = by_index.get(v.index)
        if rep is None or rep.certificate != v.certificate or v.energy < rep.energy:
            fail(_item(v), "variant", "a higher minimum of its cluster's certificate",
                 "no such cluster" if rep is None else "other certificate or lower energy")
    index = MinimaIndex.of((), settings)
    for m in entry.all_minima():
        at, new = index.add(m)
        if not new:
            fail(_item(m), "same minimum", "a distinct minimum", f"the same minimum as {_item(index.items[at])}")
    if entry.n > 2:
        for m in entry.all_minima():
            for ref in m.parents:
                if ref not in parents:
                    fail(_item(m), "parent", ref, "no such cluster in the catalogue")


def _check_transition_states(entry: CompositionEntry, potential: Potential, settings: GrowthSettings, deep: bool,
                             fail) -> None:
    if not entry.transition_states:
        return
    tables, tol = potential.tables(), settings.minimiser
    classifier = Classifier.for_entry(entry, potential, settings) if deep else None
    used = ConnectSettings.from_dict({k[len("settings_"):]: v.item() if hasattr(v, "item") else v
                                      for k, v in entry.connect.items() if k.startswith("settings_")}) if deep else None
    for k, ts in enumerate(entry.transition_states, start=1):
        item = f"TS {k}"
        x = ts.positions.ravel().copy()
        u = float(energy(x, ts.species, *tables))
        if not abs(u - ts.energy) <= ENERGY_RTOL * max(1.0, abs(ts.energy)):
            fail(item, "energy", f"{ts.energy:.12g}", f"{u:.12g}")
        gmax = float(np.abs(gradient(x, ts.species, *tables)).max())
        if not gmax < tol.gradient_tol:
            fail(item, "gradient", f"max|grad| {ts.gradient_max:.3g}", f"{gmax:.3g} (tolerance {tol.gradient_tol:g})")
        neg, zero, _, _ = hessian_index(x, ts.species, potential, tol.zero_tol)
        if (neg, zero) != (1, 3):
            fail(item, "Hessian index", "1 negative, 3 zero eigenvalues", f"{neg} negative, {zero} zero")
        if deep:
            # both step sizes the search used; either reproducing the stored pair holds (the
            # mode's sign is arbitrary, so the pair is compared unordered)
            stored = sorted(_end_name(e) for e in ts.ends)
            found = [sorted(_end_name(e) for e in descent_ends(x, ts.species, classifier, used, step))
                     for step in (used.descent_step, used.check_step)]
            if stored not in found:
                fail(item, "ends", " / ".join(stored), " / ".join(found[0]) + f" (check step: {' / '.join(found[1])})")


def _end_name(end) -> str:
    return f"cluster {end.index}" + (f" variant {end.variant}" if end.variant else "") if end.kind == MINIMUM \
        else end.kind


def _check_records(entry: CompositionEntry, fail) -> None:
    for name, s in entry.samples.items():
        accounted = int(s.counts.sum()) + s.n_unstable + s.n_fragmented + s.n_unknown + s.n_not_placed
        if accounted != s.runs:
            fail(f"sample {name!r}", "outcomes", f"{s.runs} runs", f"{accounted} accounted for")
    for k, record in enumerate(entry.completeness_history + ([entry.completeness] if entry.completeness else [])):
        for key, value in record.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            if not math.isfinite(value) or (key.startswith(("added_", "visited_", "steps", "quench_runs")) and value < 0):
                fail(f"completeness record {k + 1}", key, "finite and non-negative", f"{value!r}")


def verify_composition(task: VerifyTask) -> CompositionReport:
    """Worker: every check of one composition."""
    e = task.entry
    report = CompositionReport(e.name, e.n, len(e.all_minima()), len(e.transition_states), len(e.samples))

    def fail(item, what, stored, recomputed):
        report.failures.append(Failure(e.name, item, what, str(stored), str(recomputed)))

    for m in e.all_minima():
        _check_minimum(m, task.potential, task.settings, fail)
    _check_order(e, task.settings, task.parents, fail)
    _check_transition_states(e, task.potential, task.settings, task.deep, fail)
    _check_records(e, fail)
    return report


def verify_catalog(catalog: Catalog, entries: list[CompositionEntry] | None = None, deep: bool = False,
                   workers: int = 1, progress=None) -> list[CompositionReport]:
    """One CompositionReport per entry (default: every composition, by N), through the parallel
    seam; progress(report) is called as each arrives."""
    entries = entries if entries is not None else [e for n in catalog.levels() for e in catalog.at(n)]
    refs = frozenset(m.ref for e in catalog.entries.values() for m in e.all_minima())
    tasks = [VerifyTask(e, catalog.potential, catalog.settings,
                        frozenset(r for r in refs if _below(r, e)), deep) for e in entries]
    return map_tasks(verify_composition, tasks, workers, 1, progress)


def _below(ref: str, entry: CompositionEntry) -> bool:
    """Whether `ref` names a cluster of one of entry's two parent compositions."""
    m = _PARENT.match(ref)
    if not m:
        return False
    name = m.group(1)
    return name in (f"{entry.n_s - 1}S{entry.n_l}L", f"{entry.n_s}S{entry.n_l - 1}L")
