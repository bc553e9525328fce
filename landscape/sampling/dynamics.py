"""Langevin dynamics with a linear cooling ramp: the paper's formation protocols.

Integrator: BAOAB splitting of underdamped Langevin dynamics (Leimkuhler and
Matthews 2013): half kick, half drift, exact Ornstein-Uhlenbeck velocity
update at the current target temperature, half drift, half kick.  Chosen
because the thermostat acts on every bubble independently (no global
rescaling that would couple separate fragments), samples the target
temperature exactly in the harmonic limit, and with friction 0 it is plain
velocity Verlet.  Friction `gamma` (default 1, in 1/time units) and time step
`dt` (default 0.005 sigma_LL sqrt(m/eps_LL); (30,50) contacts oscillate with
period ~0.15) are options recorded with every sample.

Target temperature: T(t) = max(T0 - R t, 0); a run ends when T reaches 0
(T0 / R time units), followed by the tight minimisation of minimize.py.

Boundaries: open (nothing); closed: a square cell [0, side]^2 whose walls
push a bubble back harmonically, V_wall = (k_wall / 2) (sigma_i/2 - h)^2 for a
bubble centre at distance h < sigma_i/2 from a wall (k_wall = 100 eps_LL/sigma_LL^2);
or a container: a circle of radius R around the cluster's own centre of mass,
V = (k_wall / 2) sum_i max(0, |r_i - r_com| - R)^2.  The container depends on
the internal coordinates only, so a cluster that fits in it moves, turns and
vibrates exactly as a free one (what harmonic superposition and HTST describe),
while an evaporated bubble is brought back.  A fixed cell instead confines the
cluster's translations by an amount that depends on its shape.
Walls and container are switched off for the final minimisation.

Random numbers: numba's generator, reseeded at the start of every run with
that run's own seed, so a run's outcome depends on its seed alone.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from landscape.potentials.energy import centroid, energy_gradient

K_WALL = 100.0


@njit(cache=True)
def seed_numba(seed):
    """Seed numba's own generator (np.random.seed from Python does not reach it)."""
    np.random.seed(seed)


@njit(cache=True)
def wall_forces(x, species, diameters, side, k_wall, g):
    """Add the gradient of the harmonic walls of the cell [0, side]^2 into g; returns their energy."""
    u = 0.0
    for i in range(species.shape[0]):
        radius = 0.5 * diameters[species[i]]
        for c in range(2):
            q = x[2 * i + c]
            if q < radius:
                u += 0.5 * k_wall * (radius - q) ** 2
                g[2 * i + c] -= k_wall * (radius - q)
            elif q > side - radius:
                u += 0.5 * k_wall * (q - side + radius) ** 2
                g[2 * i + c] += k_wall * (q - side + radius)
    return u


@njit(cache=True)
def container_forces(x, radius, k_wall, g):
    """Add the gradient of the container (a circle of `radius` about the centre of mass, sigma_LL)
    into g; returns its energy.  d|r_i - r_com|/dr_j = u_i (delta_ij - 1/N), so the forces sum to zero."""
    N = x.shape[0] // 2
    cx, cy = centroid(x)
    u = 0.0
    sx = 0.0
    sy = 0.0
    for i in range(N):
        dx = x[2 * i] - cx
        dy = x[2 * i + 1] - cy
        d = np.sqrt(dx * dx + dy * dy)
        if d > radius:
            u += 0.5 * k_wall * (d - radius) ** 2
            fx = k_wall * (d - radius) * dx / d
            fy = k_wall * (d - radius) * dy / d
            g[2 * i] += fx
            g[2 * i + 1] += fy
            sx += fx
            sy += fy
    for j in range(N):
        g[2 * j] -= sx / N
        g[2 * j + 1] -= sy / N
    return u


