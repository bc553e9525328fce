"""The neighbourhood survey: every minimum displaced k times, and every new minimum in turn.

Each of a composition's catalogued minima (clusters and variants, in catalogue order) is
copied `perturbations` times; in each copy every bubble is displaced by a Gaussian of std
`step_size` (sigma_LL); each copy is minimised (with the centroid pull `pull` first when it
is not 0, as a basin-hopping step is; the check's default is none) and classified.  Every MS
minimum not catalogued that this reaches is displaced the same way in turn, and so on until
a round reaches nothing new: a closure over the displacement neighbourhoods of the minima.

Why a third search: a basin-hopping chain visits the minima about as often as their
Boltzmann weight at its temperature says, so a high or isolated minimum may never be a start
(the check's `unvisited_clusters`), and a minimum with a small basin next to it is then
reached by chance.  This survey starts from every catalogued minimum equally often, and its
displacements are smaller than a chain's, so it reaches the small basins next to the
catalogued minima, which is where the growth's misses sit (benchmarks/check_budget.py).
Why no pull: at 0.2 sigma_LL a copy does not fall apart without one, and the pull's
compressed first descent steers copies past variants whose pair sits just outside r_c
(benchmarks/survey_outcomes.py measures both settings).

Normal-mode displacements: each minimum is also displaced along each of its 2N - 3 normal
modes (the unit eigenvectors of its Hessian, the three rigid-body modes left out), both ways,
by each of `mode_amplitudes` (the length of the whole 2N-dimensional displacement, sigma_LL),
and these starts descend the same way.  Why: a Gaussian copy spreads its displacement over
every mode, mostly along stiff ones that fall straight back, while a move along one soft mode
is a collective rearrangement that reaches the small basins beside a minimum far more often
per start (benchmarks/survey_outcomes.py).  These
starts depend on the minimum alone, never on the seed.

Blocks: the minima in groups of BLOCK_MINIMA, block b drawing from
SeedSequence(seed).spawn(n_blocks)[b]; each block runs the closure over what it finds itself,
so the result depends on the seed and the catalogue, never on the number of workers.  A new
minimum two blocks both reach is displaced by each.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landscape.optimisation.classify import FRAGMENTED, KNOWN, NEW, Classifier, minimum_key
from landscape.model.composition import species_array
from landscape.potentials.hessian import hessian
from landscape.identity.minima_index import MinimaIndex
from landscape.settings import child_rng

BLOCK_MINIMA = 40


@dataclass(frozen=True)
class NeighbourhoodBlock:
    """The displacements of one block of minima."""

    classifier: Classifier
    species: np.ndarray          # (N,)
    starts: np.ndarray           # (M, 2N) the minima to displace
    perturbations: int           # copies of each minimum
    step_size: float             # std of each bubble's displacement, sigma_LL
    pull: float                  # centroid pull of the first descent, eps_LL / sigma_LL^2
    seed: int
    block: int
    n_blocks: int
    mode_amplitudes: tuple = ()  # lengths of the normal-mode displacements, sigma_LL (empty: none)


@dataclass
class NeighbourhoodResult:
    """What one block reached (merge_neighbourhood: what all of them did)."""

    trials: int = 0                               # every quench, mode displacements included
    reached: set = field(default_factory=set)     # (index, variant) of the catalogued minima reached
    new_minima: list = field(default_factory=list)  # MS minima not catalogued, in order of discovery
    rounds: int = 0                               # rounds of the closure (1: nothing new)
    unstable: int = 0
    fragmented: int = 0
    # the survey's saturation: (index, variant) or ("new", k) -> the first copy number (1-based,
    # of the `perturbations` copies of each catalogued minimum) whose quench reached it, first round only
    first_copy: dict = field(default_factory=dict)
    mode_trials: int = 0                          # of the trials, the normal-mode displacements


def displaced_copies(minima: np.ndarray, perturbations: int, step_size: float, rng) -> np.ndarray:
    """`perturbations` copies of each row of minima (M, 2N), in row order, every coordinate
    displaced by a Gaussian of std step_size: (M * perturbations, 2N)."""
    copies = np.repeat(np.asarray(minima, dtype=np.float64), perturbations, axis=0)
    copies += rng.normal(0.0, step_size, copies.shape)
    return copies


def mode_displacements(minima: np.ndarray, species: np.ndarray, tables: tuple, amplitudes) -> np.ndarray:
    """Each row of minima (M, 2N) displaced along each of its 2N - 3 normal modes (unit
    eigenvectors of its Hessian, ascending eigenvalue, the three of smallest |eigenvalue|, the
    rigid-body modes of a minimum, left out), by +a and -a for each amplitude a:
    (M * (2N - 3) * 2 * len(amplitudes), 2N), minimum by minimum, mode by mode, amplitude by
    amplitude, + before - (each mode's sign: its largest component positive).  Where
    eigenvalues are degenerate (a symmetric minimum), which basis of their plane LAPACK returns
    is its own choice.  tables: Potential.tables()."""
    minima = np.asarray(minima, dtype=np.float64)
    M, D = minima.shape
    signed = np.array([s * a for a in amplitudes for s in (1.0, -1.0)])
    if M == 0 or signed.size == 0:
        return np.empty((0, D))
    out = np.empty((M, D - 3, signed.size, D))
    for i in range(M):
        w, V = np.linalg.eigh(hessian(minima[i], species, *tables))
        modes = V[:, np.sort(np.argsort(np.abs(w))[3:])].T
        # LAPACK's sign of each eigenvector is arbitrary: fix it (largest component positive) so
        # that the starts come in the same order everywhere
        modes *= np.sign(modes[np.arange(D - 3), np.argmax(np.abs(modes), axis=1)])[:, None]
        out[i] = minima[i][None, None, :] + signed[None, :, None] * modes[:, None, :]
    return out.reshape(-1, D)


def block_rng(task: NeighbourhoodBlock) -> np.random.Generator:
    """The block's own random stream: SeedSequence(seed).spawn(n_blocks)[block]."""
    return child_rng(task.seed, task.block)


def survey_block(task: NeighbourhoodBlock) -> NeighbourhoodResult:
    """Worker: the closure of one block (module docstring)."""
    classifier, species = task.classifier, np.asarray(task.species, dtype=np.int64)
    rng = block_rng(task)
    found = MinimaIndex.of((), classifier.settings)
    result = NeighbourhoodResult()
    frontier = np.asarray(task.starts, dtype=np.float64)
    tables = classifier.potential.tables()
    while frontier.shape[0]:
        gaussian = displaced_copies(frontier, task.perturbations, task.step_size, rng)
        modes = mode_displacements(frontier, species, tables, task.mode_amplitudes)
        copies = np.concatenate([gaussian, modes])
        xs, us, gs = classifier.quench(copies, species, task.pull)
        result.trials += copies.shape[0]
        result.mode_trials += modes.shape[0]
        result.rounds += 1
        new = []
        for row, outcome in enumerate(classifier.classify_block(xs, us, gs, species, seen=found)):
            key, fresh = minimum_key(outcome, found)
            if outcome.kind == KNOWN:
                result.reached.add(key)
            elif outcome.kind == NEW:
                if fresh:
                    outcome.cluster.found_by = "neighbourhood"
                    new.append(outcome.cluster.positions.ravel())
            elif outcome.kind == FRAGMENTED:
                result.fragmented += 1
            else:
                result.unstable += 1
            if key is not None and result.rounds == 1 and row < gaussian.shape[0]:
                # the Gaussian copies are np.repeat'ed: row // k is the start
                result.first_copy.setdefault(key, row % task.perturbations + 1)
        frontier = np.array(new).reshape(len(new), species.shape[0] * 2)
    result.new_minima = found.items
    return result


def neighbourhood_blocks(entry, classifier: Classifier, perturbations: int, step_size: float, pull: float,
                         seed: int, mode_amplitudes: tuple = ()) -> list[NeighbourhoodBlock]:
    """The blocks of the survey of one composition's catalogued minima (none when there are
    neither Gaussian copies nor mode displacements)."""
    minima = entry.all_minima()
    if (perturbations == 0 and not mode_amplitudes) or not minima:
        return []
    starts = np.array([c.positions.ravel() for c in minima])
    species = species_array(entry.n_s, entry.n_l)
    n_blocks = -(-len(minima) // BLOCK_MINIMA)
    return [NeighbourhoodBlock(classifier, species, starts[b * BLOCK_MINIMA:(b + 1) * BLOCK_MINIMA], perturbations,
                               step_size, pull, seed, b, n_blocks, tuple(mode_amplitudes)) for b in range(n_blocks)]


def merge_neighbourhood(settings, results: list[NeighbourhoodResult]) -> NeighbourhoodResult:
    """The blocks' results merged in block order (rounds: the longest closure's): a minimum two
    blocks reached counts once, first reached at the lower of their first copy numbers."""
    found = MinimaIndex.of((), settings)
    first_copy = {}
    for r in results:
        merged = [found.add(c)[0] for c in r.new_minima]     # a block's k-th new minimum in the merged list
        for key, copy in r.first_copy.items():
            key = ("new", merged[key[1]]) if key[0] == "new" else key
            first_copy[key] = min(copy, first_copy.get(key, copy))
    return NeighbourhoodResult(sum(r.trials for r in results), set().union(*(r.reached for r in results)),
                               found.items, max((r.rounds for r in results), default=0),
                               sum(r.unstable for r in results), sum(r.fragmented for r in results), first_copy,
                               sum(r.mode_trials for r in results))
