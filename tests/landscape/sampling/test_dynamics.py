"""The integrator: energy conservation without the thermostat, and the thermostat's temperature."""
import math

import numpy as np

from landscape.sampling.dynamics import langevin, seed_numba, total_energy
from landscape.potentials.pair import Potential


def cluster_state(potential, catalog, key=(3, 3)):
    c = catalog.entries[key].clusters[4]
    return c.positions.ravel().copy(), c.species.copy()


def test_energy_conserved_without_thermostat(catalog_12_6):
    # untruncated potential: the unshifted cutoff would add jumps of V(r_c) whenever a pair crosses it
    pot = Potential(12, 6, "jkr", cutoff=math.inf)
    x, species = cluster_state(pot, catalog_12_6)
    np.random.seed(1)
    v = np.random.normal(0, 0.3, x.shape)
    v -= v.reshape(-1, 2).mean(axis=0).repeat(1).reshape(1, 2).repeat(len(species), 0).ravel()
    args = (species, *pot.tables(), pot.diameters, 0.0, 0.0)
    e0 = total_energy(x, v, *args)
    energies = []
    for _ in range(20):
        langevin(x, v, *args, 0.0, 0.0, 500, 0.002, 0.0)   # gamma = 0: velocity Verlet
        energies.append(total_energy(x, v, *args))
    drift = np.max(np.abs(np.array(energies) - e0))
    assert drift < 1e-4 * abs(e0)


def test_thermostat_holds_target_temperature(catalog_12_6):
    pot = Potential(12, 6)
    x, species = cluster_state(pot, catalog_12_6)
    v = np.zeros_like(x)
    seed_numba(7)
    args = (species, *pot.tables(), pot.diameters, 6.0, 0.0)   # closed cell keeps any evaporated bubble near
    x += 3.0
    langevin(x, v, *args, 0.1, 0.0, 4000, 0.005, 1.0)       # equilibrate at T = 0.1
    measured = np.mean([langevin(x, v, *args, 0.1, 0.0, 4000, 0.005, 1.0) for _ in range(10)])
    # BAOAB samples the kinetic temperature exactly; 10 x 4000 correlated steps: a few percent of noise
    assert abs(measured - 0.1) < 0.01


def test_cooling_ramp_is_followed(catalog_12_6):
    """Kinetic temperature, averaged over 20 replicas equilibrated at T0 = 0.5 and over
    the first and the last tenth of a ramp from 0.5 to 0 at R = 0.1.  The kinetic
    energy relaxes at rate 2 gamma, so it trails the ramp by about R / (2 gamma) = 0.05:
    expected ~0.45 over the first tenth (target 0.475) and ~0.075 over the last
    (target 0.025); asserted 0.45 +- 0.07 and below 0.12."""
    pot = Potential(12, 6)
    steps = int(0.5 / (0.1 * 0.005))
    tenth = steps // 10
    start, end = [], []
    for replica in range(20):
        x, species = cluster_state(pot, catalog_12_6)
        rng = np.random.default_rng(replica)
        v = rng.normal(0, np.sqrt(0.5), x.shape)
        seed_numba(replica)
        args = (species, *pot.tables(), pot.diameters, 0.0, 0.0)
        langevin(x, v, *args, 0.5, 0.0, 2000, 0.005, 1.0)
        start.append(langevin(x, v, *args, 0.5, 0.1, tenth, 0.005, 1.0))
        t_mid = 0.5 - 0.1 * tenth * 0.005
        langevin(x, v, *args, t_mid, 0.1, steps - 2 * tenth, 0.005, 1.0)
        end.append(langevin(x, v, *args, 0.1 * tenth * 0.005, 0.1, tenth, 0.005, 1.0))
    assert abs(np.mean(start) - 0.45) < 0.07
    assert np.mean(end) < 0.12


def test_container_gradient_is_exact_and_moves_no_centre_of_mass():
    """The container about the centre of mass: zero inside, its gradient equals the finite difference of
    its energy, and its forces sum to zero (the centre of mass moves as a free particle)."""
    from landscape.sampling.dynamics import K_WALL, container_forces
    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 1.5, 12)
    g = np.zeros(12)
    assert container_forces(x, 100.0, K_WALL, g) == 0.0 and not g.any()
    u = container_forces(x, 1.0, K_WALL, g)
    assert u > 0 and abs(g[0::2].sum()) < 1e-9 and abs(g[1::2].sum()) < 1e-9
    h = 1e-6
    numeric = np.empty(12)
    for k in range(12):
        e = np.zeros(12)
        e[k] = h
        numeric[k] = (container_forces(x + e, 1.0, K_WALL, np.zeros(12))
                      - container_forces(x - e, 1.0, K_WALL, np.zeros(12))) / (2 * h)
    assert np.allclose(g, numeric, atol=1e-5 * np.abs(g).max())


def test_a_bound_cluster_in_its_container_conserves_energy(catalog_12_6):
    pot = Potential(12, 6, "jkr", cutoff=math.inf)
    x, species = cluster_state(pot, catalog_12_6)
    np.random.seed(2)
    v = np.random.normal(0, 0.5, x.shape)
    args = (species, *pot.tables(), pot.diameters, 0.0, 1.2)     # tight: the walls are felt
    e0 = total_energy(x, v, *args)
    energies = []
    for _ in range(20):
        langevin(x, v, *args, 0.0, 0.0, 500, 0.002, 0.0)
        energies.append(total_energy(x, v, *args))
    assert np.max(np.abs(np.array(energies) - e0)) < 1e-4 * abs(e0)
