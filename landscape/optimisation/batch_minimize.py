"""Minimisation of a block of configurations, two at a time.

`lbfgs_batch` runs landscape.optimisation.minimize.lbfgs on every row of a block with two rows in
flight ("lanes"): each lane holds one configuration's L-BFGS state, and the lanes'
two-loop recursions and energy evaluations run interleaved (energy.
energy_gradient_pulled_two).  Why: an L-BFGS iteration at N = 6-8 is mostly chains of
dependent additions (16-element dot products, the pair sum), each waiting on the
previous addition's latency; two independent chains side by side fill those waits.
A lane whose configuration is done takes the next row of the block.

Each row gets exactly the operations of lbfgs, in lbfgs's order, so the same bits
(tests/landscape/optimisation/test_batch_minimize.py holds the two to each other): a block's
results do not depend on how its rows were paired.

`quench_batch` is landscape.optimisation.minimize.quench for every row, its two L-BFGS stages
(with the pull, then without) through lbfgs_batch and the rest (Newton polish,
further rounds) row by row (finish_rows: minimize.finish_minimize).  It is plain Python around
the two kernels: numba optimises and emits a callee's code again inside every kernel that calls
it, so a kernel around lbfgs_batch would cost a first run its compilation a second time, and the
two kernels compile side by side (landscape.optimisation.warmup).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.potentials.energy import energy_gradient_pulled, energy_gradient_pulled_two
from landscape.optimisation.minimize import (CONVERGED, MAX_ESCAPES, MAX_ITERATIONS, MEMORY, STALLED, dot, max_abs,
                                biggest_step, finish_minimize, first_loop_step, memory_slot, second_loop_step)


@njit(cache=True)
def two_lane_directions(S, Y, rho, alpha, stored, head, gamma, g, d, active):
    """d[l] = -H_l g[l], lbfgs's two-loop recursion, for each lane l with active[l]; the
    steps both lanes take are interleaved.  S, Y (2, MEMORY, D); rho, alpha (2, MEMORY).

    A kernel of its own, not inline="always" in lbfgs_batch: numba inlines by copying a
    function's code and running its passes again inside the caller, which cost a first
    quench sample more than compiling this once."""
    D = g.shape[1]
    M = S.shape[1]
    n0 = stored[0] if active[0] else 0
    n1 = stored[1] if active[1] else 0
    for lane in range(2):
        if active[lane]:
            for j in range(D):
                d[lane, j] = -g[lane, j]
    for k in range(max(n0, n1)):
        i0 = memory_slot(head[0], k, M)
        i1 = memory_slot(head[1], k, M)
        if k < n0 and k < n1:
            a0 = 0.0
            a1 = 0.0
            for j in range(D):
                a0 += S[0, i0, j] * d[0, j]
                a1 += S[1, i1, j] * d[1, j]
            a0 *= rho[0, i0]
            a1 *= rho[1, i1]
            alpha[0, i0] = a0
            alpha[1, i1] = a1
            for j in range(D):
                d[0, j] -= a0 * Y[0, i0, j]
                d[1, j] -= a1 * Y[1, i1, j]
        elif k < n0:
            first_loop_step(S[0], Y[0], rho[0], alpha[0], i0, d[0])
        else:
            first_loop_step(S[1], Y[1], rho[1], alpha[1], i1, d[1])
    for lane in range(2):
        if active[lane]:
            for j in range(D):
                d[lane, j] *= gamma[lane]
    for k in range(max(n0, n1) - 1, -1, -1):
        i0 = memory_slot(head[0], k, M)
        i1 = memory_slot(head[1], k, M)
        if k < n0 and k < n1:
            b0 = 0.0
            b1 = 0.0
            for j in range(D):
                b0 += Y[0, i0, j] * d[0, j]
                b1 += Y[1, i1, j] * d[1, j]
            c0 = alpha[0, i0] - rho[0, i0] * b0
            c1 = alpha[1, i1] - rho[1, i1] * b1
            for j in range(D):
                d[0, j] += c0 * S[0, i0, j]
                d[1, j] += c1 * S[1, i1, j]
        elif k < n0:
            second_loop_step(S[0], Y[0], rho[0], alpha[0], i0, d[0])
        elif k < n1:
            second_loop_step(S[1], Y[1], rho[1], alpha[1], i1, d[1])


@njit(cache=True)
def lbfgs_batch(starts, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull=0.0):
    """minimize.lbfgs for every row of starts (K, 2N), two rows at a time, the same bits.
    Returns (x (K, 2N), U (K,), max|grad| (K,), iterations (K,), status (K,))."""
    K, D = starts.shape
    M = MEMORY
    # np.empty throughout, each entry written before it is read: np.zeros, np.ones and np.full
    # are implementations of their own for numba to compile per shape and dtype (a first run's
    # seconds), where np.empty's few are shared
    S = np.empty((2, M, D))         # a lane's curvature pairs: rows k < stored of its job
    Y = np.empty((2, M, D))
    rho = np.empty((2, M))
    alpha = np.empty((2, M))
    x = np.empty((2, D))
    g = np.empty((2, D))
    xn = np.empty((2, D))
    gn = np.empty((2, D))
    d = np.empty((2, D))
    u = np.empty(2)
    un = np.empty(2)
    gmax = np.empty(2)
    slope = np.empty(2)
    step = np.empty(2)
    gamma = np.empty(2)
    stored = np.empty(2, dtype=np.int64)
    head = np.empty(2, dtype=np.int64)
    it = np.empty(2, dtype=np.int64)
    escapes = np.empty(2, dtype=np.int64)
    job = np.empty(2, dtype=np.int64)
    job[0] = job[1] = -1            # both lanes free
    active = np.empty(2, dtype=np.bool_)
    searching = np.empty(2, dtype=np.bool_)
    accepted = np.empty(2, dtype=np.bool_)
    xs = np.empty((K, D))
    us = np.empty(K)
    gs = np.empty(K)
    its = np.empty(K, dtype=np.int64)       # every row is written when its job ends
    status = np.empty(K, dtype=np.int64)
    following = 0
    while True:
        # each lane: hand back a finished row, take the next, until its row needs an iteration
        for lane in range(2):
            while True:
                if job[lane] < 0:
                    if following == K:
                        break
                    job[lane] = following
                    following += 1
                    for j in range(D):      # element by element: a row copy compiles numba's shape-error path
                        x[lane, j] = starts[job[lane], j]
                    u[lane] = energy_gradient_pulled(x[lane], species, sigma, eps, r_cut, m, n, pull, g[lane])
                    stored[lane] = 0
                    head[lane] = 0
                    gamma[lane] = 1.0
                    it[lane] = 0
                    escapes[lane] = 0
                if it[lane] >= max_iter:
                    status[job[lane]] = MAX_ITERATIONS
                else:
                    gmax[lane] = max_abs(g[lane])
                    if not gmax[lane] < gtol:
                        break
                    status[job[lane]] = CONVERGED
                k = job[lane]
                for j in range(D):
                    xs[k, j] = x[lane, j]
                us[k] = u[lane]
                gs[k] = max_abs(g[lane])
                its[k] = it[lane]
                job[lane] = -1
            active[lane] = job[lane] >= 0
        if not (active[0] or active[1]):
            break
        two_lane_directions(S, Y, rho, alpha, stored, head, gamma, g, d, active)
        for lane in range(2):
            searching[lane] = False
            accepted[lane] = False
            if not active[lane]:
                continue
            dl = d[lane]
            s = dot(g[lane], dl)
            if s >= 0.0 or gmax[lane] > 1e3:
                # lbfgs's fallback: plain capped descent, memory cleared
                for j in range(D):
                    dl[j] = -g[lane, j]
                s = dot(g[lane], dl)
                stored[lane] = 0
                gamma[lane] = 1.0
            biggest = biggest_step(dl)
            if biggest > max_step:
                for j in range(D):
                    dl[j] *= max_step / biggest
                s *= max_step / biggest
            slope[lane] = s
            step[lane] = 1.0
            searching[lane] = True
        # backtracking line search, both lanes' trial energies in one call while both search
        while searching[0] or searching[1]:
            for lane in range(2):
                if searching[lane]:
                    if step[lane] > 1e-12:
                        for j in range(D):
                            xn[lane, j] = x[lane, j] + step[lane] * d[lane, j]
                    else:
                        searching[lane] = False
            if searching[0] and searching[1]:
                un[0], un[1] = energy_gradient_pulled_two(xn[0], xn[1], species, sigma, eps, r_cut, m, n, pull,
                                                          gn[0], gn[1])
            elif searching[0] or searching[1]:
                # one call for either lane: each call of the energy is one more copy of its code
                # for numba to compile on a first run
                lane = 0 if searching[0] else 1
                un[lane] = energy_gradient_pulled(xn[lane], species, sigma, eps, r_cut, m, n, pull, gn[lane])
            for lane in range(2):
                if searching[lane]:
                    if un[lane] <= u[lane] + 1e-4 * step[lane] * slope[lane] and np.isfinite(un[lane]):
                        accepted[lane] = True
                        searching[lane] = False
                    else:
                        step[lane] *= 0.5
        for lane in range(2):
            if not active[lane]:
                continue
            update_memory = accepted[lane]
            if not update_memory:
                # lbfgs's escape across an energy step at r_cut
                escapes[lane] += 1
                big = biggest_step(d[lane])
                if escapes[lane] > MAX_ESCAPES or not (big > 0.0 and np.isfinite(big)):
                    k = job[lane]
                    status[k] = STALLED
                    for j in range(D):
                        xs[k, j] = x[lane, j]
                    us[k] = u[lane]
                    gs[k] = max_abs(g[lane])
                    its[k] = it[lane]
                    job[lane] = -1
                    continue
                tiny = 1e-9 / big
                for j in range(D):
                    xn[lane, j] = x[lane, j] + tiny * d[lane, j]
                un[lane] = energy_gradient_pulled(xn[lane], species, sigma, eps, r_cut, m, n, pull, gn[lane])
                stored[lane] = 0
                gamma[lane] = 1.0
            h = head[lane]
            sy = 0.0
            yy = 0.0
            for j in range(D):
                S[lane, h, j] = xn[lane, j] - x[lane, j]
                Y[lane, h, j] = gn[lane, j] - g[lane, j]
                sy += S[lane, h, j] * Y[lane, h, j]
                yy += Y[lane, h, j] * Y[lane, h, j]
            if update_memory and sy > 1e-20 and yy > 0.0:
                rho[lane, h] = 1.0 / sy
                gamma[lane] = sy / yy
                head[lane] = (h + 1) % M
                if stored[lane] < M:
                    stored[lane] += 1
            for j in range(D):
                x[lane, j] = xn[lane, j]
                g[lane, j] = gn[lane, j]
            u[lane] = un[lane]
            it[lane] += 1
    return xs, us, gs, its, status


@njit(cache=True)
def finish_rows(xs, us, gs, its, status, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step):
    """minimize.finish_minimize for every row of xs (K, 2N), in place: the rest of `minimize` after
    the first L-BFGS stage, which left xs, us, gs (K,), its, status (K,) int64."""
    for k in range(xs.shape[0]):
        x, us[k], gs[k], _, status[k] = finish_minimize(xs[k], us[k], gs[k], its[k], status[k], species, sigma,
                                                        eps, r_cut, m, n, gtol, max_iter, max_step)
        for j in range(x.shape[0]):     # not xs[k] = x: as in lbfgs_batch
            xs[k, j] = x[j]


def quench_batch(starts, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull, newton_from):
    """minimize.quench for every row of starts (M, 2N) float64, the same bits.
    Returns (x (M, 2N), U (M,), max|grad| (M,), status (M,))."""
    if pull > 0.0:
        xs = lbfgs_batch(starts, species, sigma, eps, r_cut, m, n, 1e-3, max_iter, max_step, pull)[0]
    else:
        xs = np.array(starts, dtype=np.float64, order="C")
    xs, us, gs, its, status = lbfgs_batch(xs, species, sigma, eps, r_cut, m, n, max(gtol, newton_from), max_iter,
                                          max_step, 0.0)
    finish_rows(xs, us, gs, its, status, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step)
    return xs, us, gs, status
