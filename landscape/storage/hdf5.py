"""Catalogue files (HDF5).  One file per (potential, mixing, ratio, cutoff).

Layout (docs/file-format.md):
  /                      attrs: format, format_version, package_version, created,
                         potential_m, potential_n, mixing, ratio, cutoff, sigma_S, sigma_L,
                         contact_rule, canonical_geometry_rule, index_rule, species_codes,
                         growth_* (every GrowthSettings field), nmax
  /N{n}/{n_S}S{n_L}L     attrs: n, n_S, n_L, n_clusters, n_isostatic, n_hyperstatic,
                         n_hypostatic, n_variants, stats_* (growth statistics)
      index (K,) int, positions (K,N,2), species (K,N) int8, energy (K,),
      energy_per_bubble (K,), n_contacts (K,), contacts (K,N,N) uint8 adjacency,
      class (K,) str, certificate (K,) str, hessian_eigenvalues (K,2N),
      gradient_max (K,), ambiguous (K,) bool, parents (K,) str ("3S2L:4 2S3L:1v1"),
      found_by (K,) str
      variants/          the same datasets for same-certificate, higher-energy minima,
                         plus variant (V,) int; index says which cluster each belongs to.
      samples/NAME       attrs protocol, parameters (JSON), seed, runs, n_classified,
                         n_unstable, n_fragmented, n_unknown, created; datasets index,
                         count, probability, stderr (K,), unknown_positions (U,N,2),
                         unknown_certificates (U,)
      attrs complete_*   results of the completeness check (complete_history: all)
      attrs graph_certificate  the latest `clusters certify` record (JSON)
      transition_states/ attrs connect_* (search settings and statistics); datasets positions
                         (T,N,2), species, energy, hessian_eigenvalues (T,2N), negative_eigenvalue,
                         gradient_max, certificate, end0_/end1_ kind, index, variant, energy,
                         degenerate, broken, made ("S0-L3 ..."), found_by, step_agrees, first_start
Writes go to a temporary file in the same folder, renamed into place at the end.
"""
from __future__ import annotations

import collections.abc
import contextlib
import datetime as _dt
import json
import math
import os
import re
import shutil

import h5py
import numpy as np

from landscape import __version__
from landscape.storage.atomic import atomic_file
from landscape.storage.provenance import extended
from landscape.model.records import (FRAGMENTED, MINIMUM, MISSING, STAT_KEYS, TEXT_FIELDS, UNSTABLE, Catalog, Cluster,
                               CompositionEntry, End, Sample, TransitionState, minima_arrays, minima_from_arrays)
from landscape.model.composition import composition_name, parse_composition
from landscape.identity.contacts import (CONTACT_RULE, HYPERSTATIC, HYPOSTATIC, ISOSTATIC, contact_names,
                                parse_contact_names)
from landscape.errors import InputError
from landscape.identity.labels import CANONICAL_GEOMETRY_RULE
from landscape.potentials.pair import Potential
from landscape.settings import GrowthSettings

FORMAT = "bubble-clusters catalogue"
FORMAT_VERSION = 3   # 2: transition_states/ groups; 3: a Fletcher-32 checksum on every non-empty
                     # dataset, text as fixed-width ASCII, and the `provenance` history
INDEX_RULE = "1, 2, ... by ascending U/N (rounded to 1e-9), ties by certificate"


def _read_array(group: h5py.Group, name: str) -> np.ndarray:
    """The whole dataset `name` of group; KeyError if there is none.  Through h5py's low-level
    read: a catalogue holds thousands of small datasets, and the high-level one's overhead per
    dataset is three times this one's (the same array)."""
    dataset = h5py.h5d.open(group.id, name.encode())
    out = np.empty(dataset.shape, dtype=dataset.dtype)
    if out.size:
        try:
            dataset.read(h5py.h5s.ALL, h5py.h5s.ALL, out)
        except OSError:
            raise InputError(f"{group.file.filename}:{group.name.rstrip('/')}/{name}: its data fail their checksum "
                             "or cannot be read: the file is damaged (restore it from a copy)") from None
    return out


