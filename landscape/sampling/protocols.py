"""The paper's formation protocols, sampled against a catalogue.

protocol 1 ('cooling'): N bubbles at random non-overlapping positions in a
    square cell of side sqrt(N pi <sigma^2> / (4 phi)) (phi = `packing`,
    default 0.3), Gaussian velocities at T0, target temperature cooled
    linearly to 0 at rate R; open boundaries (the cell only sets the initial
    spread) or closed repulsive walls; then the tight minimisation.
protocol 2 ('insertion'): one bubble at a time, in a given S/L order, at a
    random non-overlapping position in the closed cell with kinetic energy
    k_B T0, each insertion followed by cooling from T0 to 0 at rate R.
    `order` is a string such as LLLSSS, 'random' (each run draws an order),
    or, from the CLI, 'all' (one sample per distinct order).
equilibrium: constant-temperature Langevin chains (or replica-exchange ladders)
    in a container about the cluster's centre of mass, quenched at intervals:
    the basins' occupation at T, to set beside harmonic superposition.
Dynamics: landscape.sampling.dynamics (BAOAB Langevin).  Every run has its own seed,
drawn from SeedSequence(seed), so results do not depend on the number of
workers; runs are processed in blocks of BLOCK.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from landscape.optimisation.classify import KNOWN, Classifier
from landscape.model.records import CompositionEntry, Sample
from landscape.model.composition import species_array
from landscape.sampling.dynamics import cooling_runs, insertion_runs
from landscape.errors import InputError
from landscape.parallel import stream_tasks
from landscape.potentials.pair import Potential
from landscape.sampling.quench import Tally, box_side
from landscape.settings import CoolingSettings, EquilibriumSettings, GrowthSettings, InsertionSettings, check_seed, child_rng

BLOCK = 250
MAX_RUNS = 10**7     # the per-run seeds are held in memory (8 bytes a run)


def all_orders(n_s: int, n_l: int) -> list[str]:
    """Every distinct insertion order, e.g. 20 for 3S3L, in lexicographic order (L before S)."""
    return sorted({"".join(p) for p in itertools.permutations("S" * n_s + "L" * n_l)})


def _order_array(order: str, n_s: int, n_l: int) -> np.ndarray:
    text = order.upper()
    if sorted(text) != sorted("S" * n_s + "L" * n_l):
        raise InputError(f"insertion order {order!r} does not match composition {n_s}S{n_l}L")
    return np.array([0 if c == "S" else 1 for c in text], dtype=np.int64)


def largest_stable_time_step(potential: Potential) -> float:
    """1 / omega_max, omega_max = sqrt(2 V''(r_m)) the fastest pair vibration (reduced mass 1/2).
    Velocity Verlet (BAOAB at gamma = 0) is unstable beyond 2 / omega; half of that leaves room
    for the repulsive wall, stiffer than the well's bottom."""
    return float(1.0 / np.sqrt(2.0 * potential.stiffest_curvature()))


def check_time_step(potential: Potential, dt: float) -> None:
    limit = largest_stable_time_step(potential)
    if dt > limit:
        raise InputError(f"--dt {dt:g} is too large for the stiffest pair of {potential.name()} "
                         f"(V'' = {potential.stiffest_curvature():.4g} at r_m): use --dt <= {limit:.3g}")


def run_seeds(seed: int, runs: int) -> np.ndarray:
    return np.random.SeedSequence(seed).generate_state(runs, dtype=np.uint32).astype(np.int64)


@dataclass(frozen=True)
class ProtocolBlock:
    """A block of runs of protocol 1 or 2, each run with its own seed."""

    classifier: Classifier
    species: np.ndarray                              # (N,)
    seeds: np.ndarray                                # (B,)
    orders: np.ndarray                               # (B, N) insertion orders (unused for cooling)
    settings: CoolingSettings | InsertionSettings


