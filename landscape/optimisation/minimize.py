"""Tight energy minimisation: L-BFGS with a capped, backtracking line search,
then Newton polish on the analytic Hessian.  Conventions as in landscape.potentials.energy.

Why two stages: L-BFGS is robust far from a minimum, but its Armijo test loses
meaning once energy changes reach round-off (|grad| ~ 1e-7); Newton steps on
the exact Hessian, with the three trivial (rigid-body) modes projected out,
then take max|grad| from ~1e-6 to ~1e-13 in two or three steps.  Where L-BFGS
hands over is `newton_from` (MinimiserSettings): 1e-6 for the catalogue's
minimiser, every stored sample's; the completeness check's trials hand over at
1e-2 (SurveySettings.newton_from), where Newton, a few steps more, replaces about
twenty L-BFGS iterations and reaches the same minimum (benchmarks/newton_from.py).

The truncated potential jumps at r_cut.  A line search refuses a step that
pulls a pair outward across r_cut (the energy jumps up), so the minimiser can
stall on that step with a clearly non-zero gradient: the returned status then
says STALLED, and the gradient test of stability.py rejects the point.

The kernels are compiled with error_model="numpy": each of their divisions is guarded (a
step against its positive cap, a curvature pair against sy > 1e-20, a pivot against its
margin), so Python's zero-division checks would never fire, and they cost compile and run
time.  Callers in Python use minimize_stepwise; kernels call minimize.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.optimisation.lapack import SOLVED, eigen_rows
from landscape.potentials.energy import centroid, energy_gradient_pulled
from landscape.potentials.hessian import hessian

CONVERGED, MAX_ITERATIONS, STALLED = 0, 1, 2
MEMORY = 8          # L-BFGS memory: curvature pairs kept
MAX_ESCAPES = 20    # steps across an energy step at r_cut before L-BFGS gives up (STALLED)
# Newton polish's steps per round; an int64, not an int: numba types a kernel's literal or global
# int by its value, which would compile newton_polish once more beside the specialisation called from Python
NEWTON_ITERATIONS = np.int64(100)
STATUS_NAMES = ("converged", "max_iterations", "stalled")


@njit(cache=True)
def max_abs(v):
    out = 0.0
    for k in range(v.shape[0]):
        a = abs(v[k])
        if a > out:
            out = a
        elif a != a:
            return np.inf  # NaN: never 'converged'
    return out


@njit(cache=True)
def dot(a, b):
    out = 0.0
    for k in range(a.shape[0]):
        out += a[k] * b[k]
    return out


@njit(cache=True)
def biggest_step(d):
    """Largest single-bubble displacement in a step d, shape (2N,)."""
    # one square root of the largest square: the same number (sqrt is monotonic and correctly rounded)
    biggest = 0.0
    for i in range(d.shape[0] // 2):
        step = d[2 * i] ** 2 + d[2 * i + 1] ** 2
        if step > biggest:
            biggest = step
    return np.sqrt(biggest)


@njit(cache=True, inline="always")
def memory_slot(head, k, M):
    """Row of S, Y holding the k-th most recent curvature pair (k = 0: the newest)."""
    idx = head - 1 - k
    if idx < 0:
        idx += M
    return idx


@njit(cache=True, inline="always")
def first_loop_step(S, Y, rho, alpha, idx, d):
    """One step of the two-loop recursion's first loop on d (2N,), memory row idx."""
    a = 0.0
    for j in range(d.shape[0]):
        a += S[idx, j] * d[j]
    a *= rho[idx]
    alpha[idx] = a
    for j in range(d.shape[0]):
        d[j] -= a * Y[idx, j]


@njit(cache=True, inline="always")
def second_loop_step(S, Y, rho, alpha, idx, d):
    """One step of the second loop."""
    beta = 0.0
    for j in range(d.shape[0]):
        beta += Y[idx, j] * d[j]
    c = alpha[idx] - rho[idx] * beta
    for j in range(d.shape[0]):
        d[j] += c * S[idx, j]