def _put(group: h5py.Group, name: str, values, **options) -> None:
    """One dataset, with a Fletcher-32 checksum (HDF5 checks it on every read) unless empty."""
    values = np.asarray(values)
    group.create_dataset(name, data=values, fletcher32=values.size > 0, **options)


def _put_text(group: h5py.Group, name: str, texts: list[str]) -> None:
    """ASCII strings as one fixed-width array: variable-length strings cost each dataset a
    heap of its own, most of the file for a catalogue of many small compositions."""
    _put(group, name, np.array([t.encode("ascii") for t in texts], dtype=f"S{max([len(t) for t in texts] + [1])}"))


def _write_minima(group: h5py.Group, minima: list[Cluster], n: int):
    for name, values in minima_arrays(minima, n).items():
        if name in TEXT_FIELDS:
            _put_text(group, name, values)
        elif name == "contacts" and len(minima) >= 64:
            # 0/1 matrices: gzip shrinks them about tenfold (the float arrays do not gain)
            _put(group, name, values, compression="gzip", compression_opts=4)
        else:
            _put(group, name, values)
        if name == "energy":
            _put(group, "energy_per_bubble", np.array([c.energy_per_bubble for c in minima], dtype=float))


def _read_minima(d: dict) -> list[Cluster]:
    """Clusters from the arrays of one set of minima (_load_minima)."""
    return minima_from_arrays({**d, **{name: [_text(v) for v in d[name]] for name in TEXT_FIELDS}})


def _write_sample(group: h5py.Group, sample: Sample, n: int):
    a = group.attrs
    a["protocol"], a["seed"], a["runs"] = sample.protocol, sample.seed, sample.runs
    a["parameters"] = json.dumps(sample.parameters, sort_keys=True)
    a["n_classified"], a["n_unstable"] = sample.classified, sample.n_unstable
    a["n_fragmented"], a["n_unknown"] = sample.n_fragmented, sample.n_unknown
    a["n_not_placed"] = sample.n_not_placed
    a["created"] = sample.created
    _put(group, "index", np.arange(1, sample.counts.shape[0] + 1))
    _put(group, "count", sample.counts.astype(np.int64))
    _put(group, "probability", sample.probability)
    _put(group, "stderr", sample.stderr)
    unknown = sample.unknown_positions if sample.unknown_positions is not None else np.zeros((0, n, 2))
    _put(group, "unknown_positions", unknown)
    _put_text(group, "unknown_certificates", list(sample.unknown_certificates))


def _read_sample(name: str, group: h5py.Group, n_clusters: int) -> Sample:
    """One stored sample; its counts must be K = n_clusters non-negative integers and its run
    tallies non-negative and no more than its runs (InputError naming the dataset)."""
    a = group.attrs
    parameters = json.loads(_text(a["parameters"]))
    n_unstable = int(a["n_unstable"])
    if "n_not_placed" in a:
        n_not_placed = int(a["n_not_placed"])
    else:   # files before n_not_placed counted placement failures as not MS
        n_not_placed = int(parameters.get("runs_not_placed", 0))
        n_unstable -= n_not_placed
    counts = _read_array(group, "count")
    where = f"samples/{name}"
    if counts.shape != (n_clusters,) or not np.issubdtype(counts.dtype, np.integer) or np.any(counts < 0):
        raise InputError(f"{where}/count must hold {n_clusters} non-negative integers (one per cluster), "
                         f"got shape {counts.shape} of {counts.dtype}")
    tallies = [n_unstable, n_not_placed, int(a["n_fragmented"]), int(a["n_unknown"])]
    if min(tallies) < 0 or int(counts.sum()) + sum(tallies) > int(a["runs"]):
        raise InputError(f"{where}: its counts and tallies must be non-negative and add up to at most "
                         f"its {int(a['runs'])} runs")
    return Sample(name=name, protocol=_text(a["protocol"]), parameters=parameters,
                  seed=int(a["seed"]), runs=int(a["runs"]), counts=counts,
                  n_unstable=n_unstable, n_fragmented=int(a["n_fragmented"]),
                  n_unknown=int(a["n_unknown"]), unknown_positions=_read_array(group, "unknown_positions"),
                  unknown_certificates=[_text(c) for c in _read_array(group, "unknown_certificates")],
                  created=_text(a["created"]), n_not_placed=n_not_placed)


