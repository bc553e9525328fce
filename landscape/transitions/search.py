"""Single-ended transition-state searches from one minimum, and where each TS leads.

A *transition state* (TS) is a stationary point with max|grad| < gradient_tol (the minima's
tolerance, 1e-10) whose full 2N x 2N Hessian has exactly one negative eigenvalue (below
-zero_tol x lambda_max), exactly three zero modes (|lambda| <= zero_tol x lambda_max: two
translations and the rotation) and all others positive: the MS test's tolerances.

Searches (ConnectSettings), from every minimum (clusters and variants):
  1. eigenvector following (landscape.transitions.saddle) from the minimum pushed `push` along each of its
     2N - 3 non-trivial Hessian modes, both ways;
  2. `perturbations` starts from a Gaussian displacement of the minimum, following the mode
     nearest a random direction (minimum k draws from settings.child_rng(seed, k));
  3. a floppy walk per contact (landscape.transitions.floppy): the contact taken away, the cluster moved
     along the one floppy mode left until another contact forms, then eigenvector following
     from the highest point of the walk along the walk's direction (`walks`).
Ends: from each TS, a step of `descent_step` along +/- its negative eigenvector, then the
tight minimisation (bubble steps capped at `descent_max_step`) and the catalogue's look-up; the
same with `check_step` must end in the same minima (step_agrees).  An end is a catalogued
minimum (index, variant), an MS minimum missing from the catalogue, fragmented, or not MS.
The connection of a whole composition (deduplication, the double-ended stage, renumbering) is
landscape.transitions.connect.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.identity.contacts import contact_matrix
from landscape.identity.labels import canonical_form
from landscape.model.records import FRAGMENTED, MINIMUM, MISSING, UNSTABLE, End, TransitionState
from landscape.optimisation.classify import KNOWN, NEW, Classifier
from landscape.optimisation.minimize import minimize_stepwise
from landscape.optimisation.warmup import dimer_configuration, group
from landscape.potentials.energy import energy, gradient
from landscape.potentials.hessian import hessian
from landscape.settings import ConnectSettings, MinimiserSettings, child_rng
from landscape.transitions.saddle import CONVERGED, follow_mode, projected_modes



def hessian_index(x: np.ndarray, species: np.ndarray, potential, zero_tol: float):
    """(negative, zero, positive) eigenvalue counts of the full Hessian at x (2N,), judged
    relative to lambda_max, and the eigenvalues (ascending)."""
    w = np.linalg.eigvalsh(hessian(x, species, *potential.tables()))
    scale = max(abs(w[0]), abs(w[-1]))
    zero = np.abs(w) <= zero_tol * scale
    return int(np.count_nonzero((w < 0) & ~zero)), int(np.count_nonzero(zero)), \
        int(np.count_nonzero((w > 0) & ~zero)), w


def _descend(x, direction, step, classifier, species, max_step):
    m = classifier.minimiser
    y, u, gmax, _, _ = minimize_stepwise(x + step * direction, species, *classifier.potential.tables(), m.gradient_tol,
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


def descent_ends(x: np.ndarray, species: np.ndarray, classifier: Classifier, settings: ConnectSettings,
                 step: float) -> list[End]:
    """Where the two descents from the TS at x (2N,) end: a step of `step` along -/+ its
    negative mode, then the tight minimisation and the catalogue's look-up."""
    _, vectors = projected_modes(x, species, *classifier.potential.tables())
    v = vectors[:, 0]
    return [_end(_descend(x, sign * v, step, classifier, species, settings.descent_max_step)[1])
            for sign in (-1.0, 1.0)]


def polish_stationary(x: np.ndarray, species: np.ndarray, potential, gradient_tol: float, zero_tol: float,
                      steps: int = 4):
    """(x, U, max|grad|) after up to `steps` Newton steps on the full Hessian (its zero modes
    left out), stopping below gradient_tol / 10.  A stationary point found in one frame keeps
    max|grad| < gradient_tol only to round-off once rotated and relabelled into the canonical
    frame; this polishes it there, where it is stored.  x: (2N,)."""
    tables = potential.tables()
    x = x.copy()
    for _ in range(steps):
        g = gradient(x, species, *tables)
        if np.abs(g).max() < gradient_tol / 10:
            break
        w, V = np.linalg.eigh(hessian(x, species, *tables))
        keep = np.abs(w) > zero_tol * np.abs(w).max()
        x = x - V[:, keep] @ ((V[:, keep].T @ g) / w[keep])
    return x, float(energy(x, species, *tables)), float(np.abs(gradient(x, species, *tables)).max())