@njit(cache=True)
def _forces(x, species, sigma, eps, r_cut, m, n, diameters, side, radius, g):
    u = energy_gradient(x, species, sigma, eps, r_cut, m, n, g)
    if side > 0.0:
        u += wall_forces(x, species, diameters, side, K_WALL, g)
    if radius > 0.0:
        u += container_forces(x, radius, K_WALL, g)
    return u


@njit(cache=True)
def langevin(x, v, species, sigma, eps, r_cut, m, n, diameters, side, radius, t0, rate, n_steps, dt, gamma):
    """BAOAB steps in place on x, v (each (2N,)); target T(t) = max(t0 - rate t, 0).
    side > 0 switches the closed cell on, radius > 0 the container about the centre of mass.
    Returns the mean kinetic temperature sum(v^2) / (2N) over the steps (mass 1)."""
    D = x.shape[0]
    g = np.empty(D)
    _forces(x, species, sigma, eps, r_cut, m, n, diameters, side, radius, g)
    c1 = np.exp(-gamma * dt)
    c2 = np.sqrt(1.0 - c1 * c1)
    kinetic = 0.0
    for step in range(n_steps):
        T = t0 - rate * (step + 0.5) * dt
        if T < 0.0:
            T = 0.0
        for k in range(D):
            v[k] -= 0.5 * dt * g[k]
            x[k] += 0.5 * dt * v[k]
        s = c2 * np.sqrt(T)
        for k in range(D):
            v[k] = c1 * v[k] + s * np.random.standard_normal()
            x[k] += 0.5 * dt * v[k]
        _forces(x, species, sigma, eps, r_cut, m, n, diameters, side, radius, g)
        ksum = 0.0
        for k in range(D):
            v[k] -= 0.5 * dt * g[k]
            ksum += v[k] * v[k]
        kinetic += ksum / D
    return kinetic / max(n_steps, 1)


@njit(cache=True)
def total_energy(x, v, species, sigma, eps, r_cut, m, n, diameters, side, radius):
    g = np.empty(x.shape[0])
    return _forces(x, species, sigma, eps, r_cut, m, n, diameters, side, radius, g) + 0.5 * np.sum(v * v)


@njit(cache=True)
def random_placement(species, diameters, sigma, side, x, count, tries):
    """Place bubble `count` uniformly in [r, side - r]^2 at least sigma_ij from bubbles 0..count-1.
    Returns False if `tries` attempts fail."""
    radius = 0.5 * diameters[species[count]]
    for _ in range(tries):
        px = radius + (side - 2 * radius) * np.random.random()
        py = radius + (side - 2 * radius) * np.random.random()
        ok = True
        for j in range(count):
            dx = px - x[2 * j]
            dy = py - x[2 * j + 1]
            if dx * dx + dy * dy < sigma[species[count], species[j]] ** 2:
                ok = False
                break
        if ok:
            x[2 * count] = px
            x[2 * count + 1] = py
            return True
    return False


@njit(cache=True)
def cooling_runs(seeds, species, sigma, eps, r_cut, m, n, diameters, side, closed, t0, rate, dt, gamma):
    """Protocol 1 for one seed each: random non-overlapping positions in the cell,
    Gaussian velocities at t0, cooled to 0 at `rate`.  Returns final x, shape (M, 2N)
    (ok[k] False if the bubbles could not be placed)."""
    M = seeds.shape[0]
    N = species.shape[0]
    out = np.empty((M, 2 * N))
    ok = np.ones(M, dtype=np.bool_)
    n_steps = int(np.ceil(t0 / (rate * dt)))
    for k in range(M):
        np.random.seed(seeds[k])
        x = np.zeros(2 * N)
        out[k] = 0.0
        for i in range(N):
            if not random_placement(species, diameters, sigma, side, x, i, 10000):
                ok[k] = False
                break
        if not ok[k]:
            continue
        v = np.sqrt(t0) * np.random.standard_normal(2 * N)
        langevin(x, v, species, sigma, eps, r_cut, m, n, diameters, side if closed else 0.0,
                 0.0, t0, rate, n_steps, dt, gamma)
        out[k] = x
    return out, ok


