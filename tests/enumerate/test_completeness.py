"""The completeness check finds what growth missed and renumbers the composition."""
import copy

from enumerate.check_record import saturation_curve
from enumerate.completeness import plan_checks, run_completeness
from landscape.settings import HoppingSettings, MinimiserSettings, SurveySettings


def test_deleted_cluster_is_found_again_and_flagged(catalog_12_6):
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(2, 2)]
    removed = entry.clusters.pop(1)          # cluster 2 of 2S2L
    for c in entry.clusters[1:]:
        c.index -= 1
    child = catalog.entries[(3, 2)]
    records = run_completeness(catalog, [entry], HoppingSettings(chains=2, seed=5), workers=1,
                               survey=SurveySettings(steps=400, quenches=0, perturbations=0))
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


def test_quenches_are_a_second_search_with_its_own_evidence(catalog_12_6):
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(3, 3)]
    removed = entry.clusters.pop(0)          # the lowest 3S3L cluster: every search reaches it
    for c in entry.clusters:
        c.index -= 1
    before = len(entry.all_minima())
    hopping = HoppingSettings(steps=1, chains=1, seed=2)   # one step: basin hopping cannot find it
    check = run_completeness(catalog, [entry], hopping, survey=SurveySettings(steps=1, quenches=1000, perturbations=0))[0]
    r = check.record
    assert r["minima_before"] == before and r["minima_after"] == len(entry.all_minima())
    quench_found = [c for c in entry.all_minima() if c.found_by == "quench"]
    assert removed.certificate in {c.certificate for c in quench_found}
    assert r["added_by_quench_only"] == len(quench_found) >= 1
    assert r["quench_visited_catalogued_minima"] + r["catalogued_reached_by_neither"] >= before - 1
    # the curves: rising, on trials up to the runs, ending at the distinct minima reached
    for method, trials in (("bh", hopping.steps), ("quench", 1000)):
        t, k = r[f"saturation_{method}_trials"], r[f"saturation_{method}_minima"]
        assert t[-1] == trials * (hopping.chains if method == "bh" else 1) and t == sorted(t)
        assert k == sorted(k)
    assert r["saturation_quench_minima"][-1] == r["quench_distinct_minima"]
    assert r["saturation_bh_minima"][-1] == r["visited_distinct_minima"]


def test_saturation_curve_counts_first_reaches():
    t, k = saturation_curve([1, 1, 3, 10], 10)
    assert t[-1] == 10 and k[-1] == 4
    assert dict(zip(t, k))[2] == 2 and dict(zip(t, k))[3] == 3


def test_the_budget_follows_the_catalogue():
    s = SurveySettings(effort=25)
    assert s.steps_for(10, 4) == -(-s.MIN_TRIALS // 4) and s.quenches_for(10) == s.MIN_TRIALS
    assert s.steps_for(400, 4) == 2500 and s.quenches_for(400) == 10_000
    fixed = SurveySettings(steps=7, quenches=0)
    assert fixed.steps_for(400, 4) == 7 and fixed.quenches_for(400) == 0


def test_the_checks_trials_hand_over_to_newton_at_their_own_gradient(catalog_12_6):
    # every search of the check minimises with the catalogue's minimiser but L-BFGS hands over to
    # Newton at SurveySettings.newton_from; what a sample minimises with stays the catalogue's
    from landscape.optimisation.classify import Classifier
    entry = catalog_12_6.entries[(3, 3)]
    survey = SurveySettings(newton_from=3e-3)
    plan = plan_checks(catalog_12_6, [entry], HoppingSettings(seed=1), survey)[0]
    assert plan.chains and plan.blocks and plan.neighbourhood
    assert {t.classifier.minimiser.newton_from for t in plan.tasks} == {3e-3}
    assert Classifier.for_entry(entry, catalog_12_6.potential, catalog_12_6.settings).minimiser == \
        catalog_12_6.settings.minimiser
    assert catalog_12_6.settings.minimiser.newton_from == MinimiserSettings.newton_from
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(3, 3)]
    removed = entry.clusters.pop(0)
    for c in entry.clusters:
        c.index -= 1
    check = run_completeness(catalog, [entry], HoppingSettings(chains=2, seed=3),
                             survey=SurveySettings(steps=300, quenches=300, perturbations=0))[0]
    assert check.record["trial_newton_from"] == SurveySettings.newton_from
    assert removed.certificate in {c.certificate for c in check.new_minima}
