"""What a regular (non-editable) install ships: every subpackage, and the shipped catalogues."""
import os
import tomllib

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _config():
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        return tomllib.load(f)["tool"]["setuptools"]


def test_every_subpackage_is_listed():
    listed = set(_config()["packages"])
    for top in ("landscape", "enumerate"):
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            if "__init__.py" in files:
                package = os.path.relpath(folder, ROOT).replace(os.sep, ".")
                assert package in listed, f"{package} is missing from pyproject.toml's packages"


def test_shipped_catalogues_are_package_data():
    config = _config()
    folder = os.path.join(ROOT, config["package-dir"]["landscape.shipped"])
    patterns = config["package-data"]["landscape.shipped"]
    assert "*.h5" in patterns
    assert any(f.endswith(".h5") for f in os.listdir(folder))


def test_shipped_name_resolves_for_readers_and_is_refused_to_writers(tmp_path, monkeypatch):
    from landscape.storage.hdf5 import resolve_catalog, shipped_catalogs
    from landscape.errors import InputError

    monkeypatch.chdir(tmp_path)
    shipped = shipped_catalogs()
    name = next(iter(shipped))
    assert resolve_catalog(name) == shipped[name]
    assert resolve_catalog(name + ".h5") == shipped[name]
    with pytest.raises(InputError, match="copy it first"):
        resolve_catalog(name, write=True)
    (tmp_path / f"{name}.h5").write_bytes(b"")       # a file of that name here wins
    assert resolve_catalog(f"{name}.h5") == f"{name}.h5"
