"""Compile the kernels a command needs in parallel, before the work starts.

On a first run (an empty numba cache) a command spends most of its time compiling, one
kernel after another in one process.  Kernels that do not call one another can compile at
the same time in different workers; numba's cache then hands each compiled kernel to every
process that needs it (a kernel calling one compiled elsewhere loads it from the cache and
links it in).  `compile_ahead` runs named groups of warm-up calls, stage by stage, a stage's
entries side by side (in the workers and in the command's own process): a group compiles its
kernels by calling them on a dimer, with the argument types the command's own calls have; a
group whose kernels numba's cache already holds is skipped.  Nothing computed here is kept;
results never depend on it.

Groups here are the minimiser's and the classifier's; other layers add their own
(landscape.transitions.search for connect, landscape.sampling.basin for basin hopping,
enumerate.certify for the graph-side certificate).
"""
from __future__ import annotations

import importlib
import time
from typing import Callable

import numpy as np
from numba import njit

from landscape.parallel import Pool
from landscape.potentials.pair import Potential
from landscape.settings import MinimiserSettings

GROUPS: dict[str, Callable[[Potential], None]] = {}
PROBES: dict[str, tuple[str, ...]] = {}
NEEDS: dict[str, tuple[str, ...]] = {}

# how long a group waits for the kernels it needs (NEEDS) to reach numba's cache: a guard
# against a lane that failed, far beyond any compilation; the group then compiles them itself
NEEDS_WAIT_S = 60.0


def group(name: str, probes: tuple[str, ...], needs: tuple[str, ...] = ()):
    """Register fn(potential) as the warm-up group `name`; probes: 'module:kernel' of the kernels
    it compiles last (whose presence in numba's cache says the group has nothing to do); needs:
    'module:kernel' of kernels it calls that another lane of its stage compiles (or a group before
    it in its own lane).  It starts once they are in numba's cache, so that it loads them from
    there rather than compiling them a second time; a need that no group of its stage probes for
    is not waited for (the group compiles it itself)."""
    def register(fn):
        GROUPS[name] = fn
        PROBES[name] = probes
        NEEDS[name] = needs
        return fn
    return register


def _kernel(path: str):
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


def cached(kernel, potential: Potential) -> bool:
    """Whether numba's on-disk cache holds `kernel` compiled on this machine, for this potential's
    exponents where it takes them.  Reads the cache's index only (numba's own, not public API:
    where it cannot be read, True, so that nothing is compiled ahead)."""
    try:
        from landscape.potentials.exponents import ExponentType
        cache = kernel._cache
        magic = kernel.targetctx.codegen().magic_tuple()
        index = cache._cache_file._load_index()
        exponents = {ExponentType(potential.m), ExponentType(potential.n)}
        for signature, key_magic, _ in index:
            types = set(signature)
            takes_exponents = any(isinstance(t, ExponentType) for t in types)
            if key_magic == magic and (not takes_exponents or exponents <= types):
                return True
        return False
    except Exception:
        return True


def dimer_configuration(potential: Potential) -> tuple[np.ndarray, np.ndarray]:
    """(x (4,), species (2,) int64): an S and an L bubble at their pair's minimum."""
    species = np.array([0, 1], dtype=np.int64)
    return np.array([0.0, 0.0, potential.r_min[0, 1], 0.0]), species


# what L-BFGS and Newton polish both call: compiled once, linked into both
_SHARED = ("landscape.optimisation.minimize:max_abs", "landscape.optimisation.minimize:dot",
           "landscape.optimisation.minimize:biggest_step", "landscape.potentials.energy:energy_gradient_pulled")


@group("energy", _SHARED)
def _energy(potential: Potential) -> None:
    """The energy and gradient, and the vector helpers of the two minimisers."""
    from landscape.optimisation.minimize import biggest_step, dot, max_abs
    from landscape.potentials.energy import energy_gradient_pulled
    x, species = dimer_configuration(potential)
    max_abs(x)
    dot(x, x)
    biggest_step(x)
    energy_gradient_pulled(x, species, *potential.tables(), 0.0, np.empty_like(x))


@group("lbfgs", ("landscape.optimisation.minimize:lbfgs",))
def _lbfgs(potential: Potential) -> None:
    from landscape.optimisation.minimize import lbfgs
    x, species = dimer_configuration(potential)
    m = MinimiserSettings()
    lbfgs(x, species, *potential.tables(), m.gradient_tol, m.max_iterations, m.max_step)


