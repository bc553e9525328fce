"""The graph-side certificate: every catalogued cluster reached from its own contact graph, a
cluster taken out of the catalogue found again, the same result for any number of workers."""
import dataclasses

from enumerate.certify import OUTCOMES, certify
from landscape.model.records import Catalog
from landscape.settings import CertifySettings


def test_every_catalogued_cluster_is_reached_from_its_graph(catalog_12_6):
    entries = [e for n in (3, 4, 5) for e in catalog_12_6.at(n)]
    one = certify(catalog_12_6, entries, CertifySettings(), workers=1)
    for e, r in zip(entries, one):
        rec = r.record
        assert rec["missing_graphs"] == [] and rec["clusters_among_candidates"] == len(e.clusters)
        assert rec["clusters_reached"] == len(e.clusters), (e.name, rec["clusters_not_reached"])
        assert sum(rec[f"outcome_{k}"] for k in OUTCOMES) == rec["graphs_planar"]
        assert r.new_minima == []
    two = certify(catalog_12_6, entries, CertifySettings(), workers=2)
    assert [r.realisations for r in one] == [r.realisations for r in two]


def test_a_cluster_taken_out_is_found_again(catalog_12_6):
    entry = catalog_12_6.entries[(2, 3)]
    removed = entry.clusters[2]
    thinned = dataclasses.replace(entry, clusters=[c for c in entry.clusters if c is not removed], variants=[])
    catalog = Catalog(catalog_12_6.potential, catalog_12_6.settings, {(2, 3): thinned})
    [result] = certify(catalog, [thinned], CertifySettings(), workers=1)
    assert result.record["outcome_new"] >= 1
    assert [m.certificate for m in result.new_minima] == [removed.certificate]
    assert abs(result.new_minima[0].energy - removed.energy) < 1e-8
    assert result.new_minima[0].found_by == "graphs"