@njit(cache=True)
def insertion_runs(seeds, orders, sigma, eps, r_cut, m, n, diameters, side, t0, rate, dt, gamma):
    """Protocol 2: bubbles inserted one at a time in order orders[k] (species of each
    insertion, shape (M, N)) at random non-overlapping positions in the closed cell,
    each with kinetic energy t0 (speed sqrt(2 t0), random direction), every insertion
    followed by cooling from t0 to 0 at `rate`.  Returns final x with the bubbles
    reordered S first (the catalogue's species order), shape (M, 2N), and ok flags."""
    M = seeds.shape[0]
    N = orders.shape[1]
    out = np.empty((M, 2 * N))
    ok = np.ones(M, dtype=np.bool_)
    n_steps = int(np.ceil(t0 / (rate * dt)))
    for k in range(M):
        np.random.seed(seeds[k])
        species = orders[k].copy()
        x = np.zeros(2 * N)
        v = np.zeros(2 * N)
        out[k] = 0.0
        for count in range(N):
            if not random_placement(species, diameters, sigma, side, x, count, 10000):
                ok[k] = False
                break
            phi = 2.0 * np.pi * np.random.random()
            speed = np.sqrt(2.0 * t0)
            v[2 * count] = speed * np.cos(phi)
            v[2 * count + 1] = speed * np.sin(phi)
            a = count + 1
            langevin(x[:2 * a], v[:2 * a], species[:a], sigma, eps, r_cut, m, n, diameters, side,
                     0.0, t0, rate, n_steps, dt, gamma)
        if not ok[k]:
            continue
        # reorder to S first (stable), as the catalogue's species arrays are
        j = 0
        for s in range(2):
            for i in range(N):
                if species[i] == s:
                    out[k, 2 * j] = x[2 * i]
                    out[k, 2 * j + 1] = x[2 * i + 1]
                    j += 1
    return out, ok