@njit(cache=True, error_model="numpy")
def lbfgs(x0, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull=0.0):
    """L-BFGS (memory MEMORY) until max|grad| < gtol.

    max_step caps the largest single-bubble displacement of a step (sigma_LL);
    pull > 0 adds the harmonic pull of energy.energy_gradient_pulled.
    Returns (x, U, max|grad|, iterations, status).
    """
    M = MEMORY
    D = x0.shape[0]
    # np.empty and explicit zeros: np.zeros's implementation is one more to compile on a first run
    S = np.empty((M, D))
    Y = np.empty((M, D))
    rho = np.empty(M)
    alpha_k = np.empty(M)
    for k in range(M):
        rho[k] = 0.0
        alpha_k[k] = 0.0
        for j in range(D):
            S[k, j] = 0.0
            Y[k, j] = 0.0
    x = np.empty(D)
    for j in range(D):      # not x0.copy(): numba's array copy is one more implementation to compile
        x[j] = x0[j]
    g = np.empty(D)
    xn = np.empty(D)
    gn = np.empty(D)
    d = np.empty(D)
    u = energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, pull, g)
    stored = 0
    head = 0
    gamma = 1.0
    status = MAX_ITERATIONS
    it = 0
    escapes = 0
    while it < max_iter:
        gmax = max_abs(g)
        if gmax < gtol:
            status = CONVERGED
            break
        # two-loop recursion: d = -H_k g
        # (explicit loops: no temporaries, no BLAS calls on 14-vectors)
        for j in range(D):
            d[j] = -g[j]
        for k in range(stored):
            first_loop_step(S, Y, rho, alpha_k, memory_slot(head, k, M), d)
        for j in range(D):
            d[j] *= gamma
        for k in range(stored - 1, -1, -1):
            second_loop_step(S, Y, rho, alpha_k, memory_slot(head, k, M), d)
        slope = dot(g, d)
        if slope >= 0.0 or gmax > 1e3:
            # Not a descent direction, or deep overlap where curvature pairs
            # span tens of decades and poison the memory: plain capped descent.
            for j in range(D):
                d[j] = -g[j]
            slope = dot(g, d)
            stored = 0
            gamma = 1.0
        biggest = biggest_step(d)
        if biggest > max_step:
            for j in range(D):
                d[j] *= max_step / biggest
            slope *= max_step / biggest
        # backtracking on the Armijo condition.  Where no step down to 1e-12 is accepted (most
        # often a pair sitting on r_cut that the gradient pulls outward, where the energy steps
        # up), a tiny fixed step across (1e-9 sigma_LL for the biggest displacement), and on from
        # the other side; a point that keeps bouncing between the two sides is no minimum and
        # stays STALLED.  One energy call for both: LLVM optimises the energy's code once more
        # for each place a kernel calls it, a first run's compile time
        step_length = 1.0
        escaping = False
        while True:
            for j in range(D):
                xn[j] = x[j] + step_length * d[j]
            un = energy_gradient_pulled(xn, species, sigma, eps, r_cut, m, n, pull, gn)
            if escaping or (un <= u + 1e-4 * step_length * slope and np.isfinite(un)):
                break
            step_length *= 0.5
            if not step_length > 1e-12:
                escapes += 1
                big = biggest_step(d)
                if escapes > MAX_ESCAPES or not (big > 0.0 and np.isfinite(big)):
                    status = STALLED   # (not finite: overflowed energies, bubbles all but on top of each other)
                    break
                escaping = True
                step_length = 1e-9 / big
        if status == STALLED:
            break
        if escaping:
            stored = 0     # a secant pair across the step means nothing
            gamma = 1.0
        sy = 0.0
        yy = 0.0
        for k in range(D):
            S[head, k] = xn[k] - x[k]
            Y[head, k] = gn[k] - g[k]
            sy += S[head, k] * Y[head, k]
            yy += Y[head, k] * Y[head, k]
        if not escaping and sy > 1e-20 and yy > 0.0:
            rho[head] = 1.0 / sy
            gamma = sy / yy
            head = (head + 1) % M
            if stored < M:
                stored += 1
        for j in range(D):
            x[j] = xn[j]
            g[j] = gn[j]
        u = un
        it += 1
    return x, u, max_abs(g), it, status