def _write_transition_states(group: h5py.Group, entry) -> None:
    tss, n = entry.transition_states, entry.n
    T = len(tss)
    group.attrs.update({f"connect_{k}": v for k, v in entry.connect.items()})
    _put(group, "positions", np.array([t.positions for t in tss]).reshape(T, n, 2))
    _put(group, "species", np.array([t.species for t in tss], dtype=np.int8).reshape(T, n))
    _put(group, "energy", np.array([t.energy for t in tss], dtype=float))
    _put(group, "hessian_eigenvalues", np.array([t.eigenvalues for t in tss]).reshape(T, 2 * n))
    _put(group, "negative_eigenvalue", np.array([t.negative_eigenvalue for t in tss], dtype=float))
    _put(group, "gradient_max", np.array([t.gradient_max for t in tss], dtype=float))
    _put_text(group, "certificate", [t.certificate for t in tss])
    for side in (0, 1):
        _put_text(group, f"end{side}_kind", [t.ends[side].kind for t in tss])
        _put(group, f"end{side}_index", np.array([t.ends[side].index for t in tss], dtype=np.int64))
        _put(group, f"end{side}_variant", np.array([t.ends[side].variant for t in tss], dtype=np.int64))
        _put(group, f"end{side}_energy", np.array([t.ends[side].energy for t in tss], dtype=float))
    _put(group, "degenerate", np.array([t.degenerate for t in tss], dtype=bool))
    _put_text(group, "broken", [contact_names(t.broken, t.species) for t in tss])
    _put_text(group, "made", [contact_names(t.made, t.species) for t in tss])
    _put_text(group, "found_by", [t.found_by for t in tss])
    _put(group, "step_agrees", np.array([t.step_agrees for t in tss], dtype=bool))
    _put(group, "first_start", np.array([t.first_start for t in tss], dtype=np.int64))


def _read_transition_states(group: h5py.Group, entry: CompositionEntry):
    """The stored transition states of `entry`, checked: one row per TS in every dataset, finite
    energies and Hessian eigenvalues, known end kinds, and every end at a minimum naming one of
    the entry's clusters or variants (InputError naming the dataset, '/energy' etc.)."""
    d = {name: _read_array(group, name) for name in group}     # it holds datasets only
    T = len(d["energy"])
    for name, values in d.items():
        if values.shape[:1] != (T,):
            raise InputError(f"/{name} has {values.shape[:1]} rows, /energy {T}")
    for name in ("positions", "energy", "hessian_eigenvalues", "negative_eigenvalue", "gradient_max"):
        if not np.issubdtype(d[name].dtype, np.floating) or not np.all(np.isfinite(d[name])):
            raise InputError(f"/{name} must hold finite floating-point numbers")
    known = {(c.index, 0) for c in entry.clusters} | {(v.index, v.variant) for v in entry.variants}
    for side in (0, 1):
        kinds = [_text(v) for v in d[f"end{side}_kind"]]
        if not set(kinds) <= _END_KINDS:
            raise InputError(f"/end{side}_kind holds {sorted(set(kinds) - _END_KINDS)[0]!r}; known: "
                             f"{', '.join(sorted(_END_KINDS))}")
        for k, kind in enumerate(kinds):
            end = (int(d[f"end{side}_index"][k]), int(d[f"end{side}_variant"][k]))
            if kind == MINIMUM and end not in known:
                raise InputError(f"/end{side}_index: transition state {k + 1} ends at cluster {end[0]}"
                                 + (f" variant {end[1]}" if end[1] else "")
                                 + f", which {entry.name} does not hold (1..{len(entry.clusters)})")
    # each column converted once (as in _read_minima), then split into transition states
    positions, species = d["positions"].astype(float), d["species"].astype(np.int64)
    eigenvalues = d["hessian_eigenvalues"].astype(float)
    energy, gradient_max = d["energy"].tolist(), d["gradient_max"].tolist()
    step_agrees, first_start = d["step_agrees"].tolist(), d["first_start"].tolist()
    texts = {name: [_text(v) for v in d[name]] for name in ("certificate", "broken", "made", "found_by",
                                                            "end0_kind", "end1_kind")}
    sides = [list(zip(texts[f"end{s}_kind"], d[f"end{s}_index"].tolist(), d[f"end{s}_variant"].tolist(),
                      d[f"end{s}_energy"].tolist())) for s in (0, 1)]
    out = []
    for k in range(len(energy)):
        ends = tuple(End(*side[k]) for side in sides)
        out.append(TransitionState(positions[k], species[k], energy[k], texts["certificate"][k], eigenvalues[k],
                                   gradient_max[k], ends, parse_contact_names(texts["broken"][k]),
                                   parse_contact_names(texts["made"][k]), texts["found_by"][k],
                                   bool(step_agrees[k]), first_start[k]))
    connect = {k[len("connect_"):]: _plain(v) for k, v in group.attrs.items() if k.startswith("connect_")}
    return out, connect


