"""From a configuration to a catalogued cluster: minimise, test, label, and look up.

`relax` is the one path from a starting configuration to an MS Cluster (used by
growth, basin hopping and every sampling protocol).  `Classifier` looks a
minimum up in one composition of a catalogue through its MinimaIndex (the
same-minimum rule growth uses), minimising and testing with the settings the
catalogue was grown with.
"""
from __future__ import annotations

import dataclasses
import uuid
from dataclasses import dataclass

import numpy as np

from landscape.identity import known_minima
from landscape.optimisation.batch_minimize import quench_batch
from landscape.model.records import Cluster, CompositionEntry
from landscape.identity.contacts import contact_matrix, is_connected
from landscape.identity.labels import canonical_form, certificate
from landscape.identity.minima_index import MinimaIndex, same_minimum
from landscape.optimisation.minimize import minimize_stepwise
from landscape.potentials.pair import Potential
from landscape.settings import GrowthSettings, MinimiserSettings
from landscape.optimisation.stability import STABLE, assess

# outcome kinds of Classifier.classify
KNOWN, NEW, FRAGMENTED, UNSTABLE = "known", "new", "fragmented", "unstable"


def cluster_from_minimum(x: np.ndarray, u: float, gmax: float, species: np.ndarray, report) -> Cluster:
    """Canonical Cluster of an MS minimum x, shape (2N,), with its StabilityReport."""
    N = species.shape[0]
    label, order, canonical = canonical_form(x.reshape(N, 2), species, report.adjacency)
    return Cluster(canonical, species[order].copy(), float(u), label, report.adjacency[np.ix_(order, order)],
                   report.n_contacts, report.contact_class, report.eigenvalues, float(gmax), report.ambiguous)


def relax(x0: np.ndarray, species: np.ndarray, potential: Potential, settings: MinimiserSettings):
    """Minimise x0, shape (2N,), and judge it.  Returns (verdict, Cluster or None)."""
    x, u, gmax, _, _ = minimize_stepwise(x0, species, *potential.tables(), settings.gradient_tol, settings.max_iterations,
                                settings.max_step, settings.newton_from)
    return judge(x, u, gmax, species, potential, settings)


def judge(x: np.ndarray, u: float, gmax: float, species: np.ndarray, potential: Potential,
          settings: MinimiserSettings):
    """(verdict, Cluster or None) of a minimised configuration x, shape (2N,)."""
    report = assess(x, species, potential, gmax, settings)
    if report.verdict != STABLE:
        return report.verdict, None
    return STABLE, cluster_from_minimum(x, u, gmax, species, report)


class Relaxer:
    """relax for many starts of one species vector, judging each distinct minimum once.

    A minimum with the graph key (landscape.identity.graph_keys), energy (within energy_tol) and
    fingerprint (within geometry_tol) of one already judged is the same minimum by the rule of
    landscape.identity.minima_index, so it gets the verdict and the Cluster of the first; the MS test
    and the canonical labelling, most of a growth step's cost, run once per distinct minimum."""

    def __init__(self, species: np.ndarray, potential: Potential, settings: GrowthSettings):
        self.species = np.asarray(species, dtype=np.int64)
        self.potential, self.settings = potential, settings
        self._judged: dict[bytes, list] = {}

    def __call__(self, x0: np.ndarray):
        from landscape.identity.graph_keys import block_keys
        m = self.settings.minimiser
        x, u, gmax, _, _ = minimize_stepwise(x0, self.species, *self.potential.tables(), m.gradient_tol, m.max_iterations,
                                    m.max_step, m.newton_from)
        if not gmax < m.gradient_tol:
            return judge(x, u, gmax, self.species, self.potential, m)
        _, keys, _, fps, _ = block_keys(x[None, :], self.species, self.potential.r_inflection)
        known = self._judged.setdefault(keys[0].tobytes(), [])
        for energy, fp, result in known:
            if same_minimum(energy, fp, u, fps[0], self.settings.energy_tol, self.settings.geometry_tol):
                return result
        result = judge(x, u, gmax, self.species, self.potential, m)
        known.append((u, fps[0], result))
        return result


