"""Sweeps over the potential's exponents, the mixing rule and the size ratio: one catalogue per grid point.

A grid point is a Potential (m, n, mixing, ratio, cutoff).  Each is built (growth, then the
completeness check of every size) in a task of its own through the one parallel seam
(landscape.parallel: local processes or a Dask scheduler), in a private temporary folder on the
worker; the task returns the finished file's bytes and the parent writes them to
DIR/<Potential.name()>.h5 atomically.  So a killed sweep leaves only whole catalogues, the workers
need no shared file system, and a rerun builds only the points whose file is missing or holds
part of the work (that file travels with its task and is extended, so what else it holds is
kept; a file there that is not a readable catalogue stops the sweep, untouched).  With a quench
sample (runs > 0) every composition of the point is sampled with the sweep's seed.

The table (sweep_rows): one row per grid point and composition, with the counts by contact
class and, for the gap composition (3S3L), the paper's peripheral gap delta = (D - dS) / dS of the
(12,6) hyperstatic cluster closing on two small peripheral bubbles (analysis.gap, the reference
taken at ratio 1.4 with the grid's mixing rule), in its closed form (the reference's contact graph)
and its open form (that graph without the pair's contact) at every point where each is MS.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import asdict, dataclass, field

import numpy as np

from landscape.errors import InputError
from landscape.potentials.pair import Potential

REFERENCE_RATIO = 1.4
MAX_POINTS = 100_000
GAP_COMPOSITION = (3, 3)


@dataclass(frozen=True)
class SweepGrid:
    """The grid: every (m, n) x mixing x ratio, at one cutoff, N <= nmax."""

    potentials: tuple = ((12, 6), (15, 8), (20, 10), (30, 50))
    mixings: tuple = ("jkr", "cubic")
    ratios: tuple = tuple(np.round(np.linspace(1.0, 2.0, 11), 6))
    cutoff: float = 2.5
    nmax: int = 6
    compositions: tuple | None = None      # None: every composition up to nmax
    sample_runs: int = 0                   # quench runs per composition (0: no sample)
    seed: int = 0

    def __post_init__(self):
        if not self.potentials or not self.mixings or not self.ratios:
            raise InputError("a sweep needs at least one potential, mixing rule and ratio")
        if not 2 <= self.nmax <= 8:
            raise InputError(f"--nmax of a sweep must be between 2 and 8, got {self.nmax}")
        if not 0 <= self.sample_runs <= 10**7:
            raise InputError(f"--runs must be in [0, 1e7], got {self.sample_runs}")
        for r in self.ratios:
            if not (np.isfinite(r) and 1.0 <= r <= 5.0):
                raise InputError(f"every ratio must be in [1, 5], got {r}")
        size = len(self.potentials) * len(self.mixings) * len(self.ratios)
        if size > MAX_POINTS:
            raise InputError(f"a sweep of {size} grid points is more than {MAX_POINTS}: split it")
        self.points()                 # each Potential checks its exponents, mixing rule and cutoff

    def points(self) -> list[Potential]:
        return [Potential(m, n, mixing, float(ratio), self.cutoff)
                for (m, n) in self.potentials for mixing in self.mixings for ratio in self.ratios]

    def as_dict(self) -> dict:
        d = asdict(self)
        d["ratios"] = [float(r) for r in self.ratios]
        return d


def parse_ratios(text: str) -> tuple:
    """'1.0:2.0:11' (first:last:count, inclusive) or '1.2,1.4' -> ratios, rounded to 1e-6."""
    try:
        if ":" in text:
            lo, hi, count = text.split(":")
            if int(count) < 1:
                raise ValueError
            values = np.linspace(float(lo), float(hi), int(count))
        else:
            values = np.array([float(t) for t in text.split(",") if t.strip()])
    except ValueError:
        raise InputError(f"--ratios takes FIRST:LAST:COUNT (e.g. 1.0:2.0:11) or a comma list, got {text!r}") from None
    if len(values) == 0 or not np.all(np.isfinite(values)):
        raise InputError(f"--ratios must be finite numbers, got {text!r}")
    return tuple(dict.fromkeys(float(v) for v in np.round(values, 6)))


def point_path(folder: str, potential: Potential) -> str:
    return os.path.join(folder, potential.name() + ".h5")


def finished_catalog(path: str, grid: SweepGrid):
    """The catalogue at path if it holds every composition the grid asks for, each checked (and
    sampled when asked), else None (no file, or one holding part of the work).  InputError if a
    file is there that is not a readable catalogue: the sweep never writes over it."""
    from enumerate.grow import planned
    from landscape.storage.hdf5 import read_catalog

    if not os.path.exists(path):
        return None
    try:
        catalog = read_catalog(path)
    except InputError as e:
        raise InputError(f"{e}; the sweep would build its grid point in its place: move it away "
                         "(or delete it) and run the sweep again") from None
    for key in planned(grid.nmax, list(grid.compositions) if grid.compositions else None):
        entry = catalog.entries.get(key)
        if entry is None or not entry.completeness:
            return None
        if grid.sample_runs and sample_name(grid) not in entry.samples and entry.clusters:
            return None
    return catalog


def sample_name(grid: SweepGrid) -> str:
    return f"sweep-quench-seed{grid.seed}-runs{grid.sample_runs}"


@dataclass(frozen=True)
class PointTask:
    """One grid point to build; existing: the bytes of an incomplete catalogue of it already in the
    sweep's folder (the build extends it, keeping whatever else it holds), or None."""
    potential: Potential
    grid: SweepGrid
    existing: bytes | None = None


