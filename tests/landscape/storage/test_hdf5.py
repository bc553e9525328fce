"""Catalogue files: round trip, atomic writes, and the shipped catalogues match a rebuild."""
import os

import h5py
import numpy as np
import pytest

from enumerate.grow import grow
from landscape.storage import hdf5 as catalog_io
from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.errors import InputError
from landscape.potentials.pair import Potential

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SHIPPED = os.path.join(ROOT, "catalogs")


def test_round_trip(catalog_12_6, tmp_path):
    path = tmp_path / "c.h5"
    write_catalog(catalog_12_6, str(path))
    back = read_catalog(str(path))
    assert back.potential == catalog_12_6.potential
    assert back.settings == catalog_12_6.settings
    for key, entry in catalog_12_6.entries.items():
        other = back.entries[key]
        assert [c.certificate for c in entry.clusters] == [c.certificate for c in other.clusters]
        for a, b in zip(entry.clusters, other.clusters, strict=True):
            assert np.array_equal(a.positions, b.positions) and a.parents == b.parents
        assert entry.stats == other.stats
    with h5py.File(path) as f:
        assert f.attrs["growth_gradient_tol"] == 1e-10
        assert f["N6/3S3L/positions"].shape == (24, 6, 2)
        assert f["N6/3S3L"].attrs["n_hyperstatic"] == 2


def test_interrupted_write_leaves_previous_file_intact(catalog_12_6, tmp_path, monkeypatch):
    path = tmp_path / "c.h5"
    write_catalog(catalog_12_6, str(path))
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(catalog_io, "_write_minima", boom)
    with pytest.raises(KeyboardInterrupt):
        write_catalog(catalog_12_6, str(path))
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["c.h5"]


def test_not_a_catalogue_and_truncated(tmp_path, catalog_12_6):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = 1
    with pytest.raises(InputError, match="not a bubble-cluster catalogue"):
        read_catalog(str(plain))
    good = tmp_path / "good.h5"
    write_catalog(catalog_12_6, str(good))
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(InputError, match="not a readable catalogue"):
        read_catalog(str(truncated))
    with pytest.raises(InputError, match="no such catalogue"):
        read_catalog(str(tmp_path / "missing.h5"))


def test_extending_reuses_and_matches_a_fresh_build():
    pot = Potential(12, 6)
    small = grow(pot, nmax=4, workers=1)
    extended = grow(pot, nmax=5, workers=1, reuse=small)
    fresh = grow(pot, nmax=5, workers=1)
    assert extended.entries[(2, 2)] is small.entries[(2, 2)]
    for key, entry in fresh.entries.items():
        assert [c.certificate for c in entry.clusters] == [c.certificate for c in extended.entries[key].clusters]
        assert np.allclose([c.energy for c in entry.clusters], [c.energy for c in extended.entries[key].clusters],
                           rtol=0, atol=1e-12)


@pytest.mark.parametrize("name,fixture", [("lj12-6_jkr", "catalog_12_6"), ("lj30-50_jkr", "catalog_30_50")])
def test_shipped_catalogue_matches_rebuild(name, fixture, request):
    """A fresh N <= 6 growth gives the shipped clusters: certificates, energies, geometry, parents."""
    rebuilt = request.getfixturevalue(fixture)
    shipped = read_catalog(os.path.join(SHIPPED, name + ".h5"))
    assert shipped.potential == rebuilt.potential and shipped.settings == rebuilt.settings
    assert shipped.nmax >= 8
    for key, entry in rebuilt.entries.items():
        other = shipped.entries[key]
        assert len(entry.clusters) == len(other.clusters)
        assert len(entry.variants) == len(other.variants)
        for a, b in zip(entry.all_minima(), other.all_minima(), strict=True):
            assert (a.certificate, a.index, a.variant, a.contact_class) == \
                (b.certificate, b.index, b.variant, b.contact_class)
            assert abs(a.energy - b.energy) < 1e-9
            assert np.allclose(a.positions, b.positions, atol=1e-6)
            if b.found_by == "growth":
                assert sorted(a.parents) == sorted(b.parents)
        if name == "lj12-6_jkr":
            assert entry.stats == other.stats
        else:
            # (30,50): what was tried and what was found agree; how a handful of failed or
            # duplicate minimisations end (not_converged, soft, duplicate) depends on last-bit
            # arithmetic, and the shipped file was made on another machine
            tried = ("candidates", "overlap", "minimisations", "new", "variant")
            assert {k: entry.stats[k] for k in tried} == {k: other.stats[k] for k in tried}


@pytest.mark.parametrize("name", ["lj12-6_jkr", "lj15-8_jkr", "lj20-10_jkr", "lj30-50_jkr",
                                  "lj12-6_cubic", "lj12-6_uniform"])
def test_shipped_catalogues_complete_to_n8(name):
    shipped = read_catalog(os.path.join(SHIPPED, name + ".h5"))
    assert shipped.levels() == list(range(2, 10 if name == "lj12-6_jkr" else 9))
    assert all(len(shipped.at(n)) == n + 1 for n in shipped.levels())
    # every size past seven was checked by both searches before the next grew from it
    for n in shipped.levels():
        for e in shipped.at(n):
            assert e.completeness, f"{e.name} has no completeness record"
            if n >= 8:
                assert e.completeness["quench_runs"] > 0 and e.completeness["saturation_quench_minima"]