@dataclass
class Outcome:
    kind: str                     # known / new / fragmented / unstable
    index: int = 0                # catalogue index when known
    variant: int = 0
    energy: float = np.nan
    verdict: str = ""             # the stability verdict when not MS
    cluster: Cluster | None = None  # the canonical cluster when new
    certificate: str = ""         # the catalogued minimum's certificate when known


def minimum_key(outcome: Outcome, found: MinimaIndex) -> tuple[tuple | None, bool]:
    """The key a search's saturation curve counts an outcome under: (index, variant) for a
    catalogued minimum, ("new", k) for the k-th minimum of `found` (added to it when not there
    yet), None for a run that ended fragmented or unstable; and whether it was new to `found`."""
    if outcome.kind == KNOWN:
        return (outcome.index, outcome.variant), False
    if outcome.kind == NEW:
        k, fresh = found.add(outcome.cluster)
        return ("new", k), fresh
    return None, False


# The certificate of every graph key met in this process.  A sample meets the same few hundred
# labelled graphs over and over, and pynauty is the costliest step of a classification.  The
# certificate is a function of the coloured graph alone (the key and the species counts), so one
# table serves every classifier, catalogue and task a process (a worker) runs: exact.
LABELS: dict[bytes, str] = {}
LABELS_MAX = 500_000


def label_of_key(key: np.ndarray, ordered_species: np.ndarray) -> str:
    """The certificate of a graph key (N*N,) uint8 whose bubbles have species ordered_species
    (the species in the key's order), memoised in LABELS."""
    N = ordered_species.shape[0]
    memo = key.tobytes() + bytes([N, int(np.count_nonzero(ordered_species == 0))])
    label = LABELS.get(memo)
    if label is None:
        label = certificate(key.reshape(N, N).astype(bool), ordered_species)
        if len(LABELS) < LABELS_MAX:
            LABELS[memo] = label
    return label


# renumberings of one catalogued minimum entered into its look-up at most (graph_keys.relabelled_keys)
RELABELLINGS_MAX = 720

# the look-ups of the classifiers this process has received, by token (oldest dropped first)
KNOWN_IN_PROCESS: dict = {}
KNOWN_IN_PROCESS_MAX = 256


