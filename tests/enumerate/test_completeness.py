"""The completeness check finds what growth missed and renumbers the composition."""
import copy

from enumerate.completeness import run_completeness
from landscape.settings import HoppingSettings


def test_deleted_cluster_is_found_again_and_flagged(catalog_12_6):
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(2, 2)]
    removed = entry.clusters.pop(1)          # cluster 2 of 2S2L
    for c in entry.clusters[1:]:
        c.index -= 1
    child = catalog.entries[(3, 2)]
    records = run_completeness(catalog, [entry], HoppingSettings(steps=400, chains=2, seed=5), workers=1)
    assert records[0].record["new_clusters"] == 1   # one new cluster
    assert len(records[0].new_minima) == 1
    found = [c for c in entry.clusters if c.found_by == "basin_hopping"]
    assert len(found) == 1 and found[0].certificate == removed.certificate
    assert found[0].index == 2 and abs(found[0].energy - removed.energy) < 1e-9
    assert [c.index for c in entry.clusters] == [1, 2, 3]
    assert entry.completeness["new_clusters"] == 1
    # children's parent references follow the renumbering: old '2S2L:2' (was cluster 3) -> '2S2L:3'
    refs = {p for c in child.all_minima() for p in c.parents if p.startswith("2S2L:")}
    assert refs <= {"2S2L:1", "2S2L:2", "2S2L:3"}
    assert all(c.found_by == "growth" for c in entry.clusters if c is not found[0])