_END_KINDS = {MINIMUM, MISSING, FRAGMENTED, UNSTABLE}


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _write_root(f: h5py.File, catalog: Catalog) -> None:
    """The file's attributes: format, potential, rules, growth settings, nmax, provenance."""
    p = catalog.potential
    a = f.attrs
    a["format"] = FORMAT
    a["format_version"] = FORMAT_VERSION
    a["package_version"] = __version__
    a["created"] = catalog.meta.get("created") or _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    a["potential_m"], a["potential_n"] = p.m, p.n
    a["mixing"], a["ratio"], a["cutoff"] = p.mixing, p.ratio, p.cutoff
    a["sigma_S"], a["sigma_L"] = p.diameters
    a["well_width"] = p.well_width()
    a["contact_rule"] = CONTACT_RULE
    a["canonical_geometry_rule"] = CANONICAL_GEOMETRY_RULE
    a["index_rule"] = INDEX_RULE
    a["species_codes"] = "0 = S (small), 1 = L (large)"
    a["units"] = "energy eps_LL, length sigma_LL (sigma_L = 1), mass 1, k_B = 1"
    for key, value in catalog.settings.as_dict().items():
        a[f"growth_{key}"] = value
    a["nmax"] = catalog.nmax
    a["provenance"] = json.dumps(extended(catalog.meta.get("provenance", [])))


def _group_name(key: tuple[int, int]) -> str:
    return f"N{key[0] + key[1]}/{composition_name(*key)}"


def _write_entry(f: h5py.File, entry: CompositionEntry) -> None:
    """One composition's group: its attributes, minima, variants, transition states, samples."""
    g = f.create_group(_group_name((entry.n_s, entry.n_l)))
    counts = entry.class_counts()
    g.attrs.update({"n": entry.n, "n_S": entry.n_s, "n_L": entry.n_l,
                    "n_clusters": len(entry.clusters), "n_variants": len(entry.variants),
                    **{f"n_{k}": v for k, v in counts.items()},
                    **{f"stats_{k}": int(entry.stats.get(k, 0)) for k in STAT_KEYS}})
    g.attrs.update({f"complete_{k}": v for k, v in entry.completeness.items()})
    if entry.completeness_history:
        g.attrs["complete_history"] = json.dumps(entry.completeness_history, sort_keys=True)
    if entry.graph_certificate:
        g.attrs["graph_certificate"] = json.dumps(entry.graph_certificate, sort_keys=True)
    _write_minima(g, entry.clusters, entry.n)
    _write_minima(g.create_group("variants"), entry.variants, entry.n)
    if entry.connect:
        _write_transition_states(g.create_group("transition_states"), entry)
    samples = g.create_group("samples")
    for sample in entry.samples.values():
        _write_sample(samples.create_group(sample.name), sample, entry.n)


