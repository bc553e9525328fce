import json

import numpy as np
import pytest

from landscape.export import export
from landscape import plots


def test_extxyz_round_trips_through_ase(catalog_12_6, tmp_path):
    ase_io = pytest.importorskip("ase.io")
    path = tmp_path / "c.extxyz"
    entries = [catalog_12_6.entries[(3, 3)]]
    assert export(catalog_12_6, entries, "extxyz", str(path)) == 24
    frames = ase_io.read(str(path), index=":")
    assert len(frames) == 24
    for atoms, c in zip(frames, entries[0].clusters):
        assert np.allclose(atoms.positions[:, :2], c.positions)
        assert list(atoms.arrays["bubble"]) == ["S"] * 3 + ["L"] * 3
        # ASE moves 'energy' from the comment line into a single-point calculator
        assert atoms.get_potential_energy() == pytest.approx(c.energy, abs=1e-12)
        assert atoms.info["certificate"] == c.certificate


def test_json_and_csv(catalog_12_6, tmp_path):
    entries = [catalog_12_6.entries[(2, 2)]]
    export(catalog_12_6, entries, "json", str(tmp_path / "c.json"))
    records = json.loads((tmp_path / "c.json").read_text())
    assert len(records) == 3 and records[0]["species"] == ["S", "S", "L", "L"]
    export(catalog_12_6, entries, "csv", str(tmp_path / "c.csv"))
    assert len((tmp_path / "c.csv").read_text().strip().splitlines()) == 1 + 3 * 4


def test_gallery_and_potential_png(catalog_12_6, tmp_path):
    plots.gallery(catalog_12_6, catalog_12_6.entries[(3, 3)], str(tmp_path / "g.png"))
    plots.pair_potentials(catalog_12_6, str(tmp_path / "v.png"))
    for name in ("g.png", "v.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
