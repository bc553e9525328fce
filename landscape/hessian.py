"""Analytic Hessian of U, shape (2N, 2N).  Conventions as in energy.py.

Pair block: with e = (x_i - x_j)/r,
    K = V'' e e^T + (V'/r) (I - e e^T),   H_ii += K, H_jj += K, H_ij = H_ji = -K.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.energy import lj_coefficients, pair_terms


@njit(cache=True)
def hessian(x, species, sigma, eps, r_cut, m, n):
    A, B = lj_coefficients(m, n)
    N = species.shape[0]
    H = np.zeros((2 * N, 2 * N))
    for i in range(N):
        for j in range(i + 1, N):
            a, b = species[i], species[j]
            dx = x[2 * i] - x[2 * j]
            dy = x[2 * i + 1] - x[2 * j + 1]
            r = np.sqrt(dx * dx + dy * dy)
            if r >= r_cut[a, b]:
                continue
            _, dv, d2v = pair_terms(r, sigma[a, b], eps[a, b], m, n, A, B)
            ex, ey = dx / r, dy / r
            t = dv / r
            kxx = d2v * ex * ex + t * (1.0 - ex * ex)
            kyy = d2v * ey * ey + t * (1.0 - ey * ey)
            kxy = (d2v - t) * ex * ey
            for p, q, k in ((0, 0, kxx), (1, 1, kyy), (0, 1, kxy), (1, 0, kxy)):
                H[2 * i + p, 2 * i + q] += k
                H[2 * j + p, 2 * j + q] += k
                H[2 * i + p, 2 * j + q] -= k
                H[2 * j + p, 2 * i + q] -= k
    return H
