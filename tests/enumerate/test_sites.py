import numpy as np

from enumerate.sites import contact_sites, overlaps
from landscape.potentials.pair import Potential


def test_two_contact_sites_touch_both_bubbles_at_r_m():
    pot = Potential()
    species = np.array([0, 1])
    positions = np.array([[0.0, 0.0], [pot.r_min[0, 1], 0.0]])
    sites = contact_sites(positions, species, 1, pot.r_min, single_directions=0)
    assert sites.shape == (2, 2)
    for site in sites:
        assert np.isclose(np.hypot(*(site - positions[0])), pot.r_min[0, 1])
        assert np.isclose(np.hypot(*(site - positions[1])), pot.r_min[1, 1])
    assert sites[0, 1] < 0 < sites[1, 1]   # both sides


def test_single_contact_sites_and_overlap():
    pot = Potential()
    species = np.array([1, 1])
    positions = np.array([[0.0, 0.0], [pot.r_min[1, 1], 0.0]])
    sites = contact_sites(positions, species, 0, pot.r_min, single_directions=6)
    assert sites.shape == (2 + 12, 2)
    flags = overlaps(sites[2:], positions, species, 0, pot.r_min, 0.9)
    assert flags.shape == (12,)
    assert any(flags) and not all(flags)