def protocol_block(task: ProtocolBlock) -> Tally:
    p, classifier, species = task.settings, task.classifier, task.species
    potential = classifier.potential
    tables = potential.tables()
    side = box_side(species, potential, p.packing)
    d = potential.diameters
    if isinstance(p, CoolingSettings):
        xs, ok = cooling_runs(task.seeds, species, *tables, d, side, p.boundary == "closed",
                              p.t0, p.rate, p.dt, p.gamma)
    else:
        xs, ok = insertion_runs(task.seeds, task.orders, *tables, d, side, p.t0, p.rate, p.dt, p.gamma)
    tally = Tally(classifier.n_clusters)
    tally.unplaced = int(np.count_nonzero(~ok))   # the cell was too crowded to place every bubble
    xs, us, gs = classifier.quench(xs[ok], species)
    tally.add_quenched(classifier, xs, us, gs, species)
    return tally


def sample_protocol(entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
                    protocol: CoolingSettings | InsertionSettings, runs: int, seed: int, name: str,
                    workers: int = 1, progress=None) -> Sample:
    """Protocol 1 (CoolingSettings) or 2 (InsertionSettings) for `runs` runs; returns the Sample.
    settings: the catalogue's GrowthSettings.  progress(k): k more runs done."""
    check_seed(seed)
    check_time_step(potential, protocol.dt)
    if runs > MAX_RUNS:
        raise InputError(f"--runs must be in [1, {MAX_RUNS:,}] for an MD protocol (each run is a "
                         f"simulation), got {runs}")
    seeds = run_seeds(seed, runs)
    random_order = isinstance(protocol, InsertionSettings) and protocol.order.lower() == "random"
    if isinstance(protocol, InsertionSettings):
        name_of_protocol, boundary = "insertion", "closed"
        fixed = None if random_order else _order_array(protocol.order, entry.n_s, entry.n_l)
    elif isinstance(protocol, CoolingSettings):
        name_of_protocol, boundary = "cooling", protocol.boundary
        fixed = np.zeros(entry.n, dtype=np.int64)
    else:
        raise InputError(f"unknown protocol settings {protocol!r}")
    classifier = Classifier.for_entry(entry, potential, settings)
    species = species_array(entry.n_s, entry.n_l)
    rng = child_rng(seed, 0)

    def tasks():
        """The blocks, made as they are taken; random orders are drawn run after run from one
        stream, so they do not depend on the block size or the workers."""
        for b in range(0, runs, BLOCK):
            n = min(BLOCK, runs - b)
            orders = (np.array([rng.permutation(species) for _ in range(n)]).reshape(n, entry.n) if random_order
                      else np.tile(fixed, (n, 1)))
            yield ProtocolBlock(classifier, species, seeds[b:b + n], orders, protocol)

    total = Tally(len(entry.clusters))
    for tally in stream_tasks(protocol_block, tasks(), workers,
                           progress=(lambda t: progress(BLOCK)) if progress else None):
        total.merge(tally)
    recorded = {k: v for k, v in protocol.as_dict().items() if k not in ("boundary", "order")}
    recorded.update(boundary=boundary, cell_side=box_side(species, potential, protocol.packing),
                    thermostat="BAOAB Langevin", wall="harmonic, k_wall = 100 (closed only)",
                    run_seeds="SeedSequence(seed).generate_state(runs)")
    if isinstance(protocol, InsertionSettings):
        recorded["order"] = protocol.order.upper() if protocol.order.lower() != "random" else "random"
    return total.sample(name, name_of_protocol, recorded, seed, runs, entry.n)


def sample_all_orders(entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
                      protocol: InsertionSettings, runs: int, seed: int, prefix: str,
                      workers: int = 1) -> dict[str, Sample]:
    """Protocol 2 for every distinct insertion order, `runs` runs each with the same seed:
    {f"{prefix}-{order}": Sample} in the order of all_orders."""
    return {f"{prefix}-{o}": sample_protocol(entry, potential, settings, replace(protocol, order=o), runs, seed,
                                             f"{prefix}-{o}", workers)
            for o in all_orders(entry.n_s, entry.n_l)}


