"""In-memory catalogue model: one MS cluster, one composition's clusters, one catalogue."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landscape.errors import InputError
from landscape.model.composition import composition_name
from landscape.potentials.pair import Potential
from landscape.settings import BASIN_SAMPLE, GrowthSettings

STAT_KEYS = ("candidates", "overlap", "minimisations", "not_converged", "not_converged_soft", "saddle", "marginal",
             "disconnected", "duplicate", "new", "variant", "ambiguous")


def empty_stats() -> dict:
    """Per-composition growth statistics, every key of STAT_KEYS at zero."""
    return {k: 0 for k in STAT_KEYS}


@dataclass
class Cluster:
    """One MS minimum in canonical geometry.

    positions shape (N, 2), species shape (N,) (0 = S, 1 = L), adjacency shape (N, N),
    eigenvalues shape (2N,) ascending.  index is the 1-based position in the
    composition (ascending U/N, ties by certificate); variant 0 is the cluster's
    representative, 1, 2, ... are higher-energy minima with the same certificate.
    """

    positions: np.ndarray
    species: np.ndarray
    energy: float
    certificate: str
    adjacency: np.ndarray
    n_contacts: int
    contact_class: str
    eigenvalues: np.ndarray
    gradient_max: float
    ambiguous: bool
    parents: list[str] = field(default_factory=list)
    found_by: str = "growth"
    index: int = 0
    variant: int = 0

    @property
    def n(self) -> int:
        return int(self.species.shape[0])

    @property
    def energy_per_bubble(self) -> float:
        return self.energy / self.n

    @property
    def ref(self) -> str:
        """How children name this cluster as a parent: '3S2L:4' or '3S2L:4v1'."""
        n_s = int(np.count_nonzero(self.species == 0))
        base = f"{composition_name(n_s, self.n - n_s)}:{self.index}"
        return base if self.variant == 0 else f"{base}v{self.variant}"


TEXT_FIELDS = ("class", "certificate", "parents", "found_by")


def minima_arrays(minima: list[Cluster], n: int) -> dict:
    """The fields of K minima of n bubbles, stacked: the catalogue file's datasets (landscape.storage.hdf5)
    and what a growth worker sends its parent (a dozen objects in all instead of some fifteen
    per minimum).  positions (K, n, 2), species (K, n) int8, contacts (K, n, n) uint8 (the
    adjacency), hessian_eigenvalues (K, 2n); index, variant, n_contacts (K,) int64; energy,
    gradient_max (K,) float; ambiguous (K,) bool; TEXT_FIELDS: K strings each (parents
    space-separated).  minima_from_arrays gives the minima back."""
    K = len(minima)
    return {
        "index": np.array([c.index for c in minima], dtype=np.int64),
        "positions": np.array([c.positions for c in minima], dtype=float).reshape(K, n, 2),
        "species": np.array([c.species for c in minima], dtype=np.int8).reshape(K, n),
        "energy": np.array([c.energy for c in minima], dtype=float),
        "n_contacts": np.array([c.n_contacts for c in minima], dtype=np.int64),
        "contacts": np.array([c.adjacency for c in minima], dtype=np.uint8).reshape(K, n, n),
        "class": [c.contact_class for c in minima],
        "certificate": [c.certificate for c in minima],
        "hessian_eigenvalues": np.array([c.eigenvalues for c in minima], dtype=float).reshape(K, 2 * n),
        "gradient_max": np.array([c.gradient_max for c in minima], dtype=float),
        "ambiguous": np.array([c.ambiguous for c in minima], dtype=bool),
        "parents": [" ".join(c.parents) for c in minima],
        "found_by": [c.found_by for c in minima],
        "variant": np.array([c.variant for c in minima], dtype=np.int64),
    }


def minima_from_arrays(d: dict) -> list[Cluster]:
    """The minima of minima_arrays' dict d (text fields as str); their arrays are views of d's."""
    positions = d["positions"].astype(float)
    species = d["species"].astype(np.int64)
    adjacency = d["contacts"].astype(bool)
    eigenvalues = d["hessian_eigenvalues"].astype(float)
    energy, gradient_max = d["energy"].tolist(), d["gradient_max"].tolist()
    index, variant, n_contacts = d["index"].tolist(), d["variant"].tolist(), d["n_contacts"].tolist()
    ambiguous = d["ambiguous"].tolist()
    out = []
    for k in range(len(index)):
        parents = d["parents"][k]
        out.append(Cluster(
            positions=positions[k], species=species[k], energy=energy[k], certificate=d["certificate"][k],
            adjacency=adjacency[k], n_contacts=n_contacts[k], contact_class=d["class"][k],
            eigenvalues=eigenvalues[k], gradient_max=gradient_max[k], ambiguous=bool(ambiguous[k]),
            parents=parents.split() if parents else [], found_by=d["found_by"][k],
            index=index[k], variant=variant[k]))
    return out


def _mean_error(counts: np.ndarray) -> np.ndarray:
    """Standard error of the mean of the probabilities of each row of counts (rows, K); 0 with one row."""
    counts = counts[counts.sum(axis=1) > 0]
    if len(counts) < 2:
        return np.zeros(counts.shape[1])
    p = counts / counts.sum(axis=1, keepdims=True)
    return p.std(axis=0, ddof=1) / np.sqrt(len(p))


@dataclass
class Sample:
    """Cluster probabilities from one sampling run of one composition.

    counts shape (K,): how many runs ended in catalogue cluster index k+1
    (variants count towards their cluster).  Runs that ended in no MS cluster
    (unstable), in several pieces (fragmented), in an MS cluster missing from
    the catalogue (unknown; geometries kept in unknown_positions, shape (U, N, 2)),
    or that never started because the bubbles could not be placed in the cell
    (not_placed) are counted apart: runs = classified + n_unstable + n_fragmented
    + n_unknown + n_not_placed.  probability = counts / classified, with binomial
    standard error sqrt(p (1 - p) / classified) for independent runs.  For correlated runs
    (the quenches along equilibrium chains) parameters["batch_counts"][c][b] (K,) holds the
    counts of consecutive batch b of chain c, and the error is the larger of the batch means'
    std_b(p_b) / sqrt(B) and the chains' std_c(p_c) / sqrt(C): batches shorter than the
    correlation time understate it, a few chains give a noisy but unbiased estimate.
    """

    name: str
    protocol: str
    parameters: dict
    seed: int
    runs: int
    counts: np.ndarray
    n_unstable: int = 0
    n_fragmented: int = 0
    n_unknown: int = 0
    unknown_positions: np.ndarray | None = None
    unknown_certificates: list = field(default_factory=list)
    created: str = ""
    n_not_placed: int = 0

    @property
    def classified(self) -> int:
        return int(self.counts.sum())

    @property
    def probability(self) -> np.ndarray:
        return self.counts / max(self.classified, 1)

    @property
    def stderr(self) -> np.ndarray:
        chains = [np.array(c, dtype=float).reshape(-1, len(self.counts))
                  for c in self.parameters.get("batch_counts", [])]
        if chains and sum(len(c) for c in chains) > 1:
            return np.max([_mean_error(np.concatenate(chains)),
                           _mean_error(np.array([c.sum(axis=0) for c in chains]))], axis=0)
        p = self.probability
        return np.sqrt(p * (1 - p) / max(self.classified, 1))


# kinds of the end of a descent from a transition state
MINIMUM, MISSING, FRAGMENTED, UNSTABLE = "minimum", "missing", "fragmented", "not_ms"


@dataclass
class End:
    """Where a descent from a TS ends: kind, and for a minimum its index and variant."""

    kind: str
    index: int = 0
    variant: int = 0
    energy: float = np.nan
    certificate: str = ""
    cluster: object = None          # the Cluster, for an MS minimum missing from the catalogue


@dataclass
class TransitionState:
    positions: np.ndarray           # (N, 2) canonical geometry
    species: np.ndarray             # (N,)
    energy: float
    certificate: str                # label of the TS's contact graph
    eigenvalues: np.ndarray         # (2N,) ascending, the first one negative
    gradient_max: float
    ends: tuple                     # (End, End): the - and + descents
    broken: list                    # contacts of end 0 absent at end 1, (i, j) in stored order
    made: list                      # contacts of end 1 absent at end 0
    found_by: str                   # mode / perturbation / double-ended
    step_agrees: bool               # the check_step descents end in the same minima
    first_start: int = 0            # the ordinal of the start that first reached it

    @property
    def degenerate(self) -> bool:
        a, b = self.ends
        return a.kind == b.kind == MINIMUM and (a.index, a.variant) == (b.index, b.variant)

    @property
    def negative_eigenvalue(self) -> float:
        return float(self.eigenvalues[0])

    def barrier_from(self, side: int) -> float:
        return self.energy - self.ends[side].energy


@dataclass
class CompositionEntry:
    n_s: int
    n_l: int
    clusters: list[Cluster] = field(default_factory=list)
    variants: list[Cluster] = field(default_factory=list)
    stats: dict = field(default_factory=empty_stats)
    completeness: dict = field(default_factory=dict)   # the strongest completeness check so far
    completeness_history: list = field(default_factory=list)   # every check, oldest first
    graph_certificate: dict = field(default_factory=dict)   # the latest `clusters certify` record
    samples: dict = field(default_factory=dict)        # name -> Sample
    transition_states: list = field(default_factory=list)   # landscape.transitions.search.TransitionState
    connect: dict = field(default_factory=dict)        # settings and statistics of the TS search

    @property
    def name(self) -> str:
        return composition_name(self.n_s, self.n_l)

    def __repr__(self) -> str:
        return (f"CompositionEntry({self.name}: {len(self.clusters)} clusters, {len(self.variants)} variants, "
                f"{len(self.samples)} samples, {len(self.transition_states)} transition states)")

    @property
    def n(self) -> int:
        return self.n_s + self.n_l

    def class_counts(self) -> dict:
        counts = {"isostatic": 0, "hyperstatic": 0, "hypostatic": 0}
        for c in self.clusters:
            counts[c.contact_class] += 1
        return counts

    def sample_named(self, name: str) -> "Sample":
        """The stored sample `name`; InputError naming those there are (or saying there are none)."""
        if not self.samples:
            raise InputError(f"{self.name} has no sample yet; run 'clusters sample' first")
        if name not in self.samples:
            raise InputError(f"no sample {name!r} in {self.name} (have: {', '.join(sorted(self.samples))})")
        return self.samples[name]

    def basin_sample(self, name: str = BASIN_SAMPLE) -> "Sample | None":
        """The random-quench sample whose probabilities stand for the basin volumes: the sample
        `name`.  Under the default name, where no sample is called that, the quench-protocol
        sample with the most classified runs (None where there is none); a name given that is
        not there is an InputError (sample_named's)."""
        if name in self.samples or name != BASIN_SAMPLE:
            return self.sample_named(name)
        quench = [s for s in self.samples.values() if s.protocol == "quench"]
        return max(quench, key=lambda s: (s.classified, s.name)) if quench else None

    def require_transition_states(self) -> None:
        """InputError unless `clusters connect` has stored this composition's network."""
        if not self.connect:
            raise InputError(f"{self.name} has no transition states; run 'clusters connect' first")

    def all_minima(self) -> list[Cluster]:
        return self.clusters + self.variants

    def record_completeness(self, record: dict) -> None:
        """Append a completeness record to the history; `completeness` shows the strongest
        (most trials of its searches together, check_trials; the latest among equals), never
        replaced by a weaker one."""
        if self.completeness and not self.completeness_history:
            self.completeness_history.append(dict(self.completeness))   # a file from before histories
        self.completeness_history.append(dict(record))
        self.completeness = dict(max(reversed(self.completeness_history), key=check_trials))


def check_trials(record: dict) -> int:
    """The trials of a completeness record's searches together: basin-hopping steps (all
    chains), random quenches and the neighbourhood survey's displacements (0 for a search
    that did not run, or for records from before it existed)."""
    return int(record.get("steps_total", 0)) + int(record.get("quench_runs", 0)) + int(record.get("nbhd_trials", 0))


@dataclass
class Catalog:
    """Every composition of one potential, grown with `settings` (which also fix the
    minimiser and the same-minimum rule of everything done against the catalogue)."""

    potential: Potential
    settings: GrowthSettings
    entries: dict = field(default_factory=dict)   # (n_s, n_l) -> CompositionEntry
    meta: dict = field(default_factory=dict)

    @property
    def nmax(self) -> int:
        return max((n_s + n_l for n_s, n_l in self.entries), default=0)

    def __repr__(self) -> str:
        clusters = sum(len(e.clusters) for e in self.entries.values())
        return (f"Catalog({self.potential.name()}, N = {min(self.levels(), default=0)}..{self.nmax}, "
                f"{len(self.entries)} compositions, {clusters} clusters)")

    def levels(self) -> list[int]:
        return sorted({n_s + n_l for n_s, n_l in self.entries})

    def at(self, n: int) -> list[CompositionEntry]:
        """The compositions of n bubbles, most S first.  Goes by the keys, so that a catalogue
        read lazily (storage.hdf5.read_catalog) loads only these."""
        return [self.entries[key] for key in sorted((k for k in self.entries if sum(k) == n), key=lambda k: -k[0])]


def index_minima(minima: list[Cluster]) -> tuple[list[Cluster], list[Cluster]]:
    """Group minima by certificate and number them: clusters by ascending U/N
    (rounded to 1e-9; ties by certificate), the lowest minimum of each
    certificate its representative (variant 0), the others variants 1, 2, ...
    Sets index and variant in place; returns (representatives, variants)."""
    groups: dict[str, list[Cluster]] = {}
    for c in minima:
        groups.setdefault(c.certificate, []).append(c)
    ordered = [sorted(g, key=lambda c: c.energy) for g in groups.values()]
    ordered.sort(key=lambda g: (round(g[0].energy_per_bubble, 9), g[0].certificate))
    clusters, variants = [], []
    for index, group in enumerate(ordered, start=1):
        for v, c in enumerate(group):
            c.index, c.variant = index, v
            (clusters if v == 0 else variants).append(c)
    return clusters, variants


def add_minima(catalog: Catalog, key: tuple[int, int], new: list[Cluster]) -> dict[str, str]:
    """Add minima to one composition and renumber it; parent references in the
    compositions grown from it and the counts of its samples follow the new
    numbering.  Returns the map old reference -> new reference."""
    entry = catalog.entries[key]
    old = entry.all_minima()
    old_refs = [c.ref for c in old]
    old_index = [c.index for c in old]
    entry.clusters, entry.variants = index_minima(old + list(new))
    mapping = {ref: c.ref for ref, c in zip(old_refs, old)}
    n_s, n_l = key
    for child_key in ((n_s + 1, n_l), (n_s, n_l + 1)):
        child = catalog.entries.get(child_key)
        if child is None:
            continue
        for c in child.all_minima():
            c.parents = [mapping.get(p, p) for p in c.parents]
    moved = {i: c.index for i, c in zip(old_index, old)}
    for sample in entry.samples.values():
        counts = np.zeros(len(entry.clusters), dtype=np.int64)
        for i, n in enumerate(sample.counts, start=1):
            counts[moved[i] - 1] += n
        sample.counts = counts
    return mapping


# count_rows' last six columns: (column, the Cluster.found_by it counts), for what growth did not find
FOUND_BY = (("by_bh", "basin_hopping"), ("by_q", "quench"), ("by_nb", "neighbourhood"),
            ("by_ts", "transition_search"), ("by_graphs", "graphs"), ("identified", "identify"))


def count_rows(catalog: Catalog) -> tuple[list[str], list[list]]:
    """(headers, rows) of the counts table: per composition the clusters by contact class, the
    extra same-label variants, the clusters flagged ambiguous by the MS test, and how many minima (clusters and variants) growth did not find,
    by what found them (FOUND_BY)."""
    rows = []
    for n in catalog.levels():
        for e in catalog.at(n):
            c = e.class_counts()
            found_by = [m.found_by for m in e.all_minima()]
            rows.append([n, e.name, len(e.clusters), c["isostatic"], c["hyperstatic"], c["hypostatic"],
                         len(e.variants), sum(m.ambiguous for m in e.clusters)] + [found_by.count(k) for _, k in FOUND_BY])
    return (["N", "composition", "total", "isostatic", "hyperstatic", "hypostatic", "variants", "ambiguous"]
            + [column for column, _ in FOUND_BY], rows)