@njit(cache=True)
def insertion_steps(seeds, x0, species, piece, new_species, sigma, eps, r_cut, m, n, diameters, r_contact, side,
                    t0, rate, dt, gamma):
    """One step of protocol 2 from given pieces, once per seed: the pieces (in run k, bubble i
    is at x0[k, 2i:2i+2] (x0 shape (M, 2n)), has species[i] and belongs to piece[i], 0..Q-1,
    each piece in its own frame) each
    turned by a random angle and put at rest at a uniformly random place in the closed cell
    where all its bubbles are inside and none is in contact (r < r_contact) with another
    piece's; one
    bubble of species new_species inserted at a random non-overlapping position with kinetic
    energy t0 in a random direction; all cooled from t0 to 0 at `rate`, as every insertion of
    insertion_runs.  piece all -1: the bubbles are not placed but start where x0 has them, in
    the cell's coordinates.  Returns x (M, 2(n+1)), the new bubble last, and ok (M,) (False:
    no placement was found in 10,000 tries)."""
    M = seeds.shape[0]
    a = species.shape[0] + 1
    Q = 0
    for i in range(a - 1):
        Q = max(Q, piece[i] + 1)
    sp = np.empty(a, dtype=np.int64)
    sp[:a - 1] = species
    sp[a - 1] = new_species
    out = np.zeros((M, 2 * a))
    ok = np.ones(M, dtype=np.bool_)
    n_steps = int(np.ceil(t0 / (rate * dt)))
    x = np.zeros(2 * a)
    for k in range(M):
        np.random.seed(seeds[k])
        x[:] = 0.0
        if a > 1 and piece[0] < 0:          # the bubbles stay where x0 has them (cell coordinates)
            x[:2 * (a - 1)] = x0[k]
        for q in range(Q):
            cx, cy, count = 0.0, 0.0, 0
            for i in range(a - 1):
                if piece[i] == q:
                    cx += x0[k, 2 * i]
                    cy += x0[k, 2 * i + 1]
                    count += 1
            cx /= count
            cy /= count
            placed = False
            for _ in range(10000):
                theta = 2.0 * np.pi * np.random.random()
                c, s_ = np.cos(theta), np.sin(theta)
                lo_x, hi_x, lo_y, hi_y = np.inf, -np.inf, np.inf, -np.inf
                for i in range(a - 1):
                    if piece[i] == q:
                        dx, dy = x0[k, 2 * i] - cx, x0[k, 2 * i + 1] - cy
                        x[2 * i] = c * dx - s_ * dy
                        x[2 * i + 1] = s_ * dx + c * dy
                        r = 0.5 * diameters[sp[i]]
                        lo_x, hi_x = min(lo_x, x[2 * i] - r), max(hi_x, x[2 * i] + r)
                        lo_y, hi_y = min(lo_y, x[2 * i + 1] - r), max(hi_y, x[2 * i + 1] + r)
                if hi_x - lo_x > side or hi_y - lo_y > side:
                    continue          # does not fit at this angle
                ox = -lo_x + (side - (hi_x - lo_x)) * np.random.random()
                oy = -lo_y + (side - (hi_y - lo_y)) * np.random.random()
                clear = True
                for i in range(a - 1):
                    if piece[i] == q:
                        x[2 * i] += ox
                        x[2 * i + 1] += oy
                for i in range(a - 1):
                    if piece[i] != q:
                        continue
                    for j in range(a - 1):
                        if piece[j] < q:
                            dx, dy = x[2 * i] - x[2 * j], x[2 * i + 1] - x[2 * j + 1]
                            if dx * dx + dy * dy < r_contact[sp[i], sp[j]] ** 2:
                                clear = False
                if clear:
                    placed = True
                    break
            if not placed:
                ok[k] = False
                break
        if not ok[k] or not random_placement(sp, diameters, sigma, side, x, a - 1, 10000):
            ok[k] = False
            continue
        v = np.zeros(2 * a)
        phi = 2.0 * np.pi * np.random.random()
        v[2 * a - 2] = np.sqrt(2.0 * t0) * np.cos(phi)
        v[2 * a - 1] = np.sqrt(2.0 * t0) * np.sin(phi)
        langevin(x, v, sp, sigma, eps, r_cut, m, n, diameters, side, 0.0, t0, rate, n_steps, dt, gamma)
        out[k] = x
    return out, ok


@njit(cache=True)
def equilibrium_snapshots(seed, x0, species, sigma, eps, r_cut, m, n, diameters, radius, T, burn_in, interval,
                          count, dt, gamma):
    """Constant-temperature BAOAB in the container of `radius` from x0 (2N,): `burn_in` steps,
    then `count` snapshots `interval` steps apart.  Returns snapshots (count, 2N)."""
    seed_numba(seed)
    D = x0.shape[0]
    x = x0.copy()
    v = np.sqrt(T) * np.random.standard_normal(D)
    langevin(x, v, species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, T, 0.0, burn_in, dt, gamma)
    out = np.empty((count, D))
    for k in range(count):
        langevin(x, v, species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, T, 0.0, interval, dt, gamma)
        out[k] = x
    return out


@njit(cache=True)
def _exchange_round(k, X, V, walker, accepted, attempted, species, sigma, eps, r_cut, m, n, diameters, radius,
                    temps, interval, dt, gamma, g):
    """One round of replica exchange: `interval` BAOAB steps of every replica, then swap attempts
    between neighbours (even pairs in even rounds, odd pairs in odd rounds)."""
    R, D = X.shape
    for r in range(R):
        langevin(X[r], V[r], species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, temps[r], 0.0, interval,
                 dt, gamma)
    for r in range(k % 2, R - 1, 2):
        ui = _forces(X[r], species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, g)
        uj = _forces(X[r + 1], species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, g)
        delta = (1.0 / temps[r] - 1.0 / temps[r + 1]) * (ui - uj)
        attempted[r] += 1.0
        if delta >= 0.0 or np.random.random() < np.exp(delta):
            accepted[r] += 1.0
            for d in range(D):
                xa = X[r, d]
                X[r, d] = X[r + 1, d]
                X[r + 1, d] = xa
                va = V[r, d]
                V[r, d] = V[r + 1, d] * np.sqrt(temps[r] / temps[r + 1])
                V[r + 1, d] = va * np.sqrt(temps[r + 1] / temps[r])
            w = walker[r]
            walker[r] = walker[r + 1]
            walker[r + 1] = w