@group("hessian", ("landscape.potentials.hessian:hessian",))
def _hessian(potential: Potential) -> None:
    """The Hessian: newton_polish's, and the MS test's (called from Python)."""
    from landscape.potentials.hessian import hessian
    x, species = dimer_configuration(potential)
    hessian(x, species, *potential.tables())


@group("newton", ("landscape.optimisation.minimize:newton_polish",),
       needs=_SHARED + ("landscape.potentials.hessian:hessian",))
def _newton(potential: Potential) -> None:
    """Newton polish for minimize_stepwise, with its Cholesky and eigen steps (kernels of their
    own, compiled here; the Hessian, the energy and the helpers it calls are linked in from
    numba's cache)."""
    from landscape.optimisation.minimize import NEWTON_ITERATIONS, newton_polish
    x, species = dimer_configuration(potential)
    m = MinimiserSettings()
    newton_polish(x, species, *potential.tables(), m.gradient_tol, NEWTON_ITERATIONS, m.max_step)


@group("keys", ("landscape.identity.graph_keys:block_keys", "landscape.identity.graph_keys:fingerprints_within"))
def _keys(potential: Potential) -> None:
    from landscape.identity.graph_keys import block_keys, fingerprints_within
    x, species = dimer_configuration(potential)
    fps = block_keys(x[None, :], species, potential.r_inflection)[3]
    fingerprints_within(fps[0], fps[0], 1e-6)


def dimer_classifier(potential: Potential):
    """(classifier, x (4,), U, species (2,)): a Classifier whose catalogue is the SL dimer, and
    that dimer at its minimum."""
    from landscape.optimisation.classify import Classifier, cluster_from_minimum
    from landscape.identity.minima_index import MinimaIndex
    from landscape.optimisation.stability import assess
    from landscape.potentials.energy import energy
    from landscape.settings import GrowthSettings
    x, species = dimer_configuration(potential)
    settings = GrowthSettings()
    u = energy(x, species, *potential.tables())
    cluster = cluster_from_minimum(x, u, 0.0, species, assess(x, species, potential, 0.0, settings.minimiser))
    return Classifier(MinimaIndex.of([cluster], settings), 1, potential, settings), x, u, species


@group("look-up", ("landscape.identity.graph_keys:relabelled_keys", "landscape.identity.known_minima:look_up_block"))
def _look_up(potential: Potential) -> None:
    """The catalogue look-up of a classifier (its index of one minimum: the dimer)."""
    classifier, x, u, species = dimer_classifier(potential)
    classifier.classify(x, u, 0.0, species)


_TWO_LANE = ("landscape.potentials.energy:energy_gradient_pulled_two",
             "landscape.optimisation.batch_minimize:two_lane_directions")


@group("two-lane-energy", _TWO_LANE[:1])
def _two_lane_energy(potential: Potential) -> None:
    """The block quench's energy of two configurations at once."""
    from landscape.potentials.energy import energy_gradient_pulled_two
    x, species = dimer_configuration(potential)
    energy_gradient_pulled_two(x, x.copy(), species, *potential.tables(), 0.0, np.empty_like(x), np.empty_like(x))


@group("two-lane-directions", _TWO_LANE[1:])
def _two_lane_directions(potential: Potential) -> None:
    """The block quench's two-loop recursion for two lanes (with no lane active: nothing done)."""
    from landscape.optimisation.batch_minimize import two_lane_directions
    from landscape.optimisation.minimize import MEMORY
    x, _ = dimer_configuration(potential)
    D = x.shape[0]
    off = np.zeros(2, dtype=np.bool_)
    zero = np.zeros(2, dtype=np.int64)
    two_lane_directions(np.zeros((2, MEMORY, D)), np.zeros((2, MEMORY, D)), np.zeros((2, MEMORY)),
                        np.zeros((2, MEMORY)), zero, zero.copy(), np.ones(2), np.zeros((2, D)), np.zeros((2, D)), off)


@group("batch-lbfgs", ("landscape.optimisation.batch_minimize:lbfgs_batch",), needs=_TWO_LANE)
def _batch_lbfgs(potential: Potential) -> None:
    """A classifier's block quench, its L-BFGS stages: the two-lane L-BFGS (the two-lane energy
    and recursion it calls are linked in from numba's cache)."""
    from landscape.optimisation.batch_minimize import lbfgs_batch
    x, species = dimer_configuration(potential)
    m = MinimiserSettings()
    lbfgs_batch(x[None, :], species, *potential.tables(), m.gradient_tol, m.max_iterations, m.max_step, 0.02)