def fit_order_weights(samples: list[Sample], target: np.ndarray):
    """Non-negative weights w (sum 1) of the order samples minimising the rms deviation
    of sum_k w_k p_k from the target probability vector.  Returns (w, rms, fitted)."""
    from scipy.optimize import minimize as scipy_minimize

    P = np.array([s.probability for s in samples]).T        # (K clusters, n orders)
    n = P.shape[1]

    def rms(w):
        return np.sqrt(np.mean((P @ w - target) ** 2))

    best = None
    # SLSQP from the uniform mixture and from every pure order: the problem is convex,
    # the restarts only guard against a poor first iterate
    for start in [np.full(n, 1.0 / n)] + [np.eye(n)[k] for k in range(n)]:
        res = scipy_minimize(lambda w: np.sum((P @ w - target) ** 2), start, method="SLSQP",
                             jac=lambda w: 2.0 * P.T @ (P @ w - target),   # exact: no finite differences
                             bounds=[(0.0, 1.0)] * n,
                             constraints=[{"type": "eq", "fun": lambda w: np.sum(w) - 1.0,
                                           "jac": lambda w: np.ones_like(w)}],
                             options={"ftol": 1e-14, "maxiter": 500})
        w = np.clip(res.x, 0.0, None)
        w /= w.sum()
        if best is None or rms(w) < rms(best):
            best = w
    return best, rms(best), P @ best


def rerun_sample(sample: Sample, entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
                 workers: int = 1) -> Sample:
    """Run a stored sample again from its recorded protocol, parameters and seed (the
    same counts come back: every sample reproduces from what its catalogue records)."""
    from landscape.sampling.quench import sample_basin_hopping, sample_quench
    from landscape.settings import HoppingSettings, QuenchSettings

    p = sample.parameters
    if sample.protocol == "quench":
        return sample_quench(entry, potential, settings, sample.runs, sample.seed, sample.name,
                             QuenchSettings.from_dict(p), workers)
    if sample.protocol == "basin-hopping":
        return sample_basin_hopping(entry, potential, settings, HoppingSettings.from_dict(p), sample.name, workers)
    kind = {"cooling": CoolingSettings, "insertion": InsertionSettings}.get(sample.protocol)
    if kind is None:
        raise InputError(f"sample {sample.name!r} has an unknown protocol {sample.protocol!r}")
    return sample_protocol(entry, potential, settings, kind.from_dict(p), sample.runs, sample.seed, sample.name,
                           workers)


@dataclass(frozen=True)
class EquilibriumChain:
    """One constant-temperature trajectory (or replica ladder) and the quenches along it."""

    classifier: Classifier
    species: np.ndarray        # (N,)
    seed: int
    start: np.ndarray          # (2N,) the global minimum, centred on the origin
    radius: float              # the container about the centre of mass, sigma_LL
    count: int                 # quenches along this chain
    settings: EquilibriumSettings


def ladder(settings: EquilibriumSettings) -> np.ndarray:
    """The replica temperatures, geometric from settings.temperature to settings.t_max, shape (R,)."""
    return np.geomspace(settings.temperature, settings.t_max, settings.replicas)


def container_radius(entry: CompositionEntry, margin: float) -> float:
    """Radius of the equilibrium container (sigma_LL): the farthest bubble centre from the centroid
    over every catalogued minimum of the composition (variants included), plus `margin`.  A bound
    cluster near any catalogued minimum then never touches it."""
    return margin + max(float(np.max(np.linalg.norm(c.positions - c.positions.mean(axis=0), axis=1)))
                        for c in entry.all_minima())


