"""Positions that realise a contact graph: the first step of `clusters certify`.

Given a graph on N bubbles, find x, shape (2N,) in sigma_LL, with every edge near its
target length and every non-edge at least `apart` long, by minimising

    F(x) = sum_edges (r_ij - target_ij)^2 + WEIGHT sum_non-edges max(0, apart_ij - r_ij)^2

with the species-pair tables target, apart (each (2, 2)).  F = 0 is reached only where the
graph can be drawn with every contact at its target; an overdetermined graph (more contacts
than 2N - 3) usually cannot, and the caller judges the result by its contact graph instead.
Gradient descent with Barzilai-Borwein steps, each bubble's displacement capped at
MAX_STEP: F is smooth and low-dimensional, and the caller relaxes the result with the
catalogue's minimiser anyway.
"""
from __future__ import annotations

import numpy as np
from numba import njit

WEIGHT = 10.0
MAX_STEP = 0.2


@njit(cache=True)
def _misfit(x, adjacency, species, target, apart, g):
    """F(x); writes dF/dx into g, shape (2N,)."""
    N = species.shape[0]
    f = 0.0
    for k in range(2 * N):
        g[k] = 0.0
    for i in range(N):
        for j in range(i + 1, N):
            dx = x[2 * i] - x[2 * j]
            dy = x[2 * i + 1] - x[2 * j + 1]
            r = np.sqrt(dx * dx + dy * dy) + 1e-300
            a = species[i]
            b = species[j]
            if adjacency[i, j]:
                e = r - target[a, b]
                f += e * e
                c = 2.0 * e / r
            else:
                e = apart[a, b] - r
                if e <= 0.0:
                    continue
                f += WEIGHT * e * e
                c = -2.0 * WEIGHT * e / r
            g[2 * i] += c * dx
            g[2 * i + 1] += c * dy
            g[2 * j] -= c * dx
            g[2 * j + 1] -= c * dy
    return f


@njit(cache=True)
def embed_graph(x0, adjacency, species, target, apart, max_iter):
    """Minimise F from x0, shape (2N,); adjacency (N, N) uint8, species (N,) int64, target and
    apart (2, 2).  Returns (x, F)."""
    D = x0.shape[0]
    N = D // 2
    x = x0.copy()
    g = np.empty(D)
    xn = np.empty(D)
    gn = np.empty(D)
    f = _misfit(x, adjacency, species, target, apart, g)
    alpha = 0.05
    for _ in range(max_iter):
        gmax = 0.0
        for k in range(D):
            gmax = max(gmax, abs(g[k]))
        if f < 1e-20 or gmax < 1e-12:
            break
        # cap the largest bubble displacement of the step
        biggest = 0.0
        for i in range(N):
            biggest = max(biggest, alpha * np.sqrt(g[2 * i] ** 2 + g[2 * i + 1] ** 2))
        step = alpha if biggest <= MAX_STEP else alpha * MAX_STEP / biggest
        for k in range(D):
            xn[k] = x[k] - step * g[k]
        fn = _misfit(xn, adjacency, species, target, apart, gn)
        sy = 0.0
        ss = 0.0
        for k in range(D):
            s = xn[k] - x[k]
            sy += s * (gn[k] - g[k])
            ss += s * s
        alpha = ss / sy if sy > 1e-300 else 0.05
        for k in range(D):
            x[k] = xn[k]
            g[k] = gn[k]
        f = fn
    return x, f


@njit(cache=True)
def embed_batch(x0s, adjacency, species, target, apart, max_iter):
    """embed_graph for each row of x0s, shape (K, 2N).  Returns (xs (K, 2N), F (K,))."""
    K = x0s.shape[0]
    xs = np.empty_like(x0s)
    fs = np.empty(K)
    for k in range(K):
        x, f = embed_graph(x0s[k], adjacency, species, target, apart, max_iter)
        for j in range(x.shape[0]):     # not xs[k] = x: a row copy compiles numba's shape-error path, seconds cold
            xs[k, j] = x[j]
        fs[k] = f
    return xs, fs


@njit(cache=True)
def _circle_point(ax, ay, ra, bx, by, rb, side):
    """A point at distance ra from a and rb from b, on the given side (+1 or -1) of a->b; where
    the two circles do not meet, the point of the line a-b that splits the shortfall."""
    ex = bx - ax
    ey = by - ay
    d = np.sqrt(ex * ex + ey * ey)
    if d < 1e-9:
        d = 1e-9
    ex /= d
    ey /= d
    along = (d * d + ra * ra - rb * rb) / (2.0 * d)
    h = np.sqrt(max(ra * ra - along * along, 0.0))
    return ax + along * ex - side * h * ey, ay + along * ey + side * h * ex


@njit(cache=True)
def built_starts(adjacency, species, target, uniforms, jitter):
    """Starts for the fit, shape (K, 2N), each built bubble by bubble along the graph: the next
    bubble is one with the most contacts already placed, put at one of the two points at the
    target distance from two of them (the flips of a rigid graph), or at an angle from its
    only placed contact.  Every choice is read from uniforms (K, N, 4) in [0, 1) (the first
    bubble, which of the best next ones, which two contacts or the angle, which side), so a
    numpy Generator fixes the result; jitter (K, 2N) is added (two flips can put two bubbles
    on one point, where the fit has no direction to part them)."""
    K = uniforms.shape[0]
    N = species.shape[0]
    out = np.empty((K, 2 * N))
    placed = np.zeros(N, dtype=np.bool_)
    links = np.zeros(N, dtype=np.int64)
    nbrs = np.zeros(N, dtype=np.int64)
    p = np.zeros((N, 2))
    for d in range(K):
        for i in range(N):
            placed[i] = False
            p[i, 0] = 0.0
            p[i, 1] = 0.0
        placed[min(int(uniforms[d, 0, 0] * N), N - 1)] = True
        for s in range(1, N):
            most = -1
            for i in range(N):
                links[i] = -1
                if not placed[i]:
                    links[i] = 0
                    for j in range(N):
                        if placed[j] and adjacency[i, j]:
                            links[i] += 1
                    most = max(most, links[i])
            ties = 0
            for i in range(N):
                if links[i] == most:
                    ties += 1
            pick = min(int(uniforms[d, s, 0] * ties), ties - 1)
            v = -1
            for i in range(N):
                if links[i] == most:
                    if pick == 0:
                        v = i
                        break
                    pick -= 1
            k = 0
            for j in range(N):
                if placed[j] and (adjacency[v, j] or most == 0):
                    nbrs[k] = j
                    k += 1
            if k == 1:
                u = nbrs[0]
                angle = 2.0 * np.pi * uniforms[d, s, 1]
                r = target[species[v], species[u]]
                p[v, 0] = p[u, 0] + r * np.cos(angle)
                p[v, 1] = p[u, 1] + r * np.sin(angle)
            else:
                first = min(int(uniforms[d, s, 1] * k), k - 1)
                second = min(int(uniforms[d, s, 2] * (k - 1)), k - 2)
                if second >= first:
                    second += 1
                u = nbrs[first]
                w = nbrs[second]
                side = 1.0 if uniforms[d, s, 3] < 0.5 else -1.0
                p[v, 0], p[v, 1] = _circle_point(p[u, 0], p[u, 1], target[species[v], species[u]],
                                                 p[w, 0], p[w, 1], target[species[v], species[w]], side)
            placed[v] = True
        for i in range(N):
            out[d, 2 * i] = p[i, 0] + jitter[d, 2 * i]
            out[d, 2 * i + 1] = p[i, 1] + jitter[d, 2 * i + 1]
    return out
