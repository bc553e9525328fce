from landscape.identity.compare import compare_entries


def test_self_comparison_is_all_same(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    matches = compare_entries(entry, entry)
    assert [m.status for m in matches] == ["same"] * 24
    assert all(m.delta_r < 1e-9 and m.index_a == m.index_b for m in matches)


def test_12_6_against_30_50(catalog_12_6, catalog_30_50):
    """Paper: 22 the same, the 2 hyperstatic ones changed (contacts opened), further gapped clusters only in (30,50)."""
    matches = compare_entries(catalog_12_6.entries[(3, 3)], catalog_30_50.entries[(3, 3)])
    status = [m.status for m in matches]
    assert status.count("same") == 22
    changed = [m for m in matches if m.status == "changed"]
    hyper = {c.index for c in catalog_12_6.entries[(3, 3)].clusters if c.contact_class == "hyperstatic"}
    assert {m.index_a for m in changed} == hyper
    assert all(len(m.opened) == 1 and not m.closed for m in changed)
    assert status.count("only-in-A") == 0 and status.count("only-in-B") == 4


def test_each_hyperstatic_cluster_opens_three_ways(catalog_12_6, catalog_30_50):
    """The six (30,50) 3S3L clusters that (12,6) lacks are the two hyperstatic (12,6)
    clusters with one of three ring contacts opened (paper: 5, 10 and 25-28)."""
    from landscape.identity.distance import delta_r
    long_range = catalog_12_6.entries[(3, 3)].clusters
    labels = {c.certificate for c in long_range}
    opened = [c for c in catalog_30_50.entries[(3, 3)].clusters if c.certificate not in labels]
    assert len(opened) == 6
    near = set()
    for h in (c for c in long_range if c.contact_class == "hyperstatic"):
        close = {c.index for c in opened if delta_r(h.positions, h.species, c.positions, c.species) < 0.3}
        assert len(close) == 3
        near |= close
    assert near == {c.index for c in opened}