# HDF5 reuses only part of the space a replaced group frees (tens of kB per small write for a
# shipped catalogue, with the persistent free-space manager the files are made with).  So a file
# that has grown by more than this share since it was last written whole is written whole again,
# which compacts it: the extra work is at most one full write per that much growth.
_MAX_GROWTH = 0.5
_LIBVER = ("v110", "latest")      # single-chunk datasets: no B-tree each


def write_catalog(catalog: Catalog, path: str) -> None:
    """Write atomically (landscape.storage.atomic: a temporary file beside `path`, then a rename; SIGINT
    and SIGTERM wait for the write).  A file it replaces keeps its permissions.

    A catalogue read lazily from the file at `path` (read_catalog(..., lazy=True), as
    storage.updates does under the lock) and the file unchanged since: the temporary file is a
    byte copy of the file with only the compositions that were loaded (or added, or removed)
    written again, so that a write costs what it changes plus one copy of the bytes, not a
    rewrite of every composition.  Either way the file is replaced by one rename."""
    entries = catalog.entries
    in_place = isinstance(entries, LazyEntries) and entries.copy_is_safe(path)
    try:
        with atomic_file(path, defer=True) as tmp:
            if in_place:
                shutil.copyfile(os.path.realpath(path), tmp)
                with h5py.File(tmp, "r+", libver=_LIBVER) as f:
                    _write_root(f, catalog)
                    for key in entries.stale_groups():
                        if _group_name(key) in f:
                            del f[_group_name(key)]
                    for entry in entries.loaded():
                        _write_entry(f, entry)
                    for level in [name for name, g in f.items() if len(g) == 0]:
                        del f[level]
            else:
                with h5py.File(tmp, "w", libver=_LIBVER, fs_strategy="fsm", fs_persist=True) as f:
                    _write_root(f, catalog)
                    for entry in sorted(catalog.entries.values(), key=lambda e: (e.n, -e.n_s)):
                        _write_entry(f, entry)
                with h5py.File(tmp, "r+") as f:
                    f.attrs["compacted_size"] = os.path.getsize(tmp)
    except (OSError, RuntimeError) as exc:   # h5py reports a full disk as RuntimeError
        raise InputError(f"cannot write {path}: {_reason(exc)}; the file is unchanged") from None


