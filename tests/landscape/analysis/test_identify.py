"""Naming a configuration by the catalogue's index, whatever its labelling, pose or units."""
import numpy as np
import pytest

from landscape.analysis.identify import identify, units_hint
from landscape.errors import InputError

ROTATION = np.array([[0.28, -0.96], [0.96, 0.28]])


def test_a_relabelled_rotated_shifted_cluster_is_found_at_its_index(catalog_12_6, rng):
    for c in catalog_12_6.entries[(3, 3)].clusters:
        perm = rng.permutation(c.species.size)
        moved = c.positions[perm] @ ROTATION.T + np.array([4.0, -2.0])
        r = identify(catalog_12_6, moved + rng.normal(0, 1e-3, moved.shape), c.species[perm])
        assert (r.kind, r.index, r.variant) == ("known", c.index, c.variant)
        assert r.delta_r_after < 1e-6 < r.delta_r_before
        assert r.energy == pytest.approx(c.energy, abs=1e-8)


def test_pieces_far_apart_are_fragmented(catalog_12_6):
    c = catalog_12_6.entries[(2, 2)].clusters[0]
    apart = c.positions.copy()
    apart[:2] += 40.0
    assert identify(catalog_12_6, apart, c.species).kind == "fragmented"


def test_a_composition_the_catalogue_lacks_is_refused(catalog_12_6):
    with pytest.raises(InputError, match="no composition"):
        identify(catalog_12_6, np.zeros((8, 2)) + np.arange(8)[:, None], np.zeros(8, dtype=np.int64))


def test_coordinates_in_other_units_get_a_hint(catalog_12_6):
    c = catalog_12_6.entries[(3, 3)].clusters[0]
    assert units_hint(c.positions, c.species, catalog_12_6.potential) == ""
    assert "--scale 0.5" in units_hint(2 * c.positions, c.species, catalog_12_6.potential)