def build_point(task: PointTask) -> bytes:
    """Worker: the grid point's catalogue, built (and sampled) in a temporary folder; its bytes."""
    from enumerate.build import build, plan_build
    from landscape.parallel import local_only
    from landscape.settings import HoppingSettings, SurveySettings

    grid = task.grid
    with local_only(), tempfile.TemporaryDirectory(prefix="sweep-") as tmp:
        out = point_path(tmp, task.potential)
        if task.existing is not None:
            with open(out, "wb") as f:
                f.write(task.existing)
        plan = plan_build(out, task.potential, grid.nmax, list(grid.compositions) if grid.compositions else None,
                          complete=True)
        build(plan, task.potential, HoppingSettings(), SurveySettings(), workers=1)
        if grid.sample_runs:
            _sample_every_composition(out, grid)
        with open(out, "rb") as f:
            return f.read()


def _sample_every_composition(path: str, grid: SweepGrid) -> None:
    from landscape.sampling.quench import sample_quench
    from landscape.settings import QuenchSettings
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import chain, merge_samples, update_catalog

    catalog = read_catalog(path)
    name = sample_name(grid)
    merges = []
    for key, entry in sorted(catalog.entries.items()):
        if entry.clusters and name not in entry.samples:
            sample = sample_quench(entry, catalog.potential, catalog.settings, grid.sample_runs, grid.seed, name,
                                   QuenchSettings(), 1)
            merges.append(merge_samples(path, key, {name: sample}, [c.certificate for c in entry.clusters]))
    update_catalog(path, chain(*merges), computed=catalog)      # one write for all of them


def pairs_taking_turns(points: list[Potential]) -> list[Potential]:
    """points reordered so that exponent pairs take turns: each pair's first point, then each
    pair's second, ...  Each (m, n) compiles kernels of its own (exponents are compile-time
    constants); in this order, on a first run, workers compile different pairs side by side
    rather than the same pair at once (numba's cache then hands each pair's kernels to all)."""
    turn: dict[tuple, int] = {}
    ranked = []
    for p in points:
        pair = (p.m, p.n)
        ranked.append((turn.get(pair, 0), len(ranked), p))
        turn[pair] = turn.get(pair, 0) + 1
    return [p for _, _, p in sorted(ranked, key=lambda r: r[:2])]