@njit(cache=True)
def replica_exchange_snapshots(seed, x0, species, sigma, eps, r_cut, m, n, diameters, radius, temps, burn_in,
                               interval, count, dt, gamma, max_burn_rounds):
    """Replica exchange (parallel tempering) in the container of `radius`: one BAOAB walker per temperature
    of the ladder `temps` (R,), ascending, all from x0 (2N,); every `interval` steps neighbours
    (even pairs, then odd pairs, in turn) swap configurations with probability
    min(1, exp[(1/T_r - 1/T_r+1)(U_r - U_r+1)]), velocities rescaled to the new temperature.

    Burn-in: at least `burn_in` steps and until every walker has been at the top of the ladder
    (so no configuration remembers the start), at most max_burn_rounds rounds.  Then `count`
    rounds, each giving a snapshot of the lowest temperature.  Returns (snapshots (count, 2N),
    accepted (R-1,), attempted (R-1,), round trips while sampling (a walker from the lowest
    temperature to the highest and back), <U> (R,) and <U^2> (R,) of each temperature over the
    sampling rounds (eps_LL, eps_LL^2), the burn-in rounds used (-1: max_burn_rounds reached first))."""
    seed_numba(seed)
    R, D = temps.shape[0], x0.shape[0]
    X = np.empty((R, D))
    V = np.empty((R, D))
    for r in range(R):
        X[r] = x0
        V[r] = np.sqrt(temps[r]) * np.random.standard_normal(D)
    walker = np.arange(R)
    accepted = np.zeros(R - 1)
    attempted = np.zeros(R - 1)
    g = np.empty(D)
    topped = np.zeros(R, dtype=np.int64)
    topped[walker[R - 1]] = 1
    burn_rounds = -1
    k = 0
    while k < max_burn_rounds:
        _exchange_round(k, X, V, walker, accepted, attempted, species, sigma, eps, r_cut, m, n, diameters, radius,
                        temps, interval, dt, gamma, g)
        k += 1
        topped[walker[R - 1]] = 1
        if k * interval >= burn_in and topped.sum() == R:
            burn_rounds = k
            break
    accepted[:] = 0.0
    attempted[:] = 0.0
    # 1: reached the top since it was last at the bottom; a trip counts when such a walker is back at the bottom
    reached_top = np.zeros(R, dtype=np.int64)
    seen_bottom = np.zeros(R, dtype=np.int64)
    trips = 0
    out = np.empty((count, D))
    u_sum = np.zeros(R)
    u2_sum = np.zeros(R)
    for j in range(count):
        _exchange_round(k + j, X, V, walker, accepted, attempted, species, sigma, eps, r_cut, m, n, diameters,
                        radius, temps, interval, dt, gamma, g)
        bottom, top = walker[0], walker[R - 1]
        if reached_top[bottom] == 1 and seen_bottom[bottom] == 1:
            trips += 1
        seen_bottom[bottom] = 1
        reached_top[bottom] = 0
        if seen_bottom[top] == 1:
            reached_top[top] = 1
        out[j] = X[0]
        for r in range(R):
            u = _forces(X[r], species, sigma, eps, r_cut, m, n, diameters, 0.0, radius, g)
            u_sum[r] += u
            u2_sum[r] += u * u
    return out, accepted, attempted, trips, u_sum / max(count, 1), u2_sum / max(count, 1), burn_rounds
