"""Total energy U and its gradient: numba kernels over flat coordinates.

Conventions for every kernel here and in hessian.py / minimize.py:
    x        shape (2N,), float64: (x_0, y_0, x_1, y_1, ...), in sigma_LL
    species  shape (N,), int64: 0 = S, 1 = L
    sigma, eps, r_cut  shape (2, 2): the species-pair tables of Potential.tables()
    m, n     exponents of V(r): floats, or exponents.Exponent (as Potential.tables() gives
             them), which makes them constants of the compiled kernel (one compilation per
             exponent pair, each as fast as hand-specialised code)
Pairs at r >= r_cut contribute nothing (truncated, unshifted potential).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def lj_coefficients(m, n):
    """(A, B) with V = eps [A (s/r)^m - B (s/r)^n]."""
    return 2.0 ** (m / 6.0) * n / (m - n), 2.0 ** (n / 6.0) * m / (m - n)


@njit(cache=True, inline="always")
def even_halves(m, n):
    """(m/2, n/2, True) for even integer exponents, else (0, 0, False)."""
    mi = int(m)
    ni = int(n)
    if mi == m and ni == n and mi % 2 == 0 and ni % 2 == 0:
        return mi // 2, ni // 2, True
    return 0, 0, False


@njit(cache=True, inline="always")
def pair_powers(q2, m, n, mh, nh, even):
    """((sigma/r)^m, (sigma/r)^n) from q2 = (sigma/r)^2.

    Even integer exponents (even, mh = m/2, nh = n/2 from even_halves): q2^mh and q2^nh by
    numba's binary exponentiation (the same multiplications in the same order, so the same bits
    as q2**mh, q2**nh), the squarings q2, q2^2, q2^4, ... shared by the two powers; with mh, nh
    constants of the kernel (exponents.Exponent) the compiler unrolls the loop.  Otherwise
    powers of q = sqrt(q2): repeated multiplication for integer exponents, several times faster
    than the general pow().  One helper, not three: each inlined function costs a first run
    (an empty numba cache) a tenth of a second or more per kernel that inlines it."""
    if even:
        a = q2
        rm = 1.0
        rn = 1.0
        em = mh
        en = nh
        while em != 0 or en != 0:
            if em & 1:
                rm *= a
            if en & 1:
                rn *= a
            em >>= 1
            en >>= 1
            if em != 0 or en != 0:
                a *= a
        return rm, rn
    q = np.sqrt(q2)
    mi = int(m)
    ni = int(n)
    if mi == m and ni == n:
        return q**mi, q**ni
    return q**m, q**n


@njit(cache=True)
def energy(x, species, sigma, eps, r_cut, m, n):
    """U(x), a float."""
    return energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, np.empty(x.shape[0]))


@njit(cache=True)
def energy_gradient(x, species, sigma, eps, r_cut, m, n, g):
    """U(x); writes dU/dx into g, shape (2N,): energy_gradient_pulled without the pull."""
    return energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, g)


@njit(cache=True)
def centroid(x):
    """(x_c, y_c) of flat coordinates x, shape (2N,)."""
    N = x.shape[0] // 2
    cx = 0.0
    cy = 0.0
    for i in range(N):
        cx += x[2 * i]
        cy += x[2 * i + 1]
    return cx / N, cy / N


# error_model="numpy": a division by r^2 = 0 (two bubbles on one spot) gives inf or NaN, which the
# minimisers treat as any non-finite energy, rather than raising; without the check on every
# division the kernel is faster (benchmarks/energy.py: 3S3L 120 ns a call against 128)
@njit(cache=True, error_model="numpy")
def energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, pull, g):
    """U(x) + (pull/2) sum_i |x_i - centroid|^2; writes its gradient into g, shape (2N,).

    The harmonic pull is a sampling aid only (it draws bubbles of a very short-ranged
    potential together); pull = 0 gives plain U and dU/dx.

    Works on r^2 only: with even integer exponents the pair loop needs no square root and no
    general pow().  With m, n passed as exponents.Exponent (Potential.tables() does), they are
    constants of the compiled kernel: the powers unroll (25 % faster than a loop over the
    exponent's bits) and A, B fold (otherwise two pow() calls per call).  sigma^2 and r_cut^2
    are squared per pair rather than kept in (2, 2) tables: two small arrays allocated per call
    cost as much as the 28 pairs of N = 8.  The loop is written out here, not in inlined
    helpers: each inlined function costs a first run (an empty numba cache) a tenth of a
    second or more, and every first run compiles this kernel.
    """
    mh, nh, even = even_halves(m, n)
    A, B = lj_coefficients(m, n)
    N = species.shape[0]
    mA = -m * A
    nB = n * B
    u = 0.0
    for k in range(2 * N):
        g[k] = 0.0
    for i in range(N):
        a = species[i]
        xi = x[2 * i]
        yi = x[2 * i + 1]
        # bubble i's gradient in registers: the same additions in the same order as
        # accumulating into g[2 i] (pairs j > i never write it)
        gx = g[2 * i]
        gy = g[2 * i + 1]
        for j in range(i + 1, N):
            b = species[j]
            dx = xi - x[2 * j]
            dy = yi - x[2 * j + 1]
            r2 = dx * dx + dy * dy
            rc = r_cut[a, b]
            # "not >=" rather than "<": a NaN distance counts as within the cutoff, so a NaN
            # coordinate makes U NaN instead of silently dropping its pairs
            if not r2 >= rc * rc:
                s = sigma[a, b]
                q2 = (s * s) / r2
                qm, qn = pair_powers(q2, m, n, mh, nh, even)
                e = eps[a, b]
                u += e * (A * qm - B * qn)
                f = e * (mA * qm + nB * qn) / r2  # (dV/dr) / r
                gx += f * dx
                gy += f * dy
                g[2 * j] -= f * dx
                g[2 * j + 1] -= f * dy
        g[2 * i] = gx
        g[2 * i + 1] = gy
    if pull == 0.0:
        return u
    return _add_pull(x, pull, u, g)


@njit(cache=True, inline="always")
def _add_pull(x, pull, u, g):
    """u + (pull/2) sum_i |x_i - centroid|^2, its gradient added into g."""
    N = x.shape[0] // 2
    cx, cy = centroid(x)
    for i in range(N):
        dx = x[2 * i] - cx
        dy = x[2 * i + 1] - cy
        u += 0.5 * pull * (dx * dx + dy * dy)
        g[2 * i] += pull * dx
        g[2 * i + 1] += pull * dy
    return u


@njit(cache=True, error_model="numpy")
def energy_gradient_pulled_two(xa, xb, species, sigma, eps, r_cut, m, n, pull, ga, gb):
    """energy_gradient_pulled of two configurations, xa and xb (2N,), at once: (U_a, U_b),
    gradients into ga, gb; the same bits as two calls, in about 0.6 of their time.

    Each configuration gets exactly energy_gradient_pulled's operations in its order (so the
    same bits); the two independent chains of additions interleave, which a single chain's
    latency leaves the processor room for.  The pair loop is written out here, not in an
    inlined helper, as in energy_gradient_pulled."""
    mh, nh, even = even_halves(m, n)
    A, B = lj_coefficients(m, n)
    N = species.shape[0]
    mA = -m * A
    nB = n * B
    ua = 0.0
    ub = 0.0
    for k in range(2 * N):
        ga[k] = 0.0
        gb[k] = 0.0
    for i in range(N):
        a = species[i]
        xia = xa[2 * i]
        yia = xa[2 * i + 1]
        xib = xb[2 * i]
        yib = xb[2 * i + 1]
        gxa = ga[2 * i]
        gya = ga[2 * i + 1]
        gxb = gb[2 * i]
        gyb = gb[2 * i + 1]
        for j in range(i + 1, N):
            b = species[j]
            rc = r_cut[a, b]
            c2 = rc * rc
            s = sigma[a, b]
            s2 = s * s
            e = eps[a, b]
            dxa = xia - xa[2 * j]
            dya = yia - xa[2 * j + 1]
            dxb = xib - xb[2 * j]
            dyb = yib - xb[2 * j + 1]
            r2a = dxa * dxa + dya * dya
            r2b = dxb * dxb + dyb * dyb
            if not r2a >= c2:          # NaN within: as energy_gradient_pulled
                q2 = s2 / r2a
                qm, qn = pair_powers(q2, m, n, mh, nh, even)
                ua += e * (A * qm - B * qn)
                f = e * (mA * qm + nB * qn) / r2a
                gxa += f * dxa
                gya += f * dya
                ga[2 * j] -= f * dxa
                ga[2 * j + 1] -= f * dya
            if not r2b >= c2:
                q2 = s2 / r2b
                qm, qn = pair_powers(q2, m, n, mh, nh, even)
                ub += e * (A * qm - B * qn)
                f = e * (mA * qm + nB * qn) / r2b
                gxb += f * dxb
                gyb += f * dyb
                gb[2 * j] -= f * dxb
                gb[2 * j + 1] -= f * dyb
        ga[2 * i] = gxa
        ga[2 * i + 1] = gya
        gb[2 * i] = gxb
        gb[2 * i + 1] = gyb
    if pull == 0.0:
        return ua, ub
    return _add_pull(xa, pull, ua, ga), _add_pull(xb, pull, ub, gb)


def gradient(x, species, sigma, eps, r_cut, m, n):
    """dU/dx as a new array, shape (2N,)."""
    g = np.empty_like(x)
    energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, g)
    return g