def _reason(exc: BaseException) -> str:
    """The operating system's words for a failed write ('No space left on device', ...)."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    match = re.search(r"error message = '([^']+)'", str(exc))
    return match.group(1) if match else str(exc).splitlines()[0]


_MINIMA_SHAPES = {  # dataset -> shape in terms of K (minima), N (bubbles)
    "index": ("K",), "positions": ("K", "N", 2), "species": ("K", "N"), "energy": ("K",),
    "energy_per_bubble": ("K",), "n_contacts": ("K",), "contacts": ("K", "N", "N"), "class": ("K",),
    "certificate": ("K",), "hessian_eigenvalues": ("K", "2N"), "gradient_max": ("K",), "ambiguous": ("K",),
    "parents": ("K",), "found_by": ("K",), "variant": ("K",),
}


def _load_minima(where: str, group, n: int, n_s: int) -> dict:
    """The arrays of one set of minima, each dataset read once, checked against the schema:
    every dataset present with its shape; species codes 0/1 matching the composition; finite
    positions and energies.  InputError names the first problem."""
    if not isinstance(group, h5py.Group):
        raise InputError(f"{where} is not a group")
    d = {}
    for name in _MINIMA_SHAPES:
        try:
            d[name] = _read_array(group, name)
        except KeyError:
            raise InputError(f"{where} lacks dataset {name!r}") from None
    K = d["index"].shape[0] if d["index"].ndim == 1 else -1
    sizes = {"K": K, "N": n, "2N": 2 * n}
    for name, shape in _MINIMA_SHAPES.items():
        want = tuple(sizes.get(dim, dim) for dim in shape)
        if d[name].shape != want:
            raise InputError(f"{where}/{name} has shape {d[name].shape}, expected {want}")
    species = d["species"]
    if species.size and (not np.isin(species, (0, 1)).all() or np.any((species == 0).sum(axis=1) != n_s)):
        raise InputError(f"{where}/species holds codes other than the composition's (0 = S, 1 = L)")
    for name in ("positions", "energy", "energy_per_bubble", "hessian_eigenvalues", "gradient_max"):
        values = d[name]
        if not np.issubdtype(values.dtype, np.floating) or not np.all(np.isfinite(values)):
            raise InputError(f"{where}/{name} must hold finite floating-point numbers")
    for name in ("index", "variant", "n_contacts"):
        if not np.issubdtype(d[name].dtype, np.integer) or np.any(d[name] < 0):
            raise InputError(f"{where}/{name} must hold non-negative integers")
    classes = {_text(c) for c in d["class"]}
    if not classes <= _CLASSES:
        raise InputError(f"{where}/class holds {sorted(classes - _CLASSES)[0]!r}; known classes: "
                         f"{', '.join(sorted(_CLASSES))}")
    return d


_CLASSES = {ISOSTATIC, HYPERSTATIC, HYPOSTATIC}


def _load_composition(path: str, level_name: str, name: str, group) -> tuple[int, int, dict, dict]:
    """(n_S, n_L, minima arrays, variant arrays) of one composition group, checked."""
    where = f"{path}:/{level_name}/{name}"
    n_s, n_l = parse_composition(name)
    if level_name != f"N{n_s + n_l}":
        raise InputError(f"{where}: composition {name} filed under {level_name}")
    minima = _load_minima(where, group, n_s + n_l, n_s)
    if "variants" not in group:
        raise InputError(f"{where} lacks the group 'variants'")
    variants = _load_minima(where + "/variants", group["variants"], n_s + n_l, n_s)
    K = len(minima["index"])
    if not np.array_equal(minima["index"], np.arange(1, K + 1)):
        raise InputError(f"{where}/index must number the clusters 1..{K} in order")
    if len(set(minima["certificate"].tolist())) != K:
        raise InputError(f"{where}/certificate names one cluster twice")
    pairs = set(zip(variants["index"].tolist(), variants["variant"].tolist()))
    if len(pairs) != len(variants["index"]) or any(not 1 <= i <= K or v < 1 for i, v in pairs):
        raise InputError(f"{where}/variants: each (index, variant) must be unique, with index in 1..{K} "
                         f"and variant >= 1")
    return n_s, n_l, minima, variants


@contextlib.contextmanager
def _named_errors(path: str):
    """Every failure of reading `path` as one InputError that starts with the path."""
    try:
        yield
    except InputError as exc:
        if str(exc).startswith(path):
            raise
        raise InputError(f"{path}: {exc}") from None
    except (OSError, KeyError, ValueError, TypeError, AttributeError, IndexError) as exc:
        raise InputError(f"{path} is not a readable catalogue ({type(exc).__name__}: {exc})") from None


def _read_entry(path: str, level_name: str, name: str, g) -> CompositionEntry:
    """One composition group as a CompositionEntry, checked (InputError naming file and group)."""
    with _named_errors(path):
        n_s, n_l, minima, variants = _load_composition(path, level_name, name, g)
        attrs = {k: v for k, v in g.attrs.items()}      # one read of the attributes
        stats = {k: int(attrs[f"stats_{k}"]) for k in STAT_KEYS if f"stats_{k}" in attrs}
        entry = CompositionEntry(n_s, n_l, _read_minima(minima), _read_minima(variants), stats)
        entry.completeness = {k[len("complete_"):]: _plain(v) for k, v in attrs.items()
                              if k.startswith("complete_") and k != "complete_history"}
        if "complete_history" in attrs:
            entry.completeness_history = json.loads(_text(attrs["complete_history"]))
        if "graph_certificate" in attrs:
            entry.graph_certificate = json.loads(_text(attrs["graph_certificate"]))
        if "transition_states" in g:
            try:
                entry.transition_states, entry.connect = _read_transition_states(g["transition_states"], entry)
            except InputError as exc:
                if str(exc).startswith(path):
                    raise
                raise InputError(f"{path}:/{level_name}/{name}/transition_states{exc}") from None
        for sname, sg in g.get("samples", {}).items():
            try:
                entry.samples[sname] = _read_sample(sname, sg, len(entry.clusters))
            except InputError as exc:
                if str(exc).startswith(path):
                    raise
                raise InputError(f"{path}:/{level_name}/{name}/{exc}") from None
        return entry


class LazyEntries(collections.abc.MutableMapping):
    """The compositions of a catalogue file, (n_s, n_l) -> CompositionEntry, each read and
    checked the first time it is used (the file stays open, read-only, until every one is: a file
    renamed over it meanwhile does not change what this one reads).  Records which were loaded,
    added or removed, so that write_catalog rewrites only those.  A copy or a pickle is a plain
    dict of every composition."""

    def __init__(self, path: str, f: h5py.File, groups: dict, growth: float | None):
        self.path, self._file = path, f
        self._groups = groups                  # key -> (level name, composition name) in the file
        self._order = dict.fromkeys(groups)    # every key now, in the file's order, then added ones
        self._loaded: dict = {}
        self._growth = growth                  # size / size when last written whole (None: unknown)
        st = os.fstat(f.id.get_vfd_handle())
        self._source = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)
        if not groups:
            self.close()

    def __getitem__(self, key):
        if key in self._loaded:
            return self._loaded[key]
        if key not in self._order:
            raise KeyError(key)
        level_name, name = self._groups[key]
        self._loaded[key] = _read_entry(self.path, level_name, name, self._file[level_name][name])
        if len(self._loaded) == len(self._order):
            self.close()
        return self._loaded[key]

    def __setitem__(self, key, entry) -> None:
        self._order[key] = None
        self._loaded[key] = entry

    def __delitem__(self, key) -> None:
        del self._order[key]
        self._loaded.pop(key, None)

    def __contains__(self, key) -> bool:
        return key in self._order

    def __iter__(self):
        return iter(list(self._order))

    def __len__(self) -> int:
        return len(self._order)

    def __reduce__(self):
        return dict, (list(self.items()),)

    def load_all(self) -> None:
        for key in self._order:
            self[key]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def loaded(self) -> list[CompositionEntry]:
        """The compositions that were read, set or added: the ones a write must store again."""
        return [self._loaded[key] for key in self._order if key in self._loaded]

    def stale_groups(self) -> list[tuple[int, int]]:
        """The file's composition groups a write replaces or removes."""
        return [key for key in self._groups if key in self._loaded or key not in self._order]

    def copy_is_safe(self, path: str) -> bool:
        """Whether a write to `path` may start from a byte copy of the file: it is the file these
        entries were read from, unchanged, of the current format, and not grown by more than
        _MAX_GROWTH since it was last written whole."""
        try:
            st = os.stat(os.path.realpath(path))
        except OSError:
            return False
        return ((st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) == self._source
                and self._growth is not None and self._growth <= 1 + _MAX_GROWTH)