def equilibrium_chain(task: EquilibriumChain) -> Tally:
    """Worker: one chain (or, with replicas > 1, one replica-exchange ladder) and its quenches.
    The tally carries `exchange` = (accepted (R-1,), attempted (R-1,), round trips, burn-in rounds,
    <U> (R,), <U^2> (R,))."""
    from landscape.sampling.dynamics import equilibrium_snapshots, replica_exchange_snapshots
    s, classifier = task.settings, task.classifier
    potential = classifier.potential
    exchange = None
    if s.replicas > 1:
        snaps, accepted, attempted, trips, u1, u2, burnt = replica_exchange_snapshots(
            task.seed, task.start, task.species, *potential.tables(), potential.diameters, task.radius, ladder(s),
            s.burn_in, s.interval, task.count, s.dt, s.gamma, s.max_burn_rounds)
        exchange = (accepted, attempted, int(trips), int(burnt), u1, u2)
    else:
        snaps = equilibrium_snapshots(task.seed, task.start, task.species, *potential.tables(), potential.diameters,
                                      task.radius, s.temperature, s.burn_in, s.interval, task.count, s.dt, s.gamma)
    tally = Tally(classifier.n_clusters)
    tally.exchange = exchange
    xs, us, gs = classifier.quench(snaps, task.species)
    # consecutive quenches are correlated: counts by batch give the error of the batch means
    batches = min(s.batches, task.count)
    tally.batches = np.zeros((batches, classifier.n_clusters), dtype=np.int64)
    for k, outcome in enumerate(classifier.classify_block(xs, us, gs, task.species)):
        tally.add(outcome)
        if outcome.kind == KNOWN:
            tally.batches[k * batches // task.count, outcome.index - 1] += 1
    return tally


def heat_capacity_of_chains(temps: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Configurational heat capacity C(T) / k_B = (<U^2> - <U>^2) / T^2 of each chain, u1 and u2 of shape
    (chains, R) at the ladder temps (R,): the mean over chains and its standard error (nan for one chain),
    each (R,).  Comparable with the harmonic (2N - 3)/2 + Var(U)/T^2: the potential energy of the
    free rotations and translations is flat."""
    c = (u2 - u1**2) / temps**2
    err = c.std(axis=0, ddof=1) / np.sqrt(len(c)) if len(c) > 1 else np.full(len(temps), np.nan)
    return c.mean(axis=0), err


def sample_equilibrium(entry: CompositionEntry, potential: Potential, settings: GrowthSettings,
                       eq: EquilibriumSettings, runs: int, seed: int, name: str, workers: int = 1) -> Sample:
    """`runs` quenches in all, spread over eq.chains constant-temperature chains (chain c uses
    SeedSequence(seed).generate_state(chains)[c]); occupation frequencies of the basins visited.
    With replicas, also the swap statistics and C(T) on the ladder (heat_capacity_of_chains)."""
    check_seed(seed)
    check_time_step(potential, eq.dt)
    radius = container_radius(entry, eq.container_margin)
    start = (entry.clusters[0].positions - entry.clusters[0].positions.mean(axis=0)).ravel()
    classifier = Classifier.for_entry(entry, potential, settings)
    per = [runs // eq.chains + (1 if c < runs % eq.chains else 0) for c in range(eq.chains)]
    seeds = run_seeds(seed, eq.chains)
    # the canonical geometry's species order is the composition's (S first), as species_array
    tasks = [EquilibriumChain(classifier, entry.clusters[0].species, int(seeds[c]), start, radius, per[c], eq)
             for c in range(eq.chains) if per[c] > 0]
    total = Tally(len(entry.clusters))
    accepted = attempted = 0.0
    trips = 0
    energies, batches, burnt = [], [], []
    for tally in stream_tasks(equilibrium_chain, tasks, workers):
        total.merge(tally)
        batches.append(tally.batches.tolist())
        if tally.exchange is not None:
            accepted, attempted, trips = accepted + tally.exchange[0], attempted + tally.exchange[1], \
                trips + tally.exchange[2]
            burnt.append(tally.exchange[3])
            energies.append(tally.exchange[4:])
    exchange = {}
    if eq.replicas > 1:
        temps = ladder(eq)
        heat, heat_err = heat_capacity_of_chains(temps, *map(np.array, zip(*energies)))
        exchange = {"ladder": [round(float(t), 6) for t in temps],
                    "swap_acceptance": [round(float(a / max(b, 1.0)), 4) for a, b in zip(accepted, attempted)],
                    "round_trips": trips,
                    "burn_in_rounds": burnt,
                    "heat_capacity": [float(c) for c in heat],
                    "heat_capacity_stderr": [float(e) for e in heat_err]}
    recorded = dict(eq.as_dict(), **exchange, batch_counts=batches, container_radius=radius, thermostat="BAOAB Langevin, constant T",
                    container="harmonic, k_wall = 100, about the centre of mass",
                    start="cluster 1 at rest at the origin",
                    chain_seeds="SeedSequence(seed).generate_state(chains)")
    return total.sample(name, "equilibrium", recorded, seed, runs, entry.n)
