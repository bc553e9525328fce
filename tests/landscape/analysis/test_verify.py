"""clusters verify: the shipped catalogues hold, and each kind of tampering is caught and named."""
import shutil

import h5py
import pytest

from landscape.analysis.verify import verify_catalog
from landscape.cli import main
from landscape.storage.hdf5 import read_catalog, shipped_catalogs

SHIPPED = shipped_catalogs()


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_every_shipped_catalogue_verifies(name, capsys):
    assert main(["verify", SHIPPED[name], "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "verified: every stored number" in out and "checksums on every dataset" in out


@pytest.fixture
def copy(tmp_path):
    path = str(tmp_path / "c.h5")
    shutil.copyfile(SHIPPED["lj12-6_jkr"], path)
    return path


def _edit(path, dataset, index, change):
    with h5py.File(path, "r+") as f:
        data = f[dataset][()]
        data[index] = change(data[index])
        f[dataset][...] = data


TAMPER = {
    "energy": ("N6/3S3L/energy", 4, lambda v: v + 1e-6, "cluster 5", "energy"),
    "position": ("N6/3S3L/positions", (2, 1, 0), lambda v: v + 1e-3, "cluster 3", "gradient"),
    "certificate": ("N6/3S3L/certificate", 0, lambda v: b"0" * len(v), "cluster 1", "certificate"),
    "transition state end": ("N6/3S3L/transition_states/end1_index", 0, lambda v: v % 24 + 1, "TS 1", "ends"),
    "sample count": ("N6/3S3L/samples/quench/count", 0, lambda v: v - 1, "sample 'quench'", "outcomes"),
}


@pytest.mark.parametrize("case", sorted(TAMPER))
def test_each_tampering_is_caught_and_named(copy, capsys, case):
    dataset, index, change, item, what = TAMPER[case]
    _edit(copy, dataset, index, change)
    assert main(["verify", copy, "--composition", "3S3L", "--deep", "--quiet"]) == 1
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip().startswith("3S3L") and what in line]
    assert any(" ".join(r[1:3]).startswith(item.split()[0]) for r in rows), out
    assert item in out and "FAILED" in out


def test_the_untouched_copy_passes_deep(copy, capsys):
    assert main(["verify", copy, "--composition", "3S3L", "--deep", "--quiet"]) == 0


def test_a_flipped_byte_is_one_line_naming_its_dataset(copy, capsys):
    with h5py.File(copy, "r") as f:
        d = f["N6/3S3L/energy"]
        offset = d.id.get_chunk_info(0).byte_offset     # its (single) chunk in the file
    with open(copy, "r+b") as f:
        f.seek(offset + 3)
        byte = f.read(1)
        f.seek(offset + 3)
        f.write(bytes([byte[0] ^ 0x10]))
    assert main(["counts", copy]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "/N6/3S3L/energy" in err[0] and "checksum" in err[0], err


def test_every_write_records_its_provenance(tmp_path, capsys):
    path = str(tmp_path / "p.h5")
    assert main(["build", "--nmax", "4", "--out", path, "--quiet"]) == 0
    assert main(["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "50"]) == 0
    history = read_catalog(path).meta["provenance"]
    assert len(history) == 2 and all(h["package_version"] for h in history)
    assert "build" in history[0]["command"] and "sample" in history[1]["command"]
    capsys.readouterr()
    assert main(["verify", path]) == 0
    assert "write history from" in capsys.readouterr().out


def test_verify_finds_a_duplicate_minimum(catalog_12_6):
    import copy as copying
    catalog = copying.deepcopy(catalog_12_6)
    entry = catalog.entries[(2, 2)]
    twin = copying.deepcopy(entry.clusters[0])
    twin.positions = twin.positions[::-1].copy()           # the same minimum, relabelled
    twin.species = twin.species[::-1].copy()
    twin.index = len(entry.clusters) + 1
    entry.clusters.append(twin)
    (report,) = verify_catalog(catalog, [entry])
    assert any(f.what == "same minimum" for f in report.failures)
