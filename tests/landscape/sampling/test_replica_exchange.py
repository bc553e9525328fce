"""Replica exchange for the equilibrium sampler: the ladder, the swap statistics, seeds and workers."""
import numpy as np
import pytest

from landscape.errors import InputError
from landscape.sampling.protocols import ladder
from landscape.sampling.run import run_protocol
from landscape.settings import EquilibriumSettings


def test_the_ladder_is_geometric_from_the_temperature_to_t_max():
    t = ladder(EquilibriumSettings(temperature=0.1, replicas=5, t_max=0.8))
    assert t[0] == pytest.approx(0.1) and t[-1] == pytest.approx(0.8)
    assert np.allclose(t[1:] / t[:-1], (0.8 / 0.1) ** 0.25)
    with pytest.raises(InputError, match="t_max"):
        EquilibriumSettings(temperature=0.3, replicas=4, t_max=0.2)


def test_replicas_swap_make_round_trips_and_do_not_depend_on_the_workers(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    options = {"temperature": 0.1, "replicas": 4, "t_max": 0.5, "chains": 2}
    one, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 200, 3, "a", options,
                        workers=1).values()
    two, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 200, 3, "a", options,
                        workers=2).values()
    assert np.array_equal(one.counts, two.counts)
    p = one.parameters
    assert len(p["ladder"]) == 4 and len(p["swap_acceptance"]) == 3
    assert all(0 < a <= 1 for a in p["swap_acceptance"]) and p["round_trips"] > 0
    assert one.classified == 200


def test_without_replicas_the_sampler_records_no_exchange(catalog_12_6):
    e = catalog_12_6.entries[(2, 2)]
    plain, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 100, 1, "p",
                          {"temperature": 0.2}).values()
    assert "swap_acceptance" not in plain.parameters and plain.parameters["replicas"] == 1


def _dimer_exact(potential, T, radius):
    """The 2S0L dimer in its container, exactly: the separation r has density r exp(-V(r)/T) (the centre
    of mass and the orientation integrate out), V = the pair energy + the container on both bubbles
    (each at r/2 from the centre of mass).  Returns P(r < r_cut) (a quench ends bound, not fragmented)
    and the configurational C = Var(V) / T^2."""
    from scipy.integrate import quad

    from landscape.potentials.energy import energy_gradient
    from landscape.sampling.dynamics import K_WALL
    sigma, eps, r_cut, m, n = potential.tables()
    s, rc = sigma[0, 0], r_cut[0, 0]

    def V(r):
        u = energy_gradient(np.array([0.0, 0.0, r, 0.0]), np.array([0, 0]), sigma, eps, r_cut, m, n, np.zeros(4))
        return u + (K_WALL * (r / 2 - radius) ** 2 if r / 2 > radius else 0.0)

    def moment(k, lo, hi, points):
        return quad(lambda r: r * V(r) ** k * np.exp(-(V(r) - V(s)) / T), lo, hi, points=points, limit=400)[0]

    parts = [(0.6 * s, rc, [s]), (rc, 2 * radius + 1.0, [2 * radius])]
    z = [moment(0, *p) for p in parts]
    u1 = sum(moment(1, *p) for p in parts) / sum(z)
    u2 = sum(moment(2, *p) for p in parts) / sum(z)
    return z[0] / sum(z), (u2 - u1**2) / T**2


def test_replica_exchange_samples_the_dimer_exactly(catalog_12_6):
    """A two-state system solvable by quadrature: the S-S dimer bound (r < r_cut) or apart in its container.
    At T = 0.2 it is bound 72 % of the time; the bottom replica of a ladder up to 0.6 (where it is apart
    about half the time) must give that fraction and the heat capacity of every rung."""
    from landscape.sampling.protocols import container_radius
    e = catalog_12_6.entries[(2, 0)]
    eq = {"temperature": 0.2, "replicas": 4, "t_max": 0.6}
    runs = 8000
    sample, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", runs, 11, "d",
                           eq).values()
    radius = container_radius(e, EquilibriumSettings().container_margin)
    exact, _ = _dimer_exact(catalog_12_6.potential, 0.2, radius)
    chains = np.array(sample.parameters["batch_counts"])              # (chains, batches, 1): bound quenches
    per_batch = runs / chains.shape[0] / chains.shape[1]
    bound_b = chains[..., 0].ravel() / per_batch
    bound, err = sample.classified / runs, bound_b.std(ddof=1) / np.sqrt(len(bound_b))
    assert sample.classified + sample.n_fragmented == runs
    assert abs(bound - exact) < 4 * err and err < 0.02
    for T, c, c_err in zip(sample.parameters["ladder"], sample.parameters["heat_capacity"],
                           sample.parameters["heat_capacity_stderr"]):
        assert abs(c - _dimer_exact(catalog_12_6.potential, T, radius)[1]) < 4 * c_err + 0.02 * c


@pytest.mark.parametrize("key", [(3, 2), (4, 1)])
def test_at_low_temperature_replica_exchange_gives_the_harmonic_occupations(catalog_12_6, key):
    """At T = 0.05 the wells are nearly harmonic: every cluster the harmonic superposition gives more than
    1 % must come out within 4 of the sample's own standard errors, and those errors must be small enough
    (< 0.06) for the comparison to mean something."""
    from landscape.thermodynamics.harmonic import occupation
    e = catalog_12_6.entries[key]
    sample, = run_protocol(e, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 2000, 1, "low",
                           {"temperature": 0.05, "replicas": 8, "t_max": 0.4}).values()
    harmonic = occupation(e, [0.05])[0]
    weighty = harmonic > 0.01
    assert np.all(sample.stderr[weighty] < 0.06)
    assert np.all(np.abs(sample.probability - harmonic)[weighty] < 4 * sample.stderr[weighty])
    assert all(b > 0 for b in sample.parameters["burn_in_rounds"])
