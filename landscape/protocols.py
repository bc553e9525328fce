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
Dynamics: landscape.dynamics (BAOAB Langevin).  Every run has its own seed,
drawn from SeedSequence(seed), so results do not depend on the number of
workers; runs are processed in blocks of BLOCK.
"""
from __future__ import annotations

import itertools
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from landscape.classify import Classifier
from landscape.cluster import CompositionEntry, Sample
from landscape.composition import species_array
from landscape.dynamics import cooling_runs, insertion_runs
from landscape.errors import InputError
from landscape.minimize import quench_batch
from landscape.potential import Potential
from landscape.sampling import Tally, box_side

BLOCK = 250
DEFAULTS = {"t0": 0.2, "rate": 0.1, "dt": 0.005, "gamma": 1.0, "packing": 0.3}


def all_orders(n_s: int, n_l: int) -> list[str]:
    """Every distinct insertion order, e.g. 20 for 3S3L, in lexicographic order (L before S)."""
    return sorted({"".join(p) for p in itertools.permutations("S" * n_s + "L" * n_l)})


def _order_array(order: str, n_s: int, n_l: int) -> np.ndarray:
    text = order.upper()
    if sorted(text) != sorted("S" * n_s + "L" * n_l):
        raise InputError(f"insertion order {order!r} does not match composition {n_s}S{n_l}L")
    return np.array([0 if c == "S" else 1 for c in text], dtype=np.int64)


def run_seeds(seed: int, runs: int) -> np.ndarray:
    return np.random.SeedSequence(seed).generate_state(runs, dtype=np.uint32).astype(np.int64)


def _block(task) -> Tally:
    entry, potential, settings, protocol, seeds, orders, params = task
    species = species_array(entry.n_s, entry.n_l)
    tables = potential.tables()
    side = box_side(species, potential, params["packing"])
    d = potential.diameters
    if protocol == "cooling":
        xs, ok = cooling_runs(seeds, species, *tables, d, side, params["boundary"] == "closed",
                              params["t0"], params["rate"], params["dt"], params["gamma"])
    else:
        xs, ok = insertion_runs(seeds, orders, *tables, d, side, params["t0"], params["rate"],
                                params["dt"], params["gamma"])
    classifier = Classifier(entry, potential, settings)
    tally = Tally(entry)
    tally.unplaced = int(np.count_nonzero(~ok))   # the cell was too crowded to place every bubble
    xs, us, gs, _ = quench_batch(xs[ok], species, *tables, classifier.gradient_tol, 10000, 0.1, 0.0)
    for x, u, g in zip(xs, us, gs):
        tally.add(classifier.classify(x, u, g, species))
    return tally


def sample_protocol(entry: CompositionEntry, potential: Potential, settings: dict, protocol: str, runs: int,
                    seed: int, name: str, order: str | None = None, boundary: str = "open", workers: int = 1,
                    **options) -> Sample:
    """Protocol 1 ('cooling') or 2 ('insertion') for `runs` runs; returns the Sample."""
    params = dict(DEFAULTS)
    params.update({k: v for k, v in options.items() if v is not None})
    if params["rate"] <= 0 or params["t0"] <= 0 or params["dt"] <= 0 or params["gamma"] < 0:
        raise InputError("--rate, --t0 and --dt must be positive and --gamma non-negative")
    if not 0 < params["packing"] < 0.9:
        raise InputError("--packing must be in (0, 0.9)")
    if boundary not in ("open", "closed"):
        raise InputError(f"--boundary must be open or closed, got {boundary!r}")
    seeds = run_seeds(seed, runs)
    orders = np.zeros((runs, entry.n), dtype=np.int64)
    if protocol == "insertion":
        boundary = "closed"
        if order is None:
            raise InputError("the insertion protocol needs --order (e.g. LLLSSS, random or all)")
        if order.lower() == "random":
            rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
            base = species_array(entry.n_s, entry.n_l)
            orders = np.array([rng.permutation(base) for _ in range(runs)]).reshape(runs, entry.n)
        else:
            orders[:] = _order_array(order, entry.n_s, entry.n_l)
    elif protocol != "cooling":
        raise InputError(f"unknown protocol {protocol!r}")
    params["boundary"] = boundary
    tasks = [(entry, potential, settings, protocol, seeds[b:b + BLOCK], orders[b:b + BLOCK], params)
             for b in range(0, runs, BLOCK)]
    total = Tally(entry)
    if workers > 1 and len(tasks) > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork")) as pool:
            for tally in pool.map(_block, tasks):
                total.merge(tally)
    else:
        for task in tasks:
            total.merge(_block(task))
    species = species_array(entry.n_s, entry.n_l)
    recorded = dict(params, cell_side=box_side(species, potential, params["packing"]),
                    thermostat="BAOAB Langevin", wall="harmonic, k_wall = 100 (closed only)",
                    run_seeds="SeedSequence(seed).generate_state(runs)")
    if protocol == "insertion":
        recorded["order"] = order.upper() if order.lower() != "random" else "random"
    return total.sample(name, protocol, recorded, seed, runs, entry.n)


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
                             bounds=[(0.0, 1.0)] * n,
                             constraints=[{"type": "eq", "fun": lambda w: np.sum(w) - 1.0}],
                             options={"ftol": 1e-14, "maxiter": 500})
        w = np.clip(res.x, 0.0, None)
        w /= w.sum()
        if best is None or rms(w) < rms(best):
            best = w
    return best, rms(best), P @ best