def judge_and_connect(x: np.ndarray, u: float, gmax: float, species: np.ndarray, classifier: Classifier,
                      settings: ConnectSettings, found_by: str, first_start: int) -> TransitionState | None:
    """The TS at x (2N,) with its two descents, or None if x is not a transition state."""
    potential = classifier.potential
    if not gmax < classifier.minimiser.gradient_tol:
        return None
    neg, zero, _, w = hessian_index(x, species, potential, classifier.minimiser.zero_tol)
    if neg != 1 or zero != 3:
        return None
    # stored in the canonical frame, polished there, and descended from exactly what is stored,
    # so that a later check (analysis.verify) reproduces the ends from the file
    N = species.shape[0]
    label, order, canonical = canonical_form(x.reshape(N, 2), species,
                                             contact_matrix(x.reshape(N, 2), species, potential))
    tol = classifier.minimiser
    species = species[order].copy()
    x, u, gmax = polish_stationary(canonical.ravel(), species, potential, tol.gradient_tol, tol.zero_tol)
    if not gmax < tol.gradient_tol:
        return None
    _, vectors = projected_modes(x, species, *potential.tables())
    v = vectors[:, 0]
    ends, checks, configs = [], [], []
    for sign in (-1.0, 1.0):
        y, outcome = _descend(x, sign * v, settings.descent_step, classifier, species, settings.descent_max_step)
        ends.append(_end(outcome))
        configs.append(y)
        checks.append(_end(_descend(x, sign * v, settings.check_step, classifier, species,
                                    settings.descent_max_step)[1]))
    a0 = contact_matrix(configs[0].reshape(N, 2), species, potential)
    a1 = contact_matrix(configs[1].reshape(N, 2), species, potential)
    pairs = [(i, j) for i in range(N) for j in range(i + 1, N)]
    return TransitionState(x.reshape(N, 2), species, u, label, w, gmax, tuple(ends),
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
    from landscape.identity.contacts import contact_pairs
    from landscape.potentials.energy import energy
    from landscape.transitions.floppy import NEW_CONTACT, floppy_walk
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
    found, converged = [], 0
    for k in range(len(starts)):
        # one search a call, from here: a kernel looping over them would hold follow_mode's code
        # a second time, for numba to compile on a first run (seconds)
        y, u, gmax, _, status = follow_mode(starts[k], directions[k], species, *potential.tables(),
                                            task.classifier.minimiser.gradient_tol, s.max_iterations, s.trust,
                                            s.trust_max)
        if status == CONVERGED:
            converged += 1
            ts = judge_and_connect(y, u, gmax, species, task.classifier, s, kinds[k], task.first_start + k)
            if ts is not None:
                found.append(ts)
    walks = to_contact = plateaus = 0
    if s.walks:
        walks, to_contact, plateaus, by_walks = floppy_walk_saddles(x, species, task.classifier, s,
                                                                    task.first_start + len(starts))
        found += by_walks
    return SearchResult(converged, found, walks, to_contact, plateaus)


# warm-up groups of `clusters connect` (landscape.optimisation.warmup): each kernel called on a
# dimer with the argument types the searches' own calls have
@group("saddle", ("landscape.transitions.saddle:follow_mode", "landscape.transitions.saddle:projected_modes"))
def _compile_saddle(potential) -> None:
    x, species = dimer_configuration(potential)
    s, m = ConnectSettings(), MinimiserSettings()
    projected_modes(x, species, *potential.tables())
    follow_mode(x, np.ones(x.shape[0]), species, *potential.tables(), m.gradient_tol, 2, s.trust, s.trust_max)


@group("walk", ("landscape.transitions.floppy:floppy_walk", "landscape.potentials.energy:energy"),
       needs=("landscape.transitions.saddle:rigid_modes",))
def _compile_walk(potential) -> None:
    from landscape.transitions.floppy import floppy_walk
    x, species = dimer_configuration(potential)
    s = ConnectSettings()
    floppy_walk(x, species, potential.r_inflection, 0.95 * potential.sigma, np.int64(0), np.int64(1),
                np.zeros((0, 2), dtype=np.int64), s.walk_step, 2)
    energy(x, species, *potential.tables())
    gradient(x, species, *potential.tables())


@group("band", ("landscape.transitions.saddle:nudged_elastic_band",))
def _compile_band(potential) -> None:
    from landscape.transitions.saddle import nudged_elastic_band
    x, species = dimer_configuration(potential)
    nudged_elastic_band(np.stack([x, x, x]), species, *potential.tables(), 1.0, 2, 1e-3, 0.02)


# two lanes side by side (landscape.optimisation.warmup), of about equal work: the saddle search;
# the elastic band, the floppy walk (which links in the saddle search's rigid-body modes from
# numba's cache, NEEDS) and the catalogue look-up of the searches' ends
CONNECT = (("saddle", ("band", "walk", "look-up")),)