def _digest(path: str) -> str | None:
    """sha256 of the file at path (None if there is none)."""
    try:
        with open(path, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except FileNotFoundError:
        return None


@dataclass
class SweepRun:
    """What run_sweep did: paths of the points built (extended: those of them whose file held part
    of the work and was extended) and kept, and the kept points' catalogues as read (path ->
    Catalog; sweep_rows takes them rather than reading each file again)."""

    built: list
    kept: list
    extended: list
    read: dict


def run_sweep(grid: SweepGrid, folder: str, workers: int = 1, progress=None) -> SweepRun:
    """Build every grid point whose catalogue DIR lacks, or holds only in part (a sweep of a
    smaller grid, or without the sample: that file is extended, not replaced).  progress(path)
    is called as each point lands.  InputError, before anything is built, if a point's file is
    not a readable catalogue; Conflict, once every other point is written, if another command
    wrote a point's file while the sweep built it (the sweep's result for it is then in a side
    file)."""
    from landscape.parallel import stream_tasks
    from landscape.storage.atomic import atomic_file
    from landscape.storage.updates import Conflict, locked, side_file

    if os.path.exists(folder) and not os.path.isdir(folder):
        raise InputError(f"--out {folder} exists and is not a folder: a sweep writes a folder of catalogues")
    os.makedirs(folder, exist_ok=True)
    paths = {p: point_path(folder, p) for p in grid.points()}
    read = {}
    for path in paths.values():
        catalog = finished_catalog(path, grid)
        if catalog is not None:
            read[path] = catalog
    todo = pairs_taking_turns([p for p, path in paths.items() if path not in read])
    kept = [path for path in paths.values() if path in read]
    built = []
    extended = [paths[p] for p in todo if os.path.exists(paths[p])]
    there = set(extended)
    sent: dict[str, str | None] = {}      # path -> digest of the file its task extends (None: no file)

    def task(p: Potential) -> PointTask:
        path = paths[p]
        if path not in there:
            sent[path] = None
            return PointTask(p, grid)
        with open(path, "rb") as f:
            existing = f.read()
        sent[path] = hashlib.sha256(existing).hexdigest()
        return PointTask(p, grid, existing)

    conflicts = []                        # (path, side file) of points another command wrote meanwhile
    for potential, data in zip(todo, stream_tasks(build_point, map(task, todo), workers)):
        path = paths[potential]
        with locked(path):
            # another command may have written the point's file since its task was sent: then
            # this result is kept beside it, not written over it, and the other points go on
            if _digest(path) != sent[path]:
                side = side_file(path)
                with atomic_file(side) as tmp, open(tmp, "wb") as f:
                    f.write(data)
                conflicts.append((path, side))
                continue
            with atomic_file(path) as tmp, open(tmp, "wb") as f:
                f.write(data)
        built.append(path)
        if progress is not None:
            progress(path)
    if conflicts:
        raise Conflict(f"{len(conflicts)} point file(s) were written by another command while the sweep built "
                       f"them, and the sweep's results are kept beside them ({', '.join(s for _, s in conflicts)}); "
                       f"the other {len(built)} built point(s) were written")
    return SweepRun(built, kept, extended, read)


@dataclass
class SweepRow:
    """One grid point and composition of the table (gap and sample columns may be empty)."""

    m: float
    n: float
    mixing: str
    ratio: float
    cutoff: float
    well_width: float
    N: int
    composition: str
    total: int
    isostatic: int
    hyperstatic: int
    hypostatic: int
    variants: int
    gap_closed: float | None = None          # delta of the closed form (pair in contact)
    gap_closed_index: int | None = None
    gap_closed_delta_r: float | None = None  # Delta R to the cluster it was followed from
    gap_open: float | None = None
    gap_open_index: int | None = None
    gap_open_delta_r: float | None = None
    dL_over_dS: float | None = None          # of the form reported first (closed, else open)
    spearman_rho: float | None = None        # probability against U/N over the sampled clusters
    matched_at_reference: int = 0            # clusters whose certificate the reference point holds too
    probabilities: list = field(default_factory=list)
    # per cluster: its index at the reference point (the grid's ratio nearest 1.4, same m, n and
    # mixing) by certificate, and its Delta R to that cluster; None where the certificate is not there
    reference_index: list = field(default_factory=list)
    delta_r_to_reference: list = field(default_factory=list)


def sweep_rows(grid: SweepGrid, folder: str, read: dict | None = None) -> list[SweepRow]:
    """The table of a finished sweep (every point's file in `folder`); read: path -> Catalog of
    points already read (SweepRun.read), the others are read from their files."""
    from scipy.stats import spearmanr

    from landscape.storage.hdf5 import read_catalog

    from landscape.identity.distance import align

    read = read or {}
    paths = {p: point_path(folder, p) for p in grid.points()}
    catalogs = {p: read[path] if path in read else read_catalog(path) for p, path in paths.items()}
    gaps = _followed_gaps(grid, catalogs)
    nearest = min(grid.ratios, key=lambda r: (abs(r - REFERENCE_RATIO), r))
    rows = []
    for p, catalog in catalogs.items():
        for n in catalog.levels():
            for e in catalog.at(n):
                c = e.class_counts()
                row = SweepRow(float(p.m), float(p.n), p.mixing, p.ratio, p.cutoff, p.well_width(), n, e.name, len(e.clusters),
                               c["isostatic"], c["hyperstatic"], c["hypostatic"], len(e.variants))
                for result in gaps.get((p, (e.n_s, e.n_l)), []):
                    setattr(row, f"gap_{result.form}", float(result.delta))
                    setattr(row, f"gap_{result.form}_index", int(result.index))
                    setattr(row, f"gap_{result.form}_delta_r", float(result.delta_r))
                    if row.dL_over_dS is None:
                        row.dL_over_dS = float(result.dL_over_dS)
                at_ref = catalogs[Potential(p.m, p.n, p.mixing, float(nearest), p.cutoff)].entries.get((e.n_s, e.n_l))
                by_cert = {c.certificate: c for c in at_ref.clusters} if at_ref is not None else {}
                for cl in e.clusters:
                    match = by_cert.get(cl.certificate)
                    row.reference_index.append(None if match is None else int(match.index))
                    row.delta_r_to_reference.append(None if match is None else float(
                        align(match.positions, match.species, cl.positions, cl.species).distance))
                row.matched_at_reference = sum(i is not None for i in row.reference_index)
                sample = e.samples.get(sample_name(grid)) if grid.sample_runs else None
                if sample is not None:
                    row.probabilities = [float(x) for x in sample.probability]
                    seen = sample.probability > 0
                    if seen.sum() > 2:
                        rho = spearmanr([cl.energy_per_bubble for cl, s in zip(e.clusters, seen) if s],
                                        sample.probability[seen])[0]
                        row.spearman_rho = None if not np.isfinite(rho) else float(rho)
                rows.append(row)
    return rows


def _followed_gaps(grid: SweepGrid, catalogs: dict) -> dict:
    """{(potential, GAP_COMPOSITION): [GapResult, ...]} for every point that holds the composition: the
    closed and open forms of the reference cluster of the grid's mixing rule (analysis.gap)."""
    from landscape.analysis import gap

    out = {}
    if GAP_COMPOSITION not in next(iter(catalogs.values())).entries:
        return out
    for mixing in grid.mixings:
        ref_pot = Potential(12, 6, mixing, REFERENCE_RATIO, grid.cutoff)
        ref_entry = (catalogs[ref_pot].entries[GAP_COMPOSITION] if ref_pot in catalogs else
                     gap.entry_for(ref_pot, GAP_COMPOSITION, workers=1))
        reference, pair = gap.reference_cluster(ref_entry, ref_pot)
        for pot, catalog in catalogs.items():
            if pot.mixing == mixing:
                out[(pot, GAP_COMPOSITION)] = gap.follow_gap(reference, pair, catalog.entries[GAP_COMPOSITION], pot)
    return out


def write_table(rows: list[SweepRow], grid: SweepGrid, folder: str) -> tuple[str, str]:
    """DIR/sweep.csv (every column but the per-cluster lists) and DIR/sweep.json (the grid and every row)."""
    import csv

    from landscape.storage.atomic import atomic_file

    csv_path, json_path = os.path.join(folder, "sweep.csv"), os.path.join(folder, "sweep.json")
    columns = [f for f in SweepRow.__dataclass_fields__
               if f not in ("probabilities", "reference_index", "delta_r_to_reference")]
    with atomic_file(csv_path) as tmp:
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(columns)
            for r in rows:
                w.writerow(["" if getattr(r, c) is None else getattr(r, c) for c in columns])
    with atomic_file(json_path) as tmp:
        with open(tmp, "w") as f:
            json.dump({"grid": grid.as_dict(), "rows": [asdict(r) for r in rows]}, f, indent=1)
    return csv_path, json_path


def read_table(folder: str) -> tuple[dict, list[dict]]:
    """(grid, rows) from DIR/sweep.json."""
    path = os.path.join(folder, "sweep.json")
    if not os.path.isfile(path):
        raise InputError(f"{folder} holds no sweep.json: run `clusters sweep --out {folder}` first")
    try:
        with open(path) as f:
            data = json.load(f)
        return data["grid"], data["rows"]
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"{path} is not a sweep table: {exc}") from None
