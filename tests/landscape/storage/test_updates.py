"""No lost update: locked read-merge-write, conflicts kept in a side file, concurrent writers."""
import glob
import os
import subprocess
import sys

import pytest

from enumerate.grow import grow
from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.potentials.pair import Potential
from landscape.sampling.quench import sample_quench
from landscape.storage.updates import Conflict, merge_build, merge_samples, update_catalog


@pytest.fixture
def small(tmp_path):
    path = str(tmp_path / "c.h5")
    write_catalog(grow(Potential(12, 6), nmax=4, workers=1), path)
    return path


def _sample(catalog, name, seed):
    entry = catalog.entries[(2, 2)]
    return sample_quench(entry, catalog.potential, catalog.settings, 300, seed, name)


def test_sample_merges_into_the_file_as_it_is_now(small):
    mine, theirs = read_catalog(small), read_catalog(small)
    a, b = _sample(mine, "a", 1), _sample(theirs, "b", 2)
    certs = [c.certificate for c in mine.entries[(2, 2)].clusters]
    update_catalog(small, merge_samples(small, (2, 2), {"b": b}, certs), computed=theirs)
    update_catalog(small, merge_samples(small, (2, 2), {"a": a}, certs), computed=mine)
    assert set(read_catalog(small).entries[(2, 2)].samples) == {"a", "b"}


def test_a_name_taken_meanwhile_is_a_conflict_and_the_result_is_kept(small):
    mine, theirs = read_catalog(small), read_catalog(small)
    a1, a2 = _sample(mine, "a", 1), _sample(theirs, "a", 2)
    certs = [c.certificate for c in mine.entries[(2, 2)].clusters]
    update_catalog(small, merge_samples(small, (2, 2), {"a": a2}, certs), computed=theirs)
    before = open(small, "rb").read()
    mine.entries[(2, 2)].samples["a"] = a1
    with pytest.raises(Conflict, match="meanwhile.*kept in") as info:
        update_catalog(small, merge_samples(small, (2, 2), {"a": a1}, certs), computed=mine)
    side = str(info.value).rsplit("kept in ", 1)[1]
    assert open(small, "rb").read() == before
    kept = read_catalog(side).entries[(2, 2)].samples["a"]
    assert (kept.counts == a1.counts).all() and kept.seed == 1


def test_build_of_other_parameters_at_the_same_path_conflicts(small):
    other = grow(Potential(30, 50), nmax=3, workers=1)
    with pytest.raises(Conflict, match="other parameters"):
        update_catalog(small, merge_build(small, other), computed=other)
    assert read_catalog(small).potential == Potential(12, 6)
    assert len(glob.glob(small[:-3] + ".unmerged-*.h5")) == 1


def test_nothing_new_leaves_the_file_untouched(small):
    grown = grow(Potential(12, 6), nmax=4, workers=1, reuse=read_catalog(small))
    stamp = os.stat(small).st_mtime_ns
    assert update_catalog(small, merge_build(small, grown), computed=grown) is None
    assert os.stat(small).st_mtime_ns == stamp


def test_two_samplers_and_a_completeness_check_at_once_all_land(small):
    clusters = [sys.executable, "-m", "landscape.cli"]
    jobs = [clusters + ["sample", small, "--protocol", "quench", "--composition", "2S2L", "--runs", "4000",
                        "--name", "first", "--workers", "1"],
            clusters + ["sample", small, "--protocol", "cooling", "--composition", "2S2L", "--runs", "500",
                        "--name", "second", "--workers", "1"],
            clusters + ["complete", small, "--n", "4", "--steps", "150", "--chains", "2", "--workers", "1"]]
    running = [subprocess.Popen(j, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for j in jobs]
    for p in running:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    catalog = read_catalog(small)
    assert {"first", "second"} <= set(catalog.entries[(2, 2)].samples)
    assert all(catalog.entries[k].completeness for k in ((3, 1), (2, 2), (1, 3)))
    assert not glob.glob(os.path.join(os.path.dirname(small), "*.tmp"))