def read_catalog(path: str, lazy: bool = False) -> Catalog:
    """Read a catalogue, checking it against its schema; InputError (one line naming the first
    problem) if the file is missing, not a catalogue, of a newer format, damaged or malformed.
    lazy: each composition is read and checked when first used (LazyEntries), so that a command
    that uses one composition of a large file reads that one; the problems of a composition
    surface when it is used."""
    if os.path.isdir(path):
        raise InputError(f"{path} is a directory, not a catalogue file")
    if not os.path.isfile(path):
        shipped = ", ".join(shipped_catalogs())
        raise InputError(f"no such catalogue file: {path}" + (f" (shipped catalogues: {shipped})" if shipped else ""))
    f = None
    try:
        with _named_errors(path):
            f = h5py.File(path, "r")
            a = f.attrs
            if _text(a.get("format", "")) != FORMAT:
                raise InputError(f"{path} is an HDF5 file but not a bubble-cluster catalogue")
            version = int(a.get("format_version", 0))
            if not 1 <= version <= FORMAT_VERSION:
                raise InputError(f"{path} has catalogue format version {version}; this package reads "
                                 f"1..{FORMAT_VERSION} (upgrade the package)")
            cutoff = float(a["cutoff"])
            potential = Potential(float(a["potential_m"]), float(a["potential_n"]), _text(a["mixing"]),
                                  float(a["ratio"]), math.inf if math.isinf(cutoff) else cutoff)
            settings = GrowthSettings.from_dict({k[len("growth_"):]: _plain(v) for k, v in a.items()
                                                 if k.startswith("growth_")})
            meta = {"created": _text(a["created"]), "package_version": _text(a["package_version"]),
                    "format_version": version, "checksums": version >= 3,
                    "provenance": json.loads(_text(a["provenance"])) if "provenance" in a else []}
            groups = {}
            for level_name, level in f.items():
                if not isinstance(level, h5py.Group) or not level_name.startswith("N"):
                    raise InputError(f"{path}:/{level_name} is not a size group (N2, N3, ...)")
                for name in level:
                    try:
                        groups[parse_composition(name)] = (level_name, name)
                    except InputError as exc:
                        raise InputError(f"{path}:/{level_name}/{name}: {exc}") from None
            growth = (os.fstat(f.id.get_vfd_handle()).st_size / max(int(a["compacted_size"]), 1)
                      if "compacted_size" in a and version == FORMAT_VERSION else None)
            entries = LazyEntries(path, f, groups, growth)
            catalog = Catalog(potential, settings, entries=entries, meta=meta)
            f = None                # the entries own it now
            if not lazy:
                entries.load_all()
            return catalog
    finally:
        if f is not None:
            f.close()


