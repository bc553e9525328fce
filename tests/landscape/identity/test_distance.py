import itertools

import numpy as np
import pytest

from landscape.storage.coordinates import read_coordinates
from landscape.identity.distance import align, delta_r
from landscape.errors import InputError


def moved_copy(c, rng, mirror):
    theta = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    p = c.positions @ R.T + rng.normal(0, 5, 2)
    if mirror:
        p[:, 1] *= -1
    perm = rng.permutation(c.n)
    return p[perm], c.species[perm]


@pytest.mark.parametrize("mirror", [False, True])
def test_zero_for_moved_mirrored_relabelled_copy(catalog_12_6, rng, mirror):
    for c in catalog_12_6.entries[(3, 3)].clusters[:8]:
        p, s = moved_copy(c, rng, mirror)
        assert delta_r(c.positions, c.species, p, s) < 1e-9


def test_symmetric_and_triangle_inequality(catalog_12_6):
    clusters = catalog_12_6.entries[(2, 4)].clusters[:7]
    d = np.array([[delta_r(a.positions, a.species, b.positions, b.species) for b in clusters] for a in clusters])
    assert np.allclose(d, d.T, atol=1e-10)
    assert np.all(d[~np.eye(len(clusters), dtype=bool)] > 1e-3)
    for i, j, k in itertools.permutations(range(len(clusters)), 3):
        assert d[i, k] <= d[i, j] + d[j, k] + 1e-10


def test_alignment_superposes(catalog_12_6, rng):
    c = catalog_12_6.entries[(3, 2)].clusters[2]
    p, s = moved_copy(c, rng, True)
    al = align(c.positions, c.species, p, s)
    assert np.allclose(al.aligned_b, c.positions, atol=1e-9) and al.reflected


def test_composition_mismatch_and_csv(tmp_path, catalog_12_6):
    a = catalog_12_6.entries[(3, 2)].clusters[0]
    b = catalog_12_6.entries[(2, 3)].clusters[0]
    with pytest.raises(InputError, match="same composition"):
        delta_r(a.positions, a.species, b.positions, b.species)
    csv = tmp_path / "m.csv"
    csv.write_text("species,x,y\n" + "".join(f"{'SL'[s]},{2 * x},{2 * y}\n" for (x, y), s in zip(a.positions, a.species)))
    p, s = read_coordinates(str(csv), scale=0.5)
    assert delta_r(a.positions, a.species, p, s) < 1e-9
    bad = tmp_path / "bad.csv"
    bad.write_text("Q,1,2\nS,0,0\n")
    with pytest.raises(InputError, match="species must be S or L"):
        read_coordinates(str(bad))
