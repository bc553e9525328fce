"""Build a catalogue file: grow what the file lacks, check each size when asked, and write.

This is what `clusters build` does, as one function: reuse of what `out` already holds (same
potential and growth settings), resuming a build a checkpoint wrote part of, the per-size
completeness check before the next size grows from it, checkpoints every
Checkpoints.SECONDS, and the final locked merge into the file as it is then.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

from enumerate.completeness import CompositionCheck, run_completeness
from enumerate.grow import grow, planned
from landscape.errors import InputError
from landscape.model.composition import NMAX_LIMIT
from landscape.model.records import Catalog, CompositionEntry
from landscape.potentials.pair import Potential
from landscape.settings import CHECK_FROM_N, NMAX_DEFAULT, GrowthSettings, HoppingSettings, SurveySettings
from landscape.storage.hdf5 import read_catalog
from landscape.storage.updates import Checkpoints, chain, check_writable, merge_build, merge_completeness, update_catalog


@dataclass
class BuildPlan:
    """What a build will do before it does it (for the messages a user sees first)."""

    out: str
    nmax: int
    compositions: list | None
    complete: bool                   # each size is checked before the next grows from it
    reuse: Catalog | None            # what `out` holds, taken as it is
    planned: int                     # compositions the build covers
    held: int                        # of them, already in `out`
    unchecked: int                   # of those, not yet checked (when complete)

    @property
    def resuming(self) -> bool:
        return 0 < self.held < self.planned or (self.complete and self.unchecked > 0)


@dataclass
class BuildResult:
    """What a build did: `written` is None when the file already held everything."""

    catalog: Catalog                 # the grown catalogue (with what was reused)
    written: Catalog | None          # what the file holds now, if this build wrote it
    checks: list[CompositionCheck] = field(default_factory=list)
    checked: list[CompositionEntry] = field(default_factory=list)
    minimisations: int = 0           # of the compositions grown here
    seconds: float = 0.0


def plan_build(out: str, potential: Potential, nmax: int | None = None, compositions: list | None = None,
               complete: bool | None = None, fresh: bool = False,
               settings: GrowthSettings = GrowthSettings()) -> BuildPlan:
    """Check the request and the file at `out` (InputError: a bad size, a file that is not a
    catalogue or holds other parameters, a file a rewrite would damage) and say what is to do.
    nmax: default the largest of `compositions`, else landscape.settings.NMAX_DEFAULT; complete: default on
    from N = CHECK_FROM_N."""
    if nmax is None:
        nmax = max(a + b for a, b in compositions) if compositions else NMAX_DEFAULT
    if not 2 <= nmax <= NMAX_LIMIT:
        raise InputError(f"--nmax must be between 2 and {NMAX_LIMIT}, got {nmax}")
    for a, b in compositions or []:
        if a + b > nmax:
            raise InputError(f"composition {a}S{b}L has N = {a + b} > --nmax {nmax}")
    complete = complete if complete is not None else nmax >= CHECK_FROM_N
    reuse = None
    if os.path.exists(out):
        existing = read_catalog(out)  # InputError if it is not a catalogue: never overwritten
        if not fresh:
            if existing.potential != potential or existing.settings != settings:
                raise InputError(f"{out} holds a catalogue with other parameters ({existing.potential}); "
                                 "choose another --out or remove it")
            reuse = existing
    keys = planned(nmax, compositions)
    held = sum(k in reuse.entries for k in keys) if reuse is not None else 0
    unchecked = sum(1 for k in keys if k in reuse.entries and not reuse.entries[k].completeness) if held else 0
    if held < len(keys) or fresh or (complete and unchecked):
        check_writable(out)      # before the work, not after it
    return BuildPlan(out, nmax, compositions, complete, reuse, len(keys), held, unchecked)


def build(plan: BuildPlan, potential: Potential, hopping: HoppingSettings, survey: SurveySettings,
          fresh: bool = False, workers: int = 1, progress: bool = False,
          settings: GrowthSettings = GrowthSettings()) -> BuildResult:
    """Grow what plan.out lacks (every composition when fresh), check each size first when
    plan.complete, and merge the result into the file as it is then (landscape.storage.updates)."""
    start = time.perf_counter()
    checks, checked = [], []
    checkpoints = Checkpoints(plan.out, fresh, checks)

    def check_level(catalog, n):
        def keep(check):             # every check reaches the file by the next checkpoint
            checks.append(check)
            checkpoints(catalog)
        todo = [e for e in catalog.at(n) if e.clusters and not e.completeness]
        run_completeness(catalog, todo, hopping, workers, progress, survey, after_each=keep)
        checked.extend(todo)

    catalog = grow(potential, plan.nmax, plan.compositions, settings, workers, reuse=plan.reuse, progress=progress,
                   checkpoint=checkpoints, after_level=check_level if plan.complete else None)
    # the grown compositions the file lacks, then every check's record and minima for those it
    # holds (reused, or written by a checkpoint before their check); a record already there is not repeated
    merges = [merge_build(plan.out, catalog, fresh=fresh and not checkpoints.writes),
              merge_completeness(plan.out, checks)]
    written = update_catalog(plan.out, chain(*merges), computed=catalog, check_parameters=False)  # merge_build checks
    if written is None and checkpoints.writes:
        written = read_catalog(plan.out)         # the last checkpoint wrote everything
    grown = sum(e.stats.get("minimisations", 0) for k, e in catalog.entries.items()
                if plan.reuse is None or k not in plan.reuse.entries)
    return BuildResult(catalog, written, checks, checked, grown, time.perf_counter() - start)
