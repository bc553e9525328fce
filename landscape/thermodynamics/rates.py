"""Rate constants and mean first-passage times between sets of minima, by graph transformation.

The network at temperature T: minima i with HTST rates k_{i->j} through every stored
transition state (harmonic.rates_of), waiting times tau_i = 1 / sum_j k_{i->j} and
branching probabilities P[j, i] = k_{i->j} tau_i.  Graph transformation (Trygubenko and
Wales 2006; Wales 2009) removes a minimum x exactly: every path through x is folded into
its neighbours,

    P[j, i] += P[j, x] P[x, i] / (1 - P[x, x]),    tau_i += P[x, i] tau_x / (1 - P[x, x]),

with 1 - P[x, x] computed as the sum of x's branching probabilities to the other minima,
which keeps the result accurate when the escape probabilities differ by many orders of
magnitude (low T), where a linear solve of the master equation loses every digit.

first_passage(source, target): the mean first-passage time from the source set (started in
local equilibrium within it) to the target set; the rate constant k_MFPT = (1 / p_S) sum_s
p_s / T_s; and the non-steady-state rate constant k_NSS = (1 / p_S) sum_s p_s C_s / tau_s,
C_s the probability that a trajectory leaving s reaches the target before the source set
(Wales 2009).  k_NSS obeys detailed balance, k_NSS(A->B) p_A = k_NSS(B->A) p_B; k_MFPT does not
in general (it counts the returns within the source set), and the two agree when the source
is one deep basin.
Times in the units of the rates' prefactors (sigma_LL sqrt(m / eps_LL), mass 1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from landscape.errors import InputError
from landscape.model.records import CompositionEntry
from landscape.settings import check_seed
from landscape.thermodynamics.harmonic import rate_matrix, rates_of


@dataclass
class Network:
    """One composition's minima and HTST rates at one temperature."""

    keys: list               # (index, variant) of each minimum, in minima_of order
    K: np.ndarray            # (M, M) rate matrix: K[j, i] = k_{i->j}, K[i, i] = -sum_j k_{i->j}
    log_peq: np.ndarray      # (M,) log of the harmonic equilibrium weight of each minimum
    T: float


def network(entry: CompositionEntry, potential, T: float, zero_tol: float = 1e-8) -> Network:
    entry.require_transition_states()
    if not (np.isfinite(T) and T > 0):
        raise InputError(f"temperature must be a positive number, got {T!r}")
    minima, rates = rates_of(entry, potential, zero_tol)
    return Network([(m.index, m.variant) for m in minima], rate_matrix(minima, rates, T),
                   np.array([m.log_z(T) for m in minima]), T)


def members(net: Network, clusters) -> np.ndarray:
    """Positions of the minima of the given cluster indices (variants included), shape (m,)."""
    wanted = set(int(c) for c in clusters)
    found = np.array([k for k, (index, _) in enumerate(net.keys) if index in wanted], dtype=int)
    missing = wanted - {net.keys[k][0] for k in found}
    if missing:
        raise InputError(f"no cluster {sorted(missing)[0]} in the network (clusters 1..{max(i for i, _ in net.keys)})")
    return found


def _branching(K: np.ndarray):
    """(P (M, M), tau (M,)) of a rate matrix; a minimum with no exit keeps P[:, i] = 0."""
    out = -np.diag(K).copy()
    rates = K - np.diag(np.diag(K))
    with np.errstate(divide="ignore", invalid="ignore"):
        P = np.where(out > 0, rates / out, 0.0)
        tau = np.where(out > 0, 1.0 / out, np.inf)
    return P, tau


