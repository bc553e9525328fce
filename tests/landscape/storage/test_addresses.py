"""Composition selections and cluster addresses."""
import pytest

from landscape.storage.addresses import one_entry, parse_compositions, resolve_cluster, select_entries
from landscape.storage.hdf5 import write_catalog
from landscape.errors import InputError


def test_selections(catalog_12_6):
    assert parse_compositions(None) is None and parse_compositions("all") is None
    assert parse_compositions("3S3L, 2S4L") == [(3, 3), (2, 4)]
    assert [e.name for e in select_entries(catalog_12_6, 4)] == ["4S0L", "3S1L", "2S2L", "1S3L", "0S4L"]
    assert one_entry(catalog_12_6, "3S3L").name == "3S3L"
    with pytest.raises(InputError, match="one composition"):
        one_entry(catalog_12_6, "3S3L,2S4L")
    with pytest.raises(InputError, match="not in"):
        select_entries(catalog_12_6, None, "5S5L")
    with pytest.raises(InputError, match="N = 9"):
        select_entries(catalog_12_6, 9)


def test_addresses_name_what_is_wrong(catalog_12_6, tmp_path):
    path = str(tmp_path / "c.h5")
    write_catalog(catalog_12_6, path)
    positions, species, label = resolve_cluster(f"{path}:3S3L:5")
    assert label == "c.h5:3S3L:5" and positions.shape == (6, 2)
    for text, message in [(f"{path}:3S3L", "CATALOG:COMPOSITION:INDEX"), (f"{path}:3S3L:x", "integer"),
                          (f"{path}:3S3L:99", "clusters 1..24"), (f"{path}:9S3L:1", "not in")]:
        with pytest.raises(InputError, match=message):
            resolve_cluster(text)
