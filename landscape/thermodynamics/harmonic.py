"""Harmonic superposition and harmonic transition-state theory on the catalogued landscape.

Following Wales, *Energy Landscapes* (2003), ch. 2 and 6, in units k_B = 1, mass 1.  For a
minimum a (energy U_a, non-zero Hessian eigenvalues lambda_1..lambda_{2N-3}, moment of inertia
I_a = sum_i |r_i - centroid|^2, point-group order o_a) the configurational partition function,
up to factors common to every minimum of a composition, is

    Z_a(T) = exp(-U_a / T) sqrt(I_a) / (o_a prod_i sqrt(lambda_i))

(sqrt(I_a) is the length of the 2D rotational orbit; the N_S! N_L! permutations of identical
bubbles, the translations and the (2 pi T)^((2N-3)/2) of the harmonic integral are the same for
every minimum and cancel).  A cluster's occupation probability sums Z over the cluster and its
variants: p_i(T) = sum_{a in i} Z_a / sum_b Z_b.  The configurational heat capacity of the same
sum is C(T) = (2N - 3)/2 + (<U^2> - <U>^2) / T^2.

The rate through a transition state t from minimum a (harmonic TST with Vineyard's prefactor)
is k_t(a -> b) = (o_a / (2 pi o_t)) exp((f_a - f_t)/2) sqrt(I_t / I_a) exp(-(U_t - U_a) / T), with
f = sum of ln(lambda) over the non-zero modes (the TS's negative one left out).  It obeys
detailed balance with Z: Z_a k(a -> b) = Z_b k(b -> a), for every TS exactly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.model.records import MINIMUM, CompositionEntry


def point_group_order(positions: np.ndarray, species: np.ndarray, adjacency: np.ndarray,
                      tol: float = 1e-6) -> int:
    """Order of the 2D point group (rotations and reflections) of a configuration, positions (N, 2):
    the species-preserving automorphisms of its contact graph that a rigid motion (proper or
    improper) realises on the coordinates within tol (sigma_LL)."""
    import pynauty

    from landscape.identity.distance import rotate, rotation_angle
    from landscape.identity.labels import automorphisms, nauty_graph

    generators = pynauty.autgrp(nauty_graph(adjacency, species))[0]
    centred = positions - positions.mean(axis=0)
    order = 0
    for perm in automorphisms(generators, len(species)):
        target = centred[list(perm)]
        for mirror in (False, True):
            source = centred * np.array([1.0, -1.0]) if mirror else centred
            if np.max(np.abs(rotate(source, rotation_angle(target, source)) - target)) < tol:
                order += 1
    return order


def moment_of_inertia(positions: np.ndarray) -> float:
    """sum_i |r_i - centroid|^2 (mass 1), sigma_LL^2."""
    return float(np.sum((positions - positions.mean(axis=0)) ** 2))


def _log_modes(eigenvalues: np.ndarray, zero_tol: float, skip_negative: bool) -> float:
    scale = np.max(np.abs(eigenvalues))
    keep = np.abs(eigenvalues) > zero_tol * scale
    if skip_negative:
        keep &= eigenvalues > 0
    return float(np.sum(np.log(eigenvalues[keep])))


@dataclass
class Minimum:
    """What the harmonic sums need of one minimum."""

    index: int
    variant: int
    energy: float
    log_modes: float      # f = sum ln(lambda), non-zero modes
    inertia: float
    order: int

    def log_z(self, T: float) -> float:
        return -self.energy / T + 0.5 * np.log(self.inertia) - np.log(self.order) - 0.5 * self.log_modes


def minima_of(entry: CompositionEntry, zero_tol: float = 1e-8) -> list[Minimum]:
    return [Minimum(c.index, c.variant, c.energy, _log_modes(c.eigenvalues, zero_tol, False),
                    moment_of_inertia(c.positions), point_group_order(c.positions, c.species, c.adjacency))
            for c in entry.all_minima()]


def occupation(entry: CompositionEntry, temperatures, zero_tol: float = 1e-8) -> np.ndarray:
    """p_i(T) of every cluster (variants summed in): shape (len(temperatures), K)."""
    minima = minima_of(entry, zero_tol)
    T = np.atleast_1d(np.asarray(temperatures, dtype=float))
    logz = np.array([[m.log_z(t) for m in minima] for t in T])            # (T, M)
    logz -= logz.max(axis=1, keepdims=True)
    z = np.exp(logz)
    p = np.zeros((len(T), len(entry.clusters)))
    for k, m in enumerate(minima):
        p[:, m.index - 1] += z[:, k]
    return p / p.sum(axis=1, keepdims=True)


def heat_capacity(entry: CompositionEntry, temperatures, zero_tol: float = 1e-8) -> np.ndarray:
    """C(T) / k_B of the harmonic superposition: (2N - 3)/2 + Var(U) / T^2, shape (len(T),)."""
    minima = minima_of(entry, zero_tol)
    T = np.atleast_1d(np.asarray(temperatures, dtype=float))
    U = np.array([m.energy for m in minima])
    out = []
    for t in T:
        logz = np.array([m.log_z(t) for m in minima])
        w = np.exp(logz - logz.max())
        w /= w.sum()
        mean = np.sum(w * U)
        out.append((2 * entry.n - 3) / 2 + np.sum(w * (U - mean) ** 2) / t**2)
    return np.array(out)


@dataclass
class Rate:
    """One directed rate through one transition state: k(T) = prefactor exp(-barrier / T)."""

    source: int           # position of the minimum in minima_of(entry)
    target: int
    barrier: float        # U_t - U_source, eps_LL
    log_prefactor: float  # ln[(o_a / (2 pi o_t)) exp((f_a - f_t)/2) sqrt(I_t / I_a)]

    def at(self, T: float) -> float:
        return float(np.exp(self.log_prefactor - self.barrier / T))


def rates_of(entry: CompositionEntry, potential, zero_tol: float = 1e-8) -> tuple[list[Minimum], list[Rate]]:
    """Both directions of every TS joining two catalogued minima (degenerate ones drop out:
    they do not change a cluster's occupation)."""
    from landscape.identity.contacts import contact_matrix
    minima = minima_of(entry, zero_tol)
    where = {(m.index, m.variant): k for k, m in enumerate(minima)}
    rates = []
    for ts in entry.transition_states:
        a, b = ts.ends
        if a.kind != MINIMUM or b.kind != MINIMUM or (a.index, a.variant) == (b.index, b.variant):
            continue
        f_t = _log_modes(ts.eigenvalues, zero_tol, True)
        adjacency = contact_matrix(ts.positions, ts.species, potential)
        o_t = point_group_order(ts.positions, ts.species, adjacency)
        i_t = moment_of_inertia(ts.positions)
        for s, e in ((a, b), (b, a)):
            m = minima[where[(s.index, s.variant)]]
            log_pre = np.log(m.order / (2 * np.pi * o_t)) + 0.5 * (m.log_modes - f_t) + 0.5 * np.log(i_t / m.inertia)
            rates.append(Rate(where[(s.index, s.variant)], where[(e.index, e.variant)], ts.energy - m.energy,
                              float(log_pre)))
    return minima, rates


def rate_matrix(minima: list, rates: list, T: float) -> np.ndarray:
    """K (M, M) with dp/dt = K p: K[b, a] = sum of k(a -> b), columns summing to zero."""
    K = np.zeros((len(minima), len(minima)))
    for r in rates:
        k = r.at(T)
        K[r.target, r.source] += k
        K[r.source, r.source] -= k
    return K


def evaporation(entry: CompositionEntry, potential) -> tuple[np.ndarray, np.ndarray]:
    """(barrier, frequency), each shape (M,) over entry.all_minima(): the energy to take the
    least bound bubble of each minimum to infinity with the others left in place (its pair
    energies summed: an upper bound on the relaxed dissociation energy, eps_LL), and the
    attempt frequency sqrt(V''(r_m) / mu) / 2 pi of its closest pair (mu = 1/2, the reduced
    mass).  The rate nu exp(-barrier / T) is HTST with a tight transition state: the free
    bubble's extra entropy is left out (entropic factor 1, so a lower bound on the rate)."""
    from landscape.identity.contacts import distances
    barrier, frequency = [], []
    for c in entry.all_minima():
        r = distances(c.positions)
        sp = c.species
        binding = [(-float(sum(potential.pair_energy(r[b, j], sp[b], sp[j]) for j in range(c.n) if j != b)), b)
                   for b in range(c.n)]
        e, b = min(binding)
        others = [j for j in range(c.n) if j != b]
        j = others[int(np.argmin(r[b, others]))]
        stiffness = potential.eps[sp[b], sp[j]] * potential.m * potential.n / potential.r_min[sp[b], sp[j]] ** 2
        barrier.append(e)
        frequency.append(np.sqrt(stiffness / 0.5) / (2.0 * np.pi))
    return np.array(barrier), np.array(frequency)


@dataclass
class Annealed:
    """The master equation's result: cluster probabilities (K,) of the runs still whole at T = 0,
    and the share of the start still whole (1 without evaporation)."""

    probability: np.ndarray
    whole: float


def anneal_open(entry: CompositionEntry, potential, t0: float, rate: float, start: str = "equilibrium",
                zero_tol: float = 1e-8, steps: int = 400, basin: np.ndarray | None = None,
                evaporate: bool = False) -> Annealed:
    """The master equation over the composition's minima, integrated while T falls linearly from
    t0 to 0 at `rate` (T(t) = t0 - rate t), from the harmonic equilibrium at t0 (or, with start =
    'basin', from the cluster probabilities `basin`, spread over each cluster's minima by their
    equilibrium weights).  With evaporate, each minimum also loses probability to fragments at
    the rate of `evaporation`.  Each of `steps` temperature intervals is one matrix
    exponential at its mid temperature."""
    from scipy.linalg import expm

    minima, rates = rates_of(entry, potential, zero_tol)
    logz = np.array([m.log_z(t0) for m in minima])
    p = np.exp(logz - logz.max())
    if start == "basin":
        if basin is None:
            raise ValueError("start='basin' needs the basin probabilities")
        weights = np.zeros(len(minima))
        totals = np.zeros(len(entry.clusters))
        for k, m in enumerate(minima):
            totals[m.index - 1] += p[k]
        for k, m in enumerate(minima):
            weights[k] = basin[m.index - 1] * p[k] / totals[m.index - 1]
        p = weights
    p = p / p.sum()
    barrier, frequency = evaporation(entry, potential) if evaporate else (None, None)
    whole = 1.0
    edges = np.linspace(t0, 0.0, steps + 1)
    dt = (t0 / steps) / rate
    for hi, lo in zip(edges, edges[1:]):
        T = 0.5 * (hi + lo)
        K = rate_matrix(minima, rates, T)
        if evaporate:
            K = K - np.diag(frequency * np.exp(-barrier / T))
        if np.max(np.abs(K)) * dt < 1e-14:
            break                                   # frozen: nothing moves any more
        p = np.clip(expm(K * dt) @ p, 0.0, None)
        whole *= p.sum()
        p /= p.sum()
    out = np.zeros(len(entry.clusters))
    for k, m in enumerate(minima):
        out[m.index - 1] += p[k]
    return Annealed(out, float(whole))


def anneal(entry: CompositionEntry, potential, t0: float, rate: float, start: str = "equilibrium",
           zero_tol: float = 1e-8, steps: int = 400, basin: np.ndarray | None = None) -> np.ndarray:
    """anneal_open's cluster probabilities without evaporation, shape (K,): escape to fragments
    is not in the network."""
    return anneal_open(entry, potential, t0, rate, start, zero_tol, steps, basin).probability


def parse_temperatures(text: str) -> np.ndarray:
    """The --temperatures option -> temperatures (K,), k_B T in eps_LL, each in (0, 100]:
    'FIRST:LAST:COUNT' (COUNT evenly spaced values, FIRST <= LAST), one value '0.2', or a comma
    list '0.1,0.2,0.3' (kept in the order given)."""
    from landscape.errors import InputError
    usage = "FIRST:LAST:COUNT (e.g. 0.01:0.5:50), one value (0.2) or a comma list (0.1,0.2,0.3)"
    text = text.strip()
    try:
        if ":" in text:
            first, last, count = text.split(":")
            first, last, count = float(first), float(last), int(count)
            if not (np.isfinite(first) and np.isfinite(last) and first <= last and 1 <= count <= 10000):
                raise InputError(f"--temperatures FIRST:LAST:COUNT needs FIRST <= LAST and 1..10000 values, "
                                 f"got {text!r}")
            values = np.linspace(first, last, count)
        else:
            values = np.array([float(v) for v in text.split(",")])
            if len(values) > 10000:
                raise InputError(f"--temperatures takes at most 10000 values, got {len(values)}")
    except ValueError:
        raise InputError(f"--temperatures must be {usage}, got {text!r}") from None
    if not np.all(np.isfinite(values) & (values > 0) & (values <= 100)):
        raise InputError(f"--temperatures must all be finite, > 0 and <= 100 (k_B T in eps_LL), got {text!r}")
    return values


def leaders(p_row: np.ndarray, k: int = 2) -> list[tuple[int, float]]:
    """The k most probable clusters of one row of occupation(): [(index, p), ...]."""
    order = np.argsort(-p_row)[:k]
    return [(int(i + 1), float(p_row[i])) for i in order]