def eliminate(P: np.ndarray, tau: np.ndarray, remove, columns: list | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Graph transformation: remove the minima `remove` one by one.  Returns (P, tau, kept),
    the branching probabilities and waiting times of the minima kept (positions `kept` of the
    input).  P: (M, M) with P[j, i] the probability of i -> j; tau: (M,).  columns, if given,
    receives (x, where x goes next among the minima left when it was removed) per removal,
    for a back-substitution (committors)."""
    P, tau = P.copy(), tau.copy()
    alive = np.ones(len(tau), dtype=bool)
    for x in remove:
        alive[x] = False
        out = P[:, x] * alive                       # x -> the minima still in the network
        leave = out.sum()                           # 1 - P[x, x], without the cancellation
        if leave == 0:
            raise InputError("a minimum to be folded away has no exit to the rest of the network")
        if columns is not None:
            columns.append((x, out / leave))
        into = P[x, :] * alive                      # i -> x, for every i kept
        P += np.outer(out, into) / leave
        tau += into * tau[x] / leave
        P[x, :] = 0.0
        P[:, x] = 0.0
    kept = np.flatnonzero(alive)
    return P[np.ix_(kept, kept)], tau[kept], kept


@dataclass
class Passage:
    """From a source set to a target set at one temperature."""

    mfpt: float              # mean first-passage time, the source in local equilibrium
    rate: float              # k_MFPT = (1 / p_S) sum_s p_s / T_s
    rate_nss: float          # k_NSS = (1 / p_S) sum_s p_s C_s / tau_s (detailed balance)
    per_source: np.ndarray   # (|S|,) the first-passage time from each source minimum
    p_source: float          # equilibrium probability of the source set (of the whole network)


def first_passage(net: Network, source: np.ndarray, target: np.ndarray) -> Passage:
    """Mean first-passage time and rate constant from `source` to `target` (positions of
    minima, disjoint), by graph transformation."""
    if set(source) & set(target):
        raise InputError("the source and target sets share a cluster")
    P, tau = _branching(net.K)
    tau_source = tau[source].copy()
    keep = set(source) | set(target)
    intermediate = [k for k in range(len(tau)) if k not in keep]
    P, tau, kept = eliminate(P, tau, intermediate)
    where = {int(k): n for n, k in enumerate(kept)}
    s_pos, t_pos = [where[int(s)] for s in source], [where[int(t)] for t in target]
    commit = np.array([P[t_pos, s].sum() for s in s_pos])      # leave s, reach the target first
    times = []
    for n, s in enumerate(s_pos):
        others = [o for o in s_pos if o != s]
        Q, t, left = eliminate(P, tau, others)
        at = int(np.flatnonzero(left == s)[0])
        reach = Q[:, at][[int(np.flatnonzero(left == x)[0]) for x in t_pos]].sum()   # = 1 - P_ss
        times.append(t[at] / reach if reach > 0 else np.inf)
    times = np.array(times)
    logw = net.log_peq[source]
    w = np.exp(logw - logw.max())
    w /= w.sum()
    p_all = np.exp(net.log_peq - net.log_peq.max())
    p_source = float(p_all[source].sum() / p_all.sum())
    return Passage(float(w @ times), float(w @ (1.0 / times)), float(w @ (commit / tau_source)), times, p_source)


def first_passage_linear(net: Network, source: np.ndarray, target: np.ndarray) -> float:
    """The same mean first-passage time by a dense linear solve of the master equation
    (sum_j K[j, i] T_j = -1 off the target): exact in exact arithmetic, and a cross-check of
    graph transformation where the rates span few orders of magnitude."""
    rest = np.array([k for k in range(net.K.shape[0]) if k not in set(target)])
    A = net.K.T[np.ix_(rest, rest)]
    times = np.linalg.solve(A, -np.ones(len(rest)))
    at = {int(k): n for n, k in enumerate(rest)}
    logw = net.log_peq[source]
    w = np.exp(logw - logw.max())
    return float((w / w.sum()) @ times[[at[int(s)] for s in source]])


def committors(net: Network, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """q_i, shape (M,): the probability that the network, started in minimum i, reaches the
    target set before the source set (0 on the source, 1 on the target).  The other minima are
    folded away one by one (graph transformation), each recording where it goes next among
    those left; q then follows by back-substitution in reverse order.  That keeps q accurate
    at low T, where a linear solve for it loses its digits like the first-passage times."""
    if set(source) & set(target):
        raise InputError("the source and target sets share a cluster")
    P, tau = _branching(net.K)
    q = np.zeros(len(tau))
    q[target] = 1.0
    ends = set(int(k) for k in source) | set(int(k) for k in target)
    columns: list = []
    eliminate(P, tau, [k for k in range(len(tau)) if k not in ends], columns)
    for x, column in reversed(columns):
        q[x] = column @ q
    return q


def direct_rates(entry: CompositionEntry, potential, source_clusters, target_clusters, T: float,
                 zero_tol: float = 1e-8) -> list[tuple]:
    """The HTST rate constant of every single transition state from a source cluster to a
    target cluster: [(from index, to index, barrier (eps_LL), k (1/time))], lowest barrier first."""
    minima, rates = rates_of(entry, potential, zero_tol)
    src, dst = set(int(c) for c in source_clusters), set(int(c) for c in target_clusters)
    out = [(minima[r.source].index, minima[r.target].index, r.barrier, r.at(T)) for r in rates
           if minima[r.source].index in src and minima[r.target].index in dst]
    return sorted(out, key=lambda row: row[2])


@njit(cache=True)
def _kmc_kernel(K, starts, target, seed):
    """Gillespie trajectories on K (M, M) from each start in `starts` until a minimum with
    target[j] True is reached; returns the first-passage time of each (NaN if one is stuck)."""
    np.random.seed(seed)
    M = K.shape[0]
    out = np.empty(starts.shape[0])
    for n in range(starts.shape[0]):
        i, t = starts[n], 0.0
        while not target[i]:
            escape = -K[i, i]
            if escape <= 0.0:
                t = np.nan
                break
            t += -np.log(1.0 - np.random.random()) / escape
            u, acc = np.random.random() * escape, 0.0
            j = 0
            for j in range(M):
                if j != i:
                    acc += K[j, i]
                    if acc >= u:
                        break
            i = j
        out[n] = t
    return out


def first_passage_kmc(net: Network, source: np.ndarray, target: np.ndarray, trajectories: int = 2000,
                      seed: int = 0) -> tuple[float, float]:
    """(mean, standard error) of the first-passage time from `source` (started in local
    equilibrium within it) to `target` by kinetic Monte Carlo on the same rates: a stochastic
    check of graph transformation where the passage takes few enough hops."""
    check_seed(seed)
    logw = net.log_peq[source]
    w = np.exp(logw - logw.max())
    rng = np.random.default_rng(seed)
    starts = rng.choice(np.asarray(source), size=trajectories, p=w / w.sum())
    mask = np.zeros(net.K.shape[0], dtype=np.bool_)
    mask[target] = True
    times = _kmc_kernel(np.ascontiguousarray(net.K), starts.astype(np.int64), mask, seed % 2**32)
    return float(times.mean()), float(times.std() / np.sqrt(trajectories))