@group("finish", ("landscape.optimisation.batch_minimize:finish_rows",))
def _finish(potential: Potential) -> None:
    """A classifier's block quench, the rest: Newton polish and further rounds, row by row (it
    links in the build's L-BFGS and Newton polish)."""
    from landscape.optimisation.batch_minimize import finish_rows
    x, species = dimer_configuration(potential)
    m = MinimiserSettings()
    one = np.zeros(1, dtype=np.int64)
    finish_rows(x[None, :].copy(), np.zeros(1), np.zeros(1), one, one.copy(), species, *potential.tables(),
                m.gradient_tol, m.max_iterations, m.max_step)


# a quench sample, in three lanes: the two-lane energy, then the two-lane L-BFGS once the
# recursion is compiled too (NEEDS); the recursion, then the rest of the block quench; the
# catalogue look-up
QUENCH_SAMPLE = ((("two-lane-energy", "batch-lbfgs"), ("two-lane-directions", "finish"), "look-up"),)

# a build, in three lanes side by side: the energy then L-BFGS; the classifier's keys; the Hessian
# then Newton polish, which waits for the energy (NEEDS) and links it in from numba's cache.  The
# lanes hold about equal work, and three on two cores keep both busy to the end.  Not the look-up:
# growth's workers compile it in their first tasks, side by side (benchmarks/build.py: a stage of
# its own made a first build 4 s slower)
MINIMISER = ((("energy", "lbfgs"), "keys", ("hessian", "newton")),)


def _never() -> bool:
    return False


def _run_lane(task: tuple[tuple[str, ...], Potential, frozenset], others_done: Callable[[], bool] = _never) -> None:
    """Run a lane's groups in turn; task: (names, potential, the probes of every group its stage
    runs).  A group waits only for needs that its stage compiles: a stage that does not compile
    a kernel leaves it to the group (which compiles it, or loads it from numba's cache)."""
    names, potential, compiled_here = task
    for name in names:
        _await(tuple(p for p in NEEDS.get(name, ()) if p in compiled_here), potential, others_done)
        GROUPS[name](potential)


def _await(needs: tuple[str, ...], potential: Potential, others_done: Callable[[], bool] = _never) -> None:
    """Return once every kernel in needs is in numba's cache, once others_done() (a lane that
    was to compile them has ended, maybe in an error), or after NEEDS_WAIT_S."""
    deadline = time.monotonic() + NEEDS_WAIT_S
    while (not all(cached(_kernel(path), potential) for path in needs) and not others_done()
           and time.monotonic() < deadline):
        time.sleep(0.01)


def _start_compiler() -> None:
    """Set up numba's compiler in this process (about 0.3 s, paid by the first compilation in a
    process): done before the pool's workers fork, they inherit it rather than each paying it."""
    njit(lambda: 0)()


def compile_ahead(pool: Pool, potential: Potential, stages=MINIMISER) -> None:
    """Run the warm-up groups that numba's cache lacks, a stage after the one before.  A stage's
    entries run side by side: the last in this process, the others in pool's workers.  An entry
    is a group's name or a lane, a tuple of names run in turn.  With two cores, three entries
    keep both busy to the end of the stage where two unequal ones would leave one idle.
    Nothing to gain (and nothing done) with one worker or a Dask scheduler (whose workers are
    other machines with caches of their own)."""
    if pool.workers <= 1 or pool.scheduler is not None:
        return
    # with a warm cache, nothing: workers forked now would each load every kernel from the cache,
    # where those forked later inherit them from the parent
    def missing(names):
        return tuple(name for name in names if not all(cached(_kernel(p), potential) for p in PROBES[name]))
    stages = [[lane for lane in (missing((entry,) if isinstance(entry, str) else entry) for entry in stage) if lane]
              for stage in stages]
    if not any(stages):
        return
    _start_compiler()
    for stage in stages:
        if not stage:
            continue
        compiled_here = frozenset(p for lane in stage for name in lane for p in PROBES[name])
        *others, own = stage
        started = [pool.submit(_run_lane, (lane, potential, compiled_here)) for lane in others]
        _run_lane((own, potential, compiled_here), lambda: any(future.done() for future in started))
        for future in started:
            future.result()
