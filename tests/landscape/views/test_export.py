import csv
import json
import os

import numpy as np
import pytest

from landscape.views import plots
from landscape.storage.hdf5 import read_catalog
from landscape.views.export import CERTIFICATE_PREFIX, export

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


@pytest.mark.parametrize("name", ["lj12-6_jkr", "lj15-8_jkr", "lj20-10_jkr", "lj30-50_jkr", "lj12-6_cubic",
                                  "lj12-6_uniform"])
def test_every_shipped_frame_reads_back_through_ase_exactly(name, tmp_path):
    ase_io = pytest.importorskip("ase.io")
    catalog = read_catalog(os.path.join(ROOT, "catalogs", name + ".h5"))
    entries = [e for n in catalog.levels() for e in catalog.at(n)]
    path = tmp_path / "c.extxyz"
    count = export(catalog, entries, "extxyz", str(path))
    frames = ase_io.read(str(path), index=":")
    clusters = [(e, c) for e in entries for c in e.clusters]
    assert len(frames) == count == len(clusters)
    d = catalog.potential.diameters
    for atoms, (e, c) in zip(frames, clusters, strict=True):
        assert np.array_equal(atoms.positions[:, :2], c.positions) and np.all(atoms.positions[:, 2] == 0)
        assert list(atoms.arrays["bubble"]) == ["SL"[s] for s in c.species]
        assert np.array_equal(atoms.arrays["diameter"], d[c.species])
        # ASE moves 'energy' from the comment line into a single-point calculator
        assert atoms.get_potential_energy() == c.energy
        info = atoms.info
        assert info["certificate"] == CERTIFICATE_PREFIX + c.certificate and isinstance(info["certificate"], str)
        assert (info["composition"], info["index"], info["n_contacts"], info["class"]) == \
            (e.name, c.index, c.n_contacts, c.contact_class)
        assert info["energy_per_bubble"] == c.energy_per_bubble
        # radii make disks touch at the potential's minimum, for every pair of species
        radius = atoms.arrays["radius"]
        for i in range(c.n):
            for j in range(i + 1, c.n):
                assert radius[i] + radius[j] == pytest.approx(catalog.potential.r_min[c.species[i], c.species[j]],
                                                              rel=1e-14)


def test_json_and_csv_round_trip(catalog_12_6, tmp_path):
    entry = catalog_12_6.entries[(3, 3)]
    export(catalog_12_6, [entry], "json", str(tmp_path / "c.json"))
    records = json.loads((tmp_path / "c.json").read_text())
    assert len(records) == len(entry.clusters)
    for r, c in zip(records, entry.clusters, strict=True):
        assert np.array_equal(np.array(r["positions"]), c.positions) and r["energy"] == c.energy
        assert r["certificate"] == c.certificate and r["species"] == ["SL"[s] for s in c.species]
    export(catalog_12_6, [entry], "csv", str(tmp_path / "c.csv"))
    with open(tmp_path / "c.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == entry.n * len(entry.clusters)
    for c in entry.clusters:
        mine = [r for r in rows if int(r["index"]) == c.index]
        xy = np.array([[float(r["x"]), float(r["y"])] for r in mine])
        assert np.array_equal(xy, c.positions) and [r["species"] for r in mine] == ["SL"[s] for s in c.species]


def test_gallery_and_potential_png(catalog_12_6, tmp_path):
    plots.gallery(catalog_12_6, catalog_12_6.entries[(3, 3)], str(tmp_path / "g.png"))
    plots.pair_potentials(catalog_12_6, str(tmp_path / "v.png"))
    for name in ("g.png", "v.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
