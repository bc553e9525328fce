"""Catalogue files: round trip, atomic writes, lazy reads and incremental writes, and the shipped
catalogues match a rebuild."""
import copy
import os
import pickle

import h5py
import numpy as np
import pytest

from enumerate.grow import grow
from landscape.storage import hdf5 as catalog_io
from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.errors import InputError
from landscape.potentials.pair import Potential
from landscape.model.records import Sample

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


# ------------------------------------------------------------- lazy reads, incremental writes

def _contents(path) -> dict:
    """Every dataset's values and every attribute of a file, except those that say when and by
    what it was written."""
    out = {}
    skip = {"provenance", "compacted_size", "created", "package_version"}

    def visit(name, obj):
        out[name + "@"] = {k: np.asarray(v).tolist() for k, v in obj.attrs.items() if k not in skip}
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()].tolist()

    with h5py.File(path) as f:
        out["@"] = {k: np.asarray(v).tolist() for k, v in f.attrs.items() if k not in skip}
        f.visititems(visit)
    return out


def _change(catalog, other_minimum):
    """A sample added to 3S3L, a minimum added to 2S2L (renumbering it and its children's parent
    references), 6S0L removed, 1S1L replaced by a copy."""
    from landscape.model.records import add_minima
    entry = catalog.entries[(3, 3)]
    sample = Sample(name="s", protocol="quench", parameters={"x": 1}, seed=3, runs=7,
                    counts=np.ones(len(entry.clusters), dtype=np.int64) * 0, n_unstable=7, n_fragmented=0,
                    n_unknown=0, unknown_positions=None, unknown_certificates=[])
    entry.samples["s"] = sample
    add_minima(catalog, (2, 2), [other_minimum])
    del catalog.entries[(6, 0)]
    catalog.entries[(1, 1)] = copy.deepcopy(catalog.entries[(1, 1)])


def _foreign_minimum(catalog_12_6):
    """A 2S2L minimum the (12,6) catalogue lacks: 2S2L's cluster 1 renamed by a certificate it
    does not hold (the file stores what it is given)."""
    m = copy.deepcopy(catalog_12_6.entries[(2, 2)].clusters[0])
    m.certificate = "f" * 32
    m.energy += 1e-3
    return m


def test_an_incremental_write_stores_what_a_whole_write_stores(catalog_12_6, tmp_path, monkeypatch):
    whole, part = str(tmp_path / "whole.h5"), str(tmp_path / "part.h5")
    write_catalog(catalog_12_6, part)
    extra = _foreign_minimum(catalog_12_6)
    eager = copy.deepcopy(catalog_12_6)
    _change(eager, copy.deepcopy(extra))
    write_catalog(eager, whole)

    written = []
    monkeypatch.setattr(catalog_io, "_write_entry", lambda f, e, real=catalog_io._write_entry: (
        written.append(e.name), real(f, e))[1])
    lazy = read_catalog(part, lazy=True)
    _change(lazy, copy.deepcopy(extra))
    write_catalog(lazy, part)
    # only what changed is written again: 3S3L, 2S2L and the compositions grown from it, 1S1L
    assert sorted(written) == sorted(["3S3L", "2S2L", "3S2L", "2S3L", "1S1L"])
    assert _contents(part) == _contents(whole)
    assert (6, 0) not in read_catalog(part).entries


def test_a_file_changed_since_it_was_read_is_written_whole(catalog_12_6, tmp_path):
    path = str(tmp_path / "c.h5")
    write_catalog(catalog_12_6, path)
    mine = read_catalog(path, lazy=True)
    theirs = copy.deepcopy(catalog_12_6)
    del theirs.entries[(3, 3)]
    write_catalog(theirs, path)                 # renamed over the file mine is reading
    assert not mine.entries.copy_is_safe(path)
    write_catalog(mine, path)                   # mine, whole, from the file it was read from
    assert _contents(path) == _contents_of(catalog_12_6, tmp_path)


def _contents_of(catalog, tmp_path):
    path = str(tmp_path / "reference.h5")
    write_catalog(catalog, path)
    return _contents(path)


def test_a_grown_file_is_compacted(catalog_12_6, tmp_path, monkeypatch):
    path = str(tmp_path / "c.h5")
    write_catalog(catalog_12_6, path)

    def whole_written():    # the size recorded is the file's before the attribute that records it
        with h5py.File(path) as f:
            return 0 <= os.path.getsize(path) - f.attrs["compacted_size"] < 1024
    assert whole_written()
    catalog = read_catalog(path, lazy=True)
    catalog.entries[(3, 3)]
    write_catalog(catalog, path)
    grown = os.path.getsize(path)
    with h5py.File(path) as f:
        compacted = f.attrs["compacted_size"]
    assert compacted < grown                   # written in part: the old size stays the reference
    monkeypatch.setattr(catalog_io, "_MAX_GROWTH", (grown / compacted - 1) / 2)
    catalog = read_catalog(path, lazy=True)
    assert not catalog.entries.copy_is_safe(path)
    catalog.entries[(3, 3)]
    write_catalog(catalog, path)
    assert whole_written()
    assert _contents(path) == _contents_of(catalog_12_6, tmp_path)


def test_a_lazy_read_loads_what_is_used_and_pickles_whole(catalog_12_6, tmp_path):
    path = str(tmp_path / "c.h5")
    write_catalog(catalog_12_6, path)
    with h5py.File(path, "r+") as f:
        f["N5/2S3L/energy"][0] = np.nan       # one damaged composition
    lazy = read_catalog(path, lazy=True)
    assert len(lazy.entries[(3, 3)].clusters) == len(catalog_12_6.entries[(3, 3)].clusters)
    assert lazy.nmax == 6 and lazy.levels() == [2, 3, 4, 5, 6]
    assert lazy.entries.loaded() == [lazy.entries[(3, 3)]]
    with pytest.raises(InputError, match=r"c\.h5.*N5/2S3L/energy"):
        lazy.entries[(2, 3)]
    with pytest.raises(InputError, match=r"N5/2S3L/energy"):
        read_catalog(path)                      # an eager read checks every composition
    del lazy.entries[(2, 3)]
    back = pickle.loads(pickle.dumps(lazy))
    assert type(back.entries) is dict and len(back.entries) == len(catalog_12_6.entries) - 1