def _plain(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        return v.tolist()      # a stored curve (complete_saturation_*)
    return v


def default_path(potential: Potential, folder: str | None = None) -> str:
    """Where a build of `potential` goes by default: catalogs/NAME.h5 where the current folder
    has a catalogs/ folder (a checkout), else NAME.h5 in the current folder."""
    if folder is None:
        folder = "catalogs" if os.path.isdir("catalogs") else ""
    return os.path.join(folder, potential.name() + ".h5")


def shipped_catalogs() -> dict[str, str]:
    """The catalogues that come with the package, name (lj12-6_jkr) -> file.  An install keeps
    them in landscape/shipped/; a checkout (or an editable install) in catalogs/ beside landscape/."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))     # landscape/
    for folder in (os.path.join(here, "shipped"), os.path.join(os.path.dirname(here), "catalogs")):
        if os.path.isdir(folder):
            found = {f[:-3]: os.path.join(folder, f) for f in sorted(os.listdir(folder)) if f.endswith(".h5")}
            if found:
                return found
    return {}


def resolve_catalog(path: str, write: bool = False) -> str:
    """A catalogue argument as a file: an existing file as given; else, for reading, the shipped
    catalogue of that name (`lj12-6_jkr` or `lj12-6_jkr.h5`), so that the shipped ones work from
    any folder.  A writer is never pointed into the installed package: it is told to copy."""
    if os.path.exists(path) or os.path.dirname(path):
        return path
    name = path[:-3] if path.endswith(".h5") else path
    shipped = shipped_catalogs()
    if name not in shipped:
        return path            # read_catalog names the missing file and the shipped ones
    if write:
        raise InputError(f"{path} is not a file here; {name} is a shipped catalogue and stays as shipped: "
                         f"copy it first (cp {shipped[name]} .)")
    return shipped[name]


__all__ = ["read_catalog", "write_catalog", "default_path", "composition_name", "resolve_catalog",
           "shipped_catalogs"]
