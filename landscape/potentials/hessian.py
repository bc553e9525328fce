"""Analytic Hessian of U, shape (2N, 2N).  Conventions as in energy.py.

Pair block: with e = (x_i - x_j)/r,
    K = V'' e e^T + (V'/r) (I - e e^T),   H_ii += K, H_jj += K, H_ij = H_ji = -K.

Like energy.py's pair loop it works on r^2 alone: with w = (V'' - V'/r) / r^2,
K = w d d^T + (V'/r) I for d = x_i - x_j, and V'/r, V'' are polynomials in
(sigma^2 / r^2) for even integer exponents, so a pair needs no square root and no
general pow().  The Hessian is built at every Newton iteration of every
minimisation (minimize.newton_polish), which is why it is written for speed.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.potentials.energy import even_halves, lj_coefficients, pair_powers


@njit(cache=True, error_model="numpy")   # as energy_gradient_pulled: no check on each division
def hessian(x, species, sigma, eps, r_cut, m, n):
    """d2U/dx dx at x, shape (2N,); returns (2N, 2N).  Exponents as exponents.Exponent make
    m, n constants of the compiled kernel, and the pair loop is written out rather than in an
    inlined helper, both as in energy.energy_gradient_pulled."""
    N = species.shape[0]
    H = np.empty((2 * N, 2 * N))
    for a in range(2 * N):      # not np.zeros: one implementation less to compile on a first run
        for b in range(2 * N):
            H[a, b] = 0.0
    mh, nh, even = even_halves(m, n)
    A, B = lj_coefficients(m, n)
    mA = -m * A
    nB = n * B
    mmA = m * (m + 1.0) * A
    nnB = n * (n + 1.0) * B
    for i in range(N):
        a = species[i]
        xi = x[2 * i]
        yi = x[2 * i + 1]
        hxx = 0.0
        hxy = 0.0
        hyy = 0.0
        for j in range(i + 1, N):
            b = species[j]
            dx = xi - x[2 * j]
            dy = yi - x[2 * j + 1]
            r2 = dx * dx + dy * dy
            rc = r_cut[a, b]
            if r2 >= rc * rc:            # NaN within, as in energy_gradient_pulled
                continue
            s = sigma[a, b]
            q2 = (s * s) / r2
            qm, qn = pair_powers(q2, m, n, mh, nh, even)
            e = eps[a, b] / r2
            t = e * (mA * qm + nB * qn)          # V'/r
            w = (e * (mmA * qm - nnB * qn) - t) / r2
            kxx = w * dx * dx + t
            kyy = w * dy * dy + t
            kxy = w * dx * dy
            hxx += kxx
            hxy += kxy
            hyy += kyy
            H[2 * j, 2 * j] += kxx
            H[2 * j, 2 * j + 1] += kxy
            H[2 * j + 1, 2 * j] += kxy
            H[2 * j + 1, 2 * j + 1] += kyy
            H[2 * i, 2 * j] = -kxx
            H[2 * i, 2 * j + 1] = -kxy
            H[2 * i + 1, 2 * j] = -kxy
            H[2 * i + 1, 2 * j + 1] = -kyy
            H[2 * j, 2 * i] = -kxx
            H[2 * j, 2 * i + 1] = -kxy
            H[2 * j + 1, 2 * i] = -kxy
            H[2 * j + 1, 2 * i + 1] = -kyy
        H[2 * i, 2 * i] += hxx
        H[2 * i, 2 * i + 1] += hxy
        H[2 * i + 1, 2 * i] += hxy
        H[2 * i + 1, 2 * i + 1] += hyy
    return H
