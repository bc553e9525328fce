"""The integrator: energy conservation without the thermostat, and the thermostat's temperature."""
import math

import numpy as np

from landscape.dynamics import langevin, total_energy
from landscape.potential import Potential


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
    args = (species, *pot.tables(), pot.diameters, 0.0)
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
    np.random.seed(7)
    args = (species, *pot.tables(), pot.diameters, 6.0)   # closed cell keeps any evaporated bubble near
    x += 3.0
    langevin(x, v, *args, 0.1, 0.0, 4000, 0.005, 1.0)       # equilibrate at T = 0.1
    measured = np.mean([langevin(x, v, *args, 0.1, 0.0, 4000, 0.005, 1.0) for _ in range(10)])
    # BAOAB samples the kinetic temperature exactly; 10 x 4000 correlated steps: a few percent of noise
    assert abs(measured - 0.1) < 0.01


def test_cooling_ramp_ends_cold(catalog_12_6):
    pot = Potential(12, 6)
    x, species = cluster_state(pot, catalog_12_6)
    np.random.seed(3)
    v = np.random.normal(0, 0.5, x.shape)
    args = (species, *pot.tables(), pot.diameters, 0.0)
    langevin(x, v, *args, 0.5, 0.1, int(0.5 / (0.1 * 0.005)), 0.005, 1.0)
    # kinetic energy relaxes at rate 2 gamma, so it trails a ramp of rate R by about
    # R / (2 gamma) = 0.05: from T0 = 0.5 the run must end at least that cold
    assert np.mean(v**2) < 0.06
