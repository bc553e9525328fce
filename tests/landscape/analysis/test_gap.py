"""Peripheral gap of the paper's cluster 5 (hyperstatic for (12,6)).

Paper: delta ~ 0.05 for long-ranged (12,6), ~ 0.35 for short-ranged (30,50).
Physics: for (12,6) the pair is a contact, so delta is positive (the peripheral
pair is stretched beyond the mean S-S contact) and below the contact criterion
r_infl/r_m - 1 = 0.109; for (30,50) the pair has opened well beyond contact.
We assert (12,6) in (0, 0.1) and (30,50) within 0.05 of the paper's 0.35 (the
paper quotes one significant digit, '~0.35').
"""
from landscape.analysis.gap import follow_gap, reference_cluster
from landscape.potentials.pair import Potential


def test_gap_12_6_closed_and_30_50_open(catalog_12_6, catalog_30_50):
    ref_pot = Potential(12, 6)
    reference, pair = reference_cluster(catalog_12_6.entries[(3, 3)], ref_pot)
    assert reference.contact_class == "hyperstatic"
    assert reference.species[pair[0]] == reference.species[pair[1]] == 0
    (closed,) = follow_gap(reference, pair, catalog_12_6.entries[(3, 3)], ref_pot)
    assert closed.form == "closed" and 0.0 < closed.delta < 0.1
    results = follow_gap(reference, pair, catalog_30_50.entries[(3, 3)], Potential(30, 50))
    assert [r.form for r in results] == ["open"]      # the closed minimum no longer exists
    assert abs(results[0].delta - 0.35) < 0.05
