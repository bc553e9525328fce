"""Single-ended search for index-1 saddles (transition states): numba kernels.

Eigenvector following by partitioned rational-function optimisation (P-RFO;
Baker 1986, Wales, *Energy Landscapes* 2003, sec. 6.2), on the analytic
Hessian with the three rigid-body modes (two translations, the rotation about
the centroid) shifted out of the spectrum.  In the Hessian's eigenbasis, with
F_i = v_i.g and b_i the eigenvalues, the followed mode k steps uphill and all
others downhill:

    h_k = 2 F_k / (-b_k + sqrt(b_k^2 + 4 F_k^2))      (Newton's -F_k/b_k once b_k < 0)
    h_i = -2 F_i / ( b_i + sqrt(b_i^2 + 4 F_i^2))     (Newton's -F_i/b_i once b_i > 0)

The followed mode is the one that overlaps most with the previous step's
(mode tracking).  Every step is scaled so that no bubble moves more than the
trust radius, which grows after steps that keep the followed eigenvalue's
sign and shrinks otherwise.  Once the followed eigenvalue is negative and
max|grad| < 1e-6, Newton steps on all non-rigid modes converge to max|grad| <
gtol.  Conventions as in landscape.potentials.energy.  Whether the point found is a transition
state (exactly one negative eigenvalue, three zero modes) is judged by
landscape.transitions.search, not here.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.potentials.energy import centroid, energy_gradient_pulled
from landscape.potentials.hessian import hessian
from landscape.optimisation.lapack import symmetric_eigen
from landscape.optimisation.minimize import max_abs, biggest_step

CONVERGED, MAX_ITERATIONS, LOST = 0, 1, 2


@njit(cache=True)
def rigid_modes(x):
    """Orthonormal basis of the two translations and the rotation at x, shape (3, 2N)."""
    D = x.shape[0]
    N = D // 2
    R = np.zeros((3, D))
    cx, cy = centroid(x)
    norm = 0.0
    for i in range(N):
        R[0, 2 * i] = 1.0 / np.sqrt(N)
        R[1, 2 * i + 1] = 1.0 / np.sqrt(N)
        R[2, 2 * i] = -(x[2 * i + 1] - cy)
        R[2, 2 * i + 1] = x[2 * i] - cx
        norm += R[2, 2 * i] ** 2 + R[2, 2 * i + 1] ** 2
    if norm > 0.0:
        for k in range(D):
            R[2, k] /= np.sqrt(norm)
    return R


@njit(cache=True)
def projected_modes(x, species, sigma, eps, r_cut, m, n):
    """(eigenvalues (2N-3,), eigenvectors (2N, 2N-3) as columns) of the Hessian at x with the
    rigid-body modes left out, ascending."""
    H = hessian(x, species, sigma, eps, r_cut, m, n)
    D = x.shape[0]
    R = rigid_modes(x)
    P = np.eye(D) - R.T @ R
    shift = 0.0
    for k in range(D):
        shift += abs(H[k, k])
    shift = 10.0 * shift + 1.0
    Hp = P @ H @ P + shift * (R.T @ R)   # rigid modes moved to the top of the spectrum
    w, V = symmetric_eigen(Hp)
    return w[:D - 3].copy(), V[:, :D - 3].copy()


@njit(cache=True)
def _cap(h, trust):
    big = biggest_step(h)
    if big > trust:
        h *= trust / big
    return h


@njit(cache=True)
def dissociated(x, species, sigma, limit):
    """True if some bubble's nearest neighbour is farther than limit * r_m of that pair: the
    search has wandered off the cluster onto the flat land of a separated bubble."""
    N = species.shape[0]
    rm = 2.0 ** (1.0 / 6.0)
    for i in range(N):
        nearest = np.inf
        for j in range(N):
            if j != i:
                d = np.sqrt((x[2 * i] - x[2 * j]) ** 2 + (x[2 * i + 1] - x[2 * j + 1]) ** 2)
                d /= rm * sigma[species[i], species[j]]
                if d < nearest:
                    nearest = d
        if nearest > limit:
            return True
    return False


@njit(cache=True)
def _uphill(F, b, trust):
    """2F / (-b + sqrt(b^2 + 4F^2)) in a form without cancellation; +trust at F = 0."""
    s = np.sqrt(b * b + 4.0 * F * F)
    if b > 0.0:
        if F == 0.0:
            return trust
        return (b + s) / (2.0 * F)
    return 2.0 * F / (s - b) if s - b > 0.0 else 0.0


@njit(cache=True)
def _downhill(F, b, trust):
    """-2F / (b + sqrt(b^2 + 4F^2)) in a form without cancellation."""
    s = np.sqrt(b * b + 4.0 * F * F)
    if b < 0.0:
        if F == 0.0:
            return 0.0
        return -(s - b) / (2.0 * F)
    return -2.0 * F / (b + s) if b + s > 0.0 else 0.0


@njit(cache=True)
def follow_mode(x0, direction, species, sigma, eps, r_cut, m, n, gtol, max_iter, trust0, trust_max):
    """P-RFO from x0 (2N,) uphill along the mode that overlaps most with `direction` (2N,;
    its sign picks the way), to a stationary point with max|grad| < gtol.
    Returns (x, U, max|grad|, iterations, status)."""
    D = x0.shape[0]
    x = x0.copy()
    g = np.empty(D)
    previous = direction / np.sqrt(np.sum(direction * direction))
    trust = trust0
    last_sign = 0.0
    u = energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, g)
    gmax = max_abs(g)
    for it in range(max_iter):
        w, V = projected_modes(x, species, sigma, eps, r_cut, m, n)
        overlaps = np.abs(V.T @ previous)
        k = int(np.argmax(overlaps))
        v = V[:, k].copy()
        if np.sum(v * previous) < 0.0:
            v = -v
        F = V.T @ g
        newton = w[k] < 0.0 and gmax < 1e-6
        # element loops rather than array expressions (h += c * V[:, i]): the same operations,
        # without compiling numba's broadcasting checks and their messages on a first run
        h = np.zeros(D)
        for i in range(D - 3):
            b = w[i]
            if newton:
                if not abs(b) > 1e-10 * abs(w[-1]):
                    continue
                c = -(F[i] / b)
            elif i == k:
                c = _uphill(F[i], b, trust)
            else:
                c = _downhill(F[i], b, trust)
            for j in range(D):
                h[j] += c * V[j, i]
        h = _cap(h, trust)
        for j in range(D):
            x[j] += h[j]
        u = energy_gradient_pulled(x, species, sigma, eps, r_cut, m, n, 0.0, g)
        gmax = max_abs(g)
        if not np.isfinite(u) or not gmax < 1e6 or dissociated(x, species, sigma, 1.8):
            return x, u, gmax, it + 1, LOST
        if gmax < gtol:
            return x, u, gmax, it + 1, CONVERGED
        sign = 1.0 if w[k] < 0.0 else -1.0
        if sign == last_sign:
            trust = min(trust * 1.2, trust_max)
        elif last_sign != 0.0:
            trust = max(trust * 0.5, 1e-4)
        last_sign = sign
        previous = v
    return x, u, gmax, max_iter, MAX_ITERATIONS


@njit(cache=True)
def nudged_elastic_band(path, species, sigma, eps, r_cut, m, n, k_spring, iterations, step, max_move):
    """Climbing-image nudged elastic band: path (M, 2N) with fixed ends, relaxed in place by capped
    steepest descent on the NEB force (true force perpendicular to the tangent plus the spring
    force along it; the highest image climbs: its force along the tangent is reversed); no
    bubble of an image moves more than max_move per iteration.
    Returns the index of the highest interior image."""
    M, D = path.shape
    g = np.empty(D)
    energies = np.empty(M)
    forces = np.zeros((M, D))
    top = 1
    for it in range(iterations):
        for a in range(M):
            energies[a] = energy_gradient_pulled(path[a], species, sigma, eps, r_cut, m, n, 0.0, g)
            for j in range(D):      # element loops, not forces[a] = -g: a row assignment compiles
                forces[a, j] = -g[j]    # numba's shape-error message, seconds on a first run
        top = 1
        for a in range(2, M - 1):
            if energies[a] > energies[top]:
                top = a
        for a in range(1, M - 1):
            # upwind tangent (Henkelman-Jonsson) towards the higher neighbour
            if energies[a + 1] > energies[a - 1]:
                t = path[a + 1] - path[a]
            else:
                t = path[a] - path[a - 1]
            norm = np.sqrt(np.sum(t * t))
            if norm == 0.0:
                continue
            t /= norm
            f = forces[a]
            along = np.sum(f * t)
            if a == top and it > iterations // 4:
                f = f - 2.0 * along * t
            else:
                spring = k_spring * (np.sqrt(np.sum((path[a + 1] - path[a]) ** 2))
                                     - np.sqrt(np.sum((path[a] - path[a - 1]) ** 2)))
                f = f - along * t + spring * t
            h = step * f
            big = biggest_step(h)
            if big > max_move:
                h *= max_move / big
            for j in range(D):
                path[a, j] += h[j]
    return top