# projected_newton_step and absolute_eigen_step: kernels of their own, not inline="always" as the
# small helpers above are; inlining a function this size at numba's level costs a first run
# (an empty numba cache) more compile time than compiling it apart and calling it
@njit(cache=True, error_model="numpy")
def projected_newton_step(H, g, x, p, A, rot):
    """Newton step p = -(H + c P)^-1 g with P the projector on the three rigid-body
    modes (two translations, rotation about the centroid) and c the largest
    diagonal element of H, by Cholesky.  Returns False, leaving p undefined, if
    that matrix is not positive definite with margin 1e-10 c (then the
    eigen-decomposition path is taken): near a minimum it nearly always is, and a
    14 x 14 Cholesky costs a fraction of an eigen-decomposition.
    A (2N, 2N) and rot (2N,) are work space (the caller's, allocated once)."""
    D = x.shape[0]
    N = D // 2
    c = 0.0
    for k in range(D):
        if H[k, k] > c:
            c = H[k, k]
    if not c > 0.0:
        return False
    cx, cy = centroid(x)
    norm2 = 0.0
    for i in range(N):
        rot[2 * i] = -(x[2 * i + 1] - cy)
        rot[2 * i + 1] = x[2 * i] - cx
        norm2 += rot[2 * i] ** 2 + rot[2 * i + 1] ** 2
    # c P = c / N on the like-axis entries (translations) + c rot rot^T / |rot|^2
    translation = c / N
    scale = c / norm2 if norm2 > 0.0 else 0.0
    for a in range(D):
        ra = scale * rot[a]
        for b in range(D):
            t = ra * rot[b]
            if ((a ^ b) & 1) == 0:
                t += translation
            A[a, b] = H[a, b] + t
    # in-place Cholesky, lower triangle
    for j in range(D):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if d <= 1e-10 * c:
            return False
        d = np.sqrt(d)
        A[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, D):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v * inv
    for i in range(D):          # L z = -g
        v = -g[i]
        for k in range(i):
            v -= A[i, k] * p[k]
        p[i] = v / A[i, i]
    for i in range(D - 1, -1, -1):  # L^T p = z
        v = p[i]
        for k in range(i + 1, D):
            v -= A[k, i] * p[k]
        p[i] = v / A[i, i]
    return True


@njit(cache=True, error_model="numpy")
def absolute_eigen_step(H, g, p):
    """p (D,) = -sum_k (v_k.g)/|lambda_k| v_k over the modes of H (D, D) with
    |lambda_k| > 1e-10 max|lambda|: the Newton step with every curvature made positive.
    The eigenpairs are np.linalg.eigh's, bit for bit.  No step (p = 0) where H is not finite
    or LAPACK fails: the caller's line search then stops (STALLED)."""
    D = g.shape[0]
    for j in range(D):
        p[j] = 0.0
    V = np.empty((D, D))          # V[k] is the k-th eigenvector
    w = np.empty(D)
    if eigen_rows(H, V, w) != SOLVED:
        return
    lam_max = max(abs(w[0]), abs(w[-1]))
    for k in range(D):
        if abs(w[k]) > 1e-10 * lam_max:
            c = 0.0
            for j in range(D):
                c += V[k, j] * g[j]
            c /= abs(w[k])
            for j in range(D):
                p[j] -= c * V[k, j]


@njit(cache=True, error_model="numpy")
def newton_polish(x0, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step):
    """Modified Newton on the exact Hessian: step -sum_k (v_k.g)/|lambda_k| v_k over
    the non-trivial modes (|lambda| > 1e-10 lambda_max; the rigid-body modes are
    left out), capped at max_step, with a backtracking search that accepts a
    lower energy or, once energy changes are round-off, a lower max|grad|.
    Using |lambda| keeps every step downhill, so a soft valley is followed to
    its end and a saddle is left along its negative mode.
    Returns (x, U, max|grad|, iterations, status)."""
    D = x0.shape[0]
    x = np.empty(D)
    for j in range(D):      # not x0.copy(), as in lbfgs
        x[j] = x0[j]
    g = np.empty(D)
    gn = np.empty(D)
    xn = np.empty(D)
    p = np.empty(D)
    work = np.empty((D, D))
    rot = np.empty(D)
    # the pulled energy without pull: the kernel L-BFGS compiles anyway, not one more
    u = energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, g)
    gmax = max_abs(g)
    it = 0
    status = MAX_ITERATIONS
    while it < max_iter:
        if gmax < gtol:
            status = CONVERGED
            break
        H = hessian(x, species, sigma, eps, r_cut, m, n)
        if not projected_newton_step(H, g, x, p, work, rot):
            # not positive definite off the rigid-body modes: the |lambda| step
            absolute_eigen_step(H, g, p)
        biggest = biggest_step(p)
        if biggest > max_step:
            for j in range(D):
                p[j] *= max_step / biggest
        slope = dot(g, p)
        round_off = 1e-12 * max(1.0, abs(u))
        step_length = 1.0
        accepted = False
        gnmax = gmax
        un = u
        for _ in range(40):
            for j in range(D):
                xn[j] = x[j] + step_length * p[j]
            un = energy_gradient_pulled(xn, species, sigma, eps, r_cut, m, n, 0.0, gn)
            gnmax = max_abs(gn)
            if not np.isfinite(un):
                pass
            elif un < u + 1e-4 * step_length * slope or (gnmax < gmax and un <= u + round_off):
                accepted = True
                break
            step_length *= 0.5
        it += 1
        if not accepted:
            status = STALLED
            break
        for j in range(D):      # not x[:] = xn: a slice copy compiles numba's shape-error path, seconds cold
            x[j] = xn[j]
            g[j] = gn[j]
        u = un
        gmax = gnmax
    if gmax < gtol:
        status = CONVERGED
    return x, u, gmax, it, status