class Classifier:
    """Looks minima up in one composition of a catalogue.

    index: the composition's minima (representatives and variants); n_clusters: how many
    clusters (representatives) it has; settings: the catalogue's GrowthSettings
    (minimiser, MS test and same-minimum tolerances); newton_from: where this classifier's
    quenches hand over from L-BFGS to Newton (default: the catalogue minimiser's, 1e-6; the
    completeness check's trials use SurveySettings.newton_from)."""

    def __init__(self, index: MinimaIndex, n_clusters: int, potential: Potential, settings: GrowthSettings,
                 newton_from: float | None = None):
        self.index = index
        self.n_clusters = n_clusters
        self.potential = potential
        self.settings = settings
        self.minimiser = settings.minimiser
        if newton_from is not None:
            self.minimiser = dataclasses.replace(self.minimiser, newton_from=newton_from)
        self.gradient_tol = settings.gradient_tol
        self.token = uuid.uuid4().hex   # names this classifier's copies in worker processes

    def __getstate__(self) -> dict:
        # a task sent to a worker carries its classifier: pickle the look-ups, not the clusters
        # (made once per classifier: each of a composition's tasks carries the same ones)
        lean = self.__dict__.get("_lean")
        if lean is None:
            lean = self.__dict__["_lean"] = self.index.lean()
        self.known()
        return {**{k: v for k, v in self.__dict__.items() if k != "_lean"}, "index": lean}

    def __setstate__(self, state: dict) -> None:
        # In a worker, every task of a composition arrives with its own copy of the classifier;
        # the copies share one look-up per process, so that the graph keys one task learned
        # (KnownMinima.learn) answer in the kernel for the composition's next tasks there, as
        # they do for all tasks when one process runs them all.  A look-up only answers what the
        # full path would: this changes the speed, never a result.
        self.__dict__.update(state)
        token = state.get("token")
        shared = KNOWN_IN_PROCESS.get(token)
        if shared is not None:
            self.__dict__["_known"] = shared
        elif token is not None and "_known" in state:
            if len(KNOWN_IN_PROCESS) >= KNOWN_IN_PROCESS_MAX:
                KNOWN_IN_PROCESS.pop(next(iter(KNOWN_IN_PROCESS)))
            KNOWN_IN_PROCESS[token] = state["_known"]

    def known(self) -> known_minima.KnownMinima:
        """The index as arrays for the kernels (landscape.identity.known_minima), made on first use from the
        catalogued minima's positions (so in the process that holds them).  Each minimum enters
        with the keys of all its renumberings (graph_keys.relabelled_keys), so a quench that
        reaches it with its bubbles numbered otherwise is answered in the kernel too, in every
        worker, instead of once per worker through pynauty."""
        known = self.__dict__.get("_known")
        if known is None:
            from landscape.identity.graph_keys import relabelled_keys
            keys, labels = [], []
            for m in self.index.items:
                species = np.asarray(m.species, dtype=np.int64)
                x = np.ascontiguousarray(m.positions, dtype=np.float64).ravel()
                renumbered = relabelled_keys(x, species, self.potential.r_inflection, RELABELLINGS_MAX)
                # the key order puts the species first: S bubbles, then L
                label = label_of_key(renumbered[0], np.sort(species))
                keys.extend(renumbered)
                labels.extend([label] * renumbered.shape[0])
            known = known_minima.KnownMinima(self.index, np.array(keys, dtype=np.uint8), labels)
            self.__dict__["_known"] = known
        return known

    @classmethod
    def for_entry(cls, entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
                  newton_from: float | None = None) -> "Classifier":
        return cls(MinimaIndex.of(entry.all_minima(), settings), len(entry.clusters), potential, settings, newton_from)

    def quench(self, starts: np.ndarray, species: np.ndarray, pull: float = 0.0):
        """Minimise starts, shape (M, 2N), with the catalogue's minimiser (first descent with the
        centroid pull when pull > 0; L-BFGS hands over to Newton at this classifier's newton_from).
        Returns (x (M, 2N), U (M,), max|grad| (M,))."""
        m = self.minimiser
        xs, us, gs, _ = quench_batch(starts, species, *self.potential.tables(), m.gradient_tol, m.max_iterations,
                                     m.max_step, pull, m.newton_from)
        return xs, us, gs

    def classify(self, x: np.ndarray, u: float, gmax: float, species: np.ndarray) -> Outcome:
        """Outcome of a minimised configuration x, shape (2N,), with energy u and max|grad| gmax."""
        return self.classify_block(x[None, :], np.array([u]), np.array([gmax]), species)[0]

    def classify_block(self, xs: np.ndarray, us: np.ndarray, gs: np.ndarray, species: np.ndarray,
                       seen: MinimaIndex | None = None) -> list:
        """Outcomes of minimised configurations xs (M, 2N), energies us (M,), max|grad| gs (M,).

        Contacts, connectivity, fingerprints and graph keys come from one numba call for the
        block (landscape.identity.graph_keys), and the catalogued minima are looked up in another
        (landscape.identity.known_minima); pynauty runs only for a graph key not met before, and the
        MS test only for a minimum that is not catalogued.  Gives the outcome of classify_full.

        seen: MS minima outside the catalogue that the caller has met already (its own index of
        new ones).  A configuration that is one of them by the same-minimum rule is NEW with
        that cluster, without the MS test and canonical labelling again: the survey's copies of
        a new minimum fall back into it most of the time, and each full look-up costs ten
        quenches.  (Only the unstable count can differ from classify_full: a borderline minimum
        judged MS once is not judged again.)"""
        from landscape.identity.graph_keys import block_keys
        species = np.asarray(species, dtype=np.int64)
        connected, keys, orders, fps, _ = block_keys(np.ascontiguousarray(xs, dtype=np.float64), species,
                                                  self.potential.r_inflection)
        known = self.known()
        found = known.look_up_block(connected, np.asarray(gs, dtype=np.float64), self.gradient_tol, keys, fps,
                                    np.asarray(us, dtype=np.float64))
        out = []
        for k in range(xs.shape[0]):
            code, u = found[k], float(us[k])
            if code >= 0:
                c = self.index.items[code]
                out.append(Outcome(KNOWN, c.index, c.variant, u, certificate=c.certificate))
            elif code == known_minima.FRAGMENTED:
                out.append(Outcome(FRAGMENTED, energy=u, verdict="disconnected"))
            elif code == known_minima.NOT_CONVERGED:
                out.append(Outcome(UNSTABLE, energy=u, verdict="not_converged"))
            else:
                label = label_of_key(keys[k], species[orders[k]])
                position = self.index.find_fingerprint(label, u, fps[k]) if self.index.has_label(label) else -1
                if position >= 0:
                    known.learn(keys[k], position)
                elif seen is not None and seen.has_label(label):
                    met = seen.find_fingerprint(label, u, fps[k])
                    if met >= 0:
                        out.append(Outcome(NEW, energy=u, cluster=seen.items[met]))
                        continue
                out.append(self._look_up(xs[k], u, float(gs[k]), species, position))
        return out

    def classify_full(self, x: np.ndarray, u: float, gmax: float, species: np.ndarray) -> Outcome:
        """The reference path, step by step in numpy with a pynauty call every time: what
        classify_block must reproduce (tests and benchmarks/classify.py hold them together)."""
        N = species.shape[0]
        adjacency = contact_matrix(x.reshape(N, 2), species, self.potential)
        if not is_connected(adjacency):
            return Outcome(FRAGMENTED, energy=u, verdict="disconnected")
        if not gmax < self.gradient_tol:
            return Outcome(UNSTABLE, energy=u, verdict="not_converged")
        label = certificate(adjacency, species)
        fp = fingerprint_numpy(x.reshape(N, 2), species)
        k = self.index.find_fingerprint(label, u, fp) if self.index.has_label(label) else -1
        return self._look_up(x, u, gmax, species, k)

    def _look_up(self, x, u, gmax, species, k: int) -> Outcome:
        """The outcome of a minimum that is items[k] of the index, or (k = -1) none of them."""
        if k >= 0:
            # the same minimum as a catalogued MS one (the same rule as growth's)
            c = self.index.items[k]
            return Outcome(KNOWN, c.index, c.variant, u, certificate=c.certificate)
        report = assess(x, species, self.potential, gmax, self.minimiser)
        if report.verdict == "disconnected":
            return Outcome(FRAGMENTED, energy=u, verdict=report.verdict)
        if report.verdict != STABLE:
            return Outcome(UNSTABLE, energy=u, verdict=report.verdict)
        return Outcome(NEW, energy=u, cluster=cluster_from_minimum(x, u, gmax, species, report))


def fingerprint_numpy(positions: np.ndarray, species: np.ndarray) -> np.ndarray:
    """minima_index.fingerprint in numpy, for the reference path (the same numbers, computed
    independently of the kernel)."""
    diff = positions[:, None, :] - positions[None, :, :]
    r = np.sqrt((diff**2).sum(-1))
    i, j = np.triu_indices(len(species), 1)
    kind = species[i] + species[j]
    return np.concatenate([np.sort(r[i, j][kind == k]) for k in range(3)])
