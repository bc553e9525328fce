"""The neighbourhood survey: blocks, closure, and independence of the worker count."""
import copy

import numpy as np

from enumerate.completeness import run_completeness
from landscape.optimisation.classify import KNOWN, Classifier
from enumerate.neighbourhood import (BLOCK_MINIMA, block_rng, displaced_copies, merge_neighbourhood,
                                     mode_displacements, neighbourhood_blocks, survey_block)
from landscape.parallel import Pool
from landscape.settings import HoppingSettings, SurveySettings


def test_blocks_cover_every_minimum_once(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    classifier = Classifier.for_entry(entry, catalog_12_6.potential, catalog_12_6.settings)
    blocks = neighbourhood_blocks(entry, classifier, 3, 0.2, 0.02, seed=1)
    minima = entry.all_minima()
    assert len(blocks) == -(-len(minima) // BLOCK_MINIMA)
    starts = np.concatenate([b.starts for b in blocks])
    assert np.array_equal(starts, np.array([c.positions.ravel() for c in minima]))
    assert neighbourhood_blocks(entry, classifier, 0, 0.2, 0.02, seed=1) == []


def test_a_complete_catalogue_gives_nothing_new_and_its_minima_are_reached(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    classifier = Classifier.for_entry(entry, catalog_12_6.potential, catalog_12_6.settings)
    results = [survey_block(b) for b in neighbourhood_blocks(entry, classifier, 20, 0.2, 0.02, seed=3)]
    report = merge_neighbourhood(catalog_12_6.settings, results)
    minima = entry.all_minima()
    assert report.new_minima == [] and report.rounds == 1
    assert report.trials == 20 * len(minima)
    # small displacements fall back into the minimum displaced more often than anywhere else
    assert len(report.reached) >= len(minima) - 2


def test_the_first_round_is_the_copies_of_the_blocks_own_stream(catalog_12_6):
    """What benchmarks/check_cost.py quenches as a block's first round is what survey_block
    quenches.  Two copies of each minimum, displaced far: which minima they reach depends on
    the draws, so another stream would reach other ones."""
    entry = catalog_12_6.entries[(3, 3)]
    classifier = Classifier.for_entry(entry, catalog_12_6.potential, catalog_12_6.settings)

    def reached(block, rng):
        copies = displaced_copies(block.starts, block.perturbations, block.step_size, rng)
        xs, us, gs = classifier.quench(copies, block.species, block.pull)
        outcomes = classifier.classify_block(xs, us, gs, block.species)
        return {(o.index, o.variant) for o in outcomes if o.kind == KNOWN}, len(outcomes)

    block = neighbourhood_blocks(entry, classifier, 2, 0.6, 0.02, seed=4)[0]
    first, trials = reached(block, block_rng(block))
    result = survey_block(block)
    assert result.rounds == 1 and result.trials == trials and result.reached == first
    assert reached(block, np.random.default_rng(block.block))[0] != first


def without_cluster(catalog_12_6, k: int = 2):
    """A copy of the catalogue whose 3S3L lacks its cluster k: (catalogue, 3S3L entry, the cluster)."""
    catalog = copy.deepcopy(catalog_12_6)
    entry = catalog.entries[(3, 3)]
    removed = entry.clusters.pop(k)
    for c in entry.clusters[k:]:
        c.index -= 1
    return catalog, entry, removed


def test_a_removed_cluster_is_found_by_the_survey_alone(catalog_12_6):
    catalog, entry, removed = without_cluster(catalog_12_6)
    before = len(entry.all_minima())
    # basin hopping of one step, no quenches and no mode displacements: only the Gaussian copies
    check = run_completeness(catalog, [entry], HoppingSettings(steps=1, chains=1, seed=2),
                             survey=SurveySettings(steps=1, quenches=0, perturbations=30, mode_amplitudes=()))[0]
    r = check.record
    found = [c for c in entry.all_minima() if c.found_by == "neighbourhood"]
    assert removed.certificate in {c.certificate for c in found}
    assert r["added_by_neighbourhood_only"] == len(found) == r["minima_after"] - before
    # the closure displaced what it found: a second round, and more trials than the first
    assert r["nbhd_rounds"] >= 2 and r["nbhd_trials"] > 30 * before
    assert r["nbhd_perturbations"] == 30 and r["nbhd_step_size"] == SurveySettings.perturbation_step
    assert r["nbhd_pull"] == SurveySettings.perturbation_pull
    # the survey's saturation curve: its first round, copy by copy; every catalogued minimum it
    # reached and every new one it found in that round counted once, at its first copy
    copies, reached = r["saturation_nbhd_copies"], r["saturation_nbhd_minima"]
    assert copies[-1] == 30 and all(np.diff(copies) > 0) and all(np.diff(reached) >= 0)
    assert r["nbhd_visited_catalogued_minima"] <= reached[-1] <= r["nbhd_visited_catalogued_minima"] + len(found)
    assert reached[0] >= 1


def test_the_survey_descends_with_its_own_pull_not_the_chains(catalog_12_6):
    from enumerate.completeness import plan_check
    from landscape.cli import build_parser
    from landscape.cli._common import survey_settings
    entry = catalog_12_6.entries[(3, 3)]
    args = build_parser(["complete"]).parse_args(["complete", "x.h5", "--pull", "0.05", "--perturbation-pull", "0.01"])
    plan = plan_check(catalog_12_6, entry, HoppingSettings(pull=args.pull), survey_settings(args))
    assert {b.pull for b in plan.neighbourhood} == {0.01}
    assert {t.hopping.pull for t in plan.chains} == {0.05} and plan.quench.pull == 0.05


def test_the_check_with_the_survey_does_not_depend_on_the_workers(catalog_12_6):
    def check(workers):
        catalog = copy.deepcopy(catalog_12_6)
        entries = catalog.at(6)
        for e in entries:         # one cluster fewer in each, so that there is something to find
            if len(e.clusters) > 3:
                e.clusters.pop(3)
                for c in e.clusters[3:]:
                    c.index -= 1
        with Pool(workers):
            records = run_completeness(catalog, entries, HoppingSettings(chains=2, seed=7), workers,
                                       survey=SurveySettings(effort=2, perturbations=4))
        return [{k: v for k, v in c.record.items() if k != "ran"} for c in records], \
            [[(m.certificate, round(m.energy, 12)) for m in c.new_minima] for c in records]
    one, two = check(1), check(2)
    assert one == two
    assert sum(r["added_by_neighbourhood_only"] + r["added_by_basin_hopping"] + r["added_by_quench_only"]
               for r in one[0]) > 0


def test_the_pull_draws_a_pair_at_the_cutoff_inside():
    """Why the survey has no pull.  The variants only the unpulled survey found in the shipped
    (12,6) JKR N = 8 each have a pair just outside its r_c where a sibling of the same contact
    graph has it inside.  Quenched as it stands, such a variant stays put without the pull and
    ends in the sibling with it."""
    import os
    from landscape.storage.hdf5 import read_catalog
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    catalog = read_catalog(os.path.join(root, "catalogs", "lj12-6_jkr.h5"))
    r_cut = catalog.potential.r_cut

    def pairs_inside(x, species):
        d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
        return int(np.triu(d < r_cut[species[:, None], species[None, :]], 1).sum())

    surveyed = [(e, m) for e in catalog.at(8) for m in e.all_minima() if m.found_by == "neighbourhood"]
    assert surveyed
    for entry, variant in surveyed:
        classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings)
        species = np.asarray(variant.species, dtype=np.int64)
        ends = {}
        for pull in (0.0, 0.02):
            xs, us, gs = classifier.quench(variant.positions.ravel()[None, :].copy(), species, pull)
            (outcome,) = classifier.classify_block(xs, us, gs, species)
            assert outcome.kind == KNOWN
            ends[pull] = entry.all_minima()[[(m.index, m.variant) for m in entry.all_minima()]
                                            .index((outcome.index, outcome.variant))]
        assert ends[0.0] is variant
        sibling = ends[0.02]
        assert sibling is not variant and sibling.certificate == variant.certificate
        assert pairs_inside(sibling.positions, sibling.species) == pairs_inside(variant.positions, species) + 1


def test_merged_blocks_keep_each_minimums_earliest_copy(catalog_12_6):
    from enumerate.neighbourhood import NeighbourhoodResult
    a, b = catalog_12_6.entries[(3, 3)].clusters[:2]
    one = NeighbourhoodResult(10, {(0, 0)}, [a], 1, first_copy={(0, 0): 3, ("new", 0): 5})
    two = NeighbourhoodResult(10, {(0, 0), (1, 0)}, [b, a], 1,
                              first_copy={(0, 0): 1, (1, 0): 4, ("new", 0): 3, ("new", 1): 2})
    merged = merge_neighbourhood(catalog_12_6.settings, [one, two])
    assert merged.new_minima == [a, b]
    assert merged.first_copy == {(0, 0): 1, (1, 0): 4, ("new", 0): 2, ("new", 1): 3}


def test_mode_displacements_move_along_each_normal_mode_both_ways(catalog_12_6):
    from landscape.potentials.hessian import hessian
    entry = catalog_12_6.entries[(3, 3)]
    species = np.asarray(entry.clusters[0].species, dtype=np.int64)
    tables = catalog_12_6.potential.tables()
    minima = np.array([c.positions.ravel() for c in entry.clusters[:3]])
    amplitudes = (0.3, 0.9)
    starts = mode_displacements(minima, species, tables, amplitudes)
    D = minima.shape[1]
    assert starts.shape == (3 * (D - 3) * 2 * len(amplitudes), D)
    moves = starts.reshape(3, D - 3, 2 * len(amplitudes), D) - minima[:, None, None, :]
    # lengths a, +a then -a, amplitude by amplitude
    lengths = np.linalg.norm(moves, axis=-1)
    assert np.allclose(lengths, np.array([0.3, 0.3, 0.9, 0.9])[None, None, :])
    assert np.allclose(moves[:, :, 0], -moves[:, :, 1]) and np.allclose(moves[:, :, 2], 3 * moves[:, :, 0])
    for i, x in enumerate(minima):
        units = moves[i, :, 0] / 0.3                      # (2N - 3, 2N)
        assert np.allclose(units @ units.T, np.eye(D - 3), atol=1e-10)
        # off the rigid-body modes: no net translation, no rotation about the centroid
        xy = x.reshape(-1, 2) - x.reshape(-1, 2).mean(axis=0)
        rotation = np.column_stack([-xy[:, 1], xy[:, 0]]).ravel()
        for rigid in (np.tile([1.0, 0.0], D // 2), np.tile([0.0, 1.0], D // 2), rotation):
            assert np.allclose(units @ rigid, 0.0, atol=1e-8)
        # each is an eigenvector of the Hessian, and its largest component is positive
        H = hessian(x, species, *tables)
        curvature = np.einsum("kd,de,ke->k", units, H, units)
        assert np.allclose(H @ units.T, units.T * curvature, atol=1e-6 * np.abs(H).max())
        assert np.all(units[np.arange(D - 3), np.argmax(np.abs(units), axis=1)] > 0)
    assert mode_displacements(minima, species, tables, ()).shape == (0, D)


def test_the_mode_survey_finds_a_removed_cluster_the_same_for_every_seed(catalog_12_6):
    """No Gaussian copies, basin hopping of one step, no quenches: the normal-mode displacements
    alone; they do not draw, so the seed changes nothing they find."""
    def check(seed):
        catalog, entry, removed = without_cluster(catalog_12_6)
        before = len(entry.all_minima())
        record = run_completeness(catalog, [entry], HoppingSettings(steps=1, chains=1, seed=seed),
                                  survey=SurveySettings(steps=1, quenches=0, perturbations=0,
                                                        mode_amplitudes=(0.6, 1.2)))[0].record
        found = sorted((c.certificate, round(c.energy, 12)) for c in entry.all_minima()
                       if c.found_by == "neighbourhood")
        return removed, before, record, found

    removed, before, r, found = check(1)
    assert removed.certificate in {cert for cert, _ in found}
    assert r["nbhd_mode_amplitudes"] == [0.6, 1.2] and r["nbhd_trials"] == r["nbhd_mode_trials"]
    assert r["nbhd_mode_trials"] >= before * (2 * 6 - 3) * 2 * 2
    assert r["saturation_nbhd_minima"] == [] or r["saturation_nbhd_minima"][-1] == 0
    assert check(5)[3] == found