@njit(cache=True)
def minimize(x0, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, newton_from):
    """L-BFGS to max|grad| < newton_from (or gtol if looser), then modified Newton to
    gtol; if Newton stalls (an energy step at r_cut in its way), L-BFGS takes
    over again (to 1e-6), up to three rounds.  Returns (x, U, max|grad|, iterations, status)."""
    x, u, gmax, it, status = lbfgs(x0, species, sigma, eps, r_cut, m, n, max(gtol, newton_from), max_iter, max_step)
    return finish_minimize(x, u, gmax, it, status, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step)


def minimize_stepwise(x0, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, newton_from):
    """`minimize` for a caller in Python, with the same arguments and the same results bit for
    bit: the same steps, with finish_minimize's rounds run by the interpreter, each calling the
    compiled lbfgs or newton_polish.  Why: numba links a callee's code into each caller and
    optimises it again there, so compiling `minimize` costs lbfgs and newton_polish over again;
    this needs only those two, which compile side by side on a first run (landscape.optimisation
    .warmup).  Kernels (basin hopping's quench, the batch minimisers) call `minimize` itself."""
    x, u, gmax, it, status = lbfgs(x0, species, sigma, eps, r_cut, m, n, max(gtol, newton_from), max_iter, max_step)
    return finish_minimize.py_func(x, u, gmax, it, status, species, sigma, eps, r_cut, m, n, gtol, max_iter,
                                   max_step)


@njit(cache=True, inline="always")
def finish_minimize(x, u, gmax, total, status, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step):
    """`minimize` after its first L-BFGS round, which returned (x, u, gmax, total, status).

    inline="always": a kernel that called it as a compiled function of its own would link in
    its code, lbfgs and newton_polish included, and LLVM would optimise all of it once for this
    function and once again for the caller (batch_minimize.finish_rows, minimize); inlined, it
    is optimised once, in the caller.  minimize_stepwise runs its Python source."""
    coarse = max(gtol, 1e-6)
    for rounds in range(3):
        if rounds > 0:
            x, u, gmax, it, status = lbfgs(x, species, sigma, eps, r_cut, m, n, coarse, max_iter, max_step)
            total += it
        if status == MAX_ITERATIONS:
            break
        if gmax < gtol:
            status = CONVERGED
            break
        x, u, gmax, it, status = newton_polish(x, species, sigma, eps, r_cut, m, n, gtol, NEWTON_ITERATIONS,
                                                max_step)
        total += it
        if status == CONVERGED:
            break
    return x, u, gmax, total, status


@njit(cache=True)
def quench(x0, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, pull, newton_from):
    """Minimise one starting configuration x0, shape (2N,): with pull > 0, first an L-BFGS
    descent with the harmonic pull to the centroid (to max|grad| < 1e-3), then the pull is
    switched off and the tight minimisation of `minimize` follows.
    Returns (x, U, max|grad|, status)."""
    x = x0.copy()
    if pull > 0.0:
        x, _, _, _, _ = lbfgs(x, species, sigma, eps, r_cut, m, n, 1e-3, max_iter, max_step, pull)
    x, u, gmax, _, status = minimize(x, species, sigma, eps, r_cut, m, n, gtol, max_iter, max_step, newton_from)
    return x, u, gmax, status
