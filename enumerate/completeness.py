"""The completeness check: independent searches over every composition, adding what growth missed.

For each composition:
  1. basin hopping (landscape.sampling.basin): chains of perturb-minimise-accept steps
     started from the catalogued clusters;
  2. random quenches (landscape.sampling.quench's quench protocol: uniform random
     starts in a square box at a stated packing, the centroid pull, minimise):
     a search that does not start from the catalogue at all;
  3. the neighbourhood survey (enumerate.neighbourhood, when the budget asks for it):
     every catalogued minimum displaced a fixed number of times, and every new
     minimum in turn.
Every MS minimum a search reaches that is not catalogued is added (found_by =
basin_hopping; quench when only the quenches reached it; neighbourhood when only
the survey did) and the composition renumbered (landscape.model.records.add_minima).

The evidence stored with the composition (entry.completeness, the complete_*
attributes of the file; complete_history keeps every check): each method's
settings, how many catalogued minima it reached, what it added, the trial at
which it last reached a minimum it had not reached before, and its saturation
curve: distinct minima reached (catalogued or new) against trials, on at most
SATURATION_POINTS trials.  A search that has saturated keeps reaching only
minima it has seen; a curve still rising at its end says the search was too
short.  The union: minima before and after, added by each method, and the
catalogued minima neither basin hopping nor the quenches reached.  The neighbourhood
survey starts from every catalogued minimum, so it has no saturation curve; its record
(nbhd_*) holds its trials, the rounds of its closure and what it reached and added.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
from dataclasses import dataclass


from landscape.sampling.basin import ChainTask, chain_tasks, merge_chains, run_chain
from landscape.optimisation.classify import FRAGMENTED, Classifier, minimum_key
from landscape.model.records import Catalog, CompositionEntry, add_minima
from landscape.model.composition import species_array
from landscape.identity.minima_index import MinimaIndex
from enumerate.neighbourhood import NeighbourhoodBlock, merge_neighbourhood, neighbourhood_blocks, survey_block
from landscape.optimisation.warmup import compile_ahead
from landscape.parallel import Pool
from landscape.sampling.quench import quench_blocks, quench_outcomes
from landscape.settings import HoppingSettings, QuenchSettings, SurveySettings
from enumerate.check_record import saturation_curve

# the check's kernels on a first run (landscape.optimisation.warmup): basin hopping's, the block
# quench's two-lane L-BFGS (the random quenches' and the survey's), and the rest of the block quench
# then the look-up, side by side; without it each worker compiled every one of them itself
CHECK = (("hop", "batch-lbfgs", ("finish", "look-up")),)


@dataclass
class CompositionCheck:
    """What the check of one composition found: its record and the minima it added."""

    key: tuple[int, int]
    record: dict
    new_minima: list


@dataclass
class QuenchSurvey:
    """What `runs` random quenches of one composition reached."""

    runs: int
    first_seen: dict            # (index, variant) or ("new", k) -> first run (1-based) reaching it
    new_minima: list            # MS minima not in the catalogue, in order of discovery
    fragmented: int
    unstable: int

    @property
    def last_new_run(self) -> int:
        return max(self.first_seen.values(), default=0)


def survey_tasks(entry: CompositionEntry, classifier: Classifier, runs: int, seed: int,
                 quench: QuenchSettings) -> list:
    """The blocks of `runs` random quenches (the quench protocol's starts, blocks and seeds)."""
    return list(quench_blocks(classifier, species_array(entry.n_s, entry.n_l), runs, seed, quench))


def merge_survey(runs: int, settings, block_outcomes: list) -> QuenchSurvey:
    """What the blocks' outcomes (in block order) reached."""
    found = MinimaIndex.of((), settings)
    first_seen: dict = {}
    fragmented = unstable = 0
    run = 0
    for outcomes in block_outcomes:
        for o in outcomes:
            run += 1
            key, _ = minimum_key(o, found)
            if key is not None:
                first_seen.setdefault(key, run)
            elif o.kind == FRAGMENTED:
                fragmented += 1
            else:
                unstable += 1
    return QuenchSurvey(runs, first_seen, found.items, fragmented, unstable)


def run_search(task):
    """Worker: one basin-hopping chain, one block of quenches or one block of the neighbourhood
    survey (one map carries all three)."""
    if isinstance(task, ChainTask):
        return run_chain(task)
    if isinstance(task, NeighbourhoodBlock):
        return survey_block(task)
    return quench_outcomes(task)


@dataclass
class CheckPlan:
    """The searches of one composition's check, before they run: one classifier for all.
    hopping: the chains' settings with this composition's steps; quenches: its random quenches."""

    entry: CompositionEntry
    hopping: HoppingSettings
    survey: SurveySettings
    quenches: int
    quench: QuenchSettings
    chains: list
    blocks: list
    neighbourhood: list

    @property
    def tasks(self) -> list:
        return self.chains + self.blocks + self.neighbourhood


def plan_check(catalog: Catalog, entry: CompositionEntry, hopping: HoppingSettings,
               survey: SurveySettings) -> CheckPlan:
    """The check of one entry with the budget `survey` gives it: hopping.steps replaced by
    survey.steps_for, survey.quenches_for random quenches at survey.packing with hopping's pull,
    the neighbourhood survey's survey.perturbations displacements of each minimum (descending with
    survey.perturbation_pull) and along each normal mode by survey.mode_amplitudes_for the
    potential's well; all with seed
    hopping.seed and one classifier whose quenches hand over from L-BFGS to Newton at
    survey.newton_from."""
    minima = len(entry.all_minima())
    hopping = dataclasses.replace(hopping, steps=survey.steps_for(minima, hopping.chains))
    quenches = survey.quenches_for(minima)
    quench = QuenchSettings(packing=survey.packing, pull=hopping.pull)
    classifier = Classifier.for_entry(entry, catalog.potential, catalog.settings, survey.newton_from)
    chains = chain_tasks(entry, classifier, hopping)
    blocks = survey_tasks(entry, classifier, quenches, hopping.seed, quench) if quenches else []
    neighbourhood = neighbourhood_blocks(entry, classifier, survey.perturbations, survey.perturbation_step,
                                         survey.perturbation_pull, hopping.seed,
                                         survey.mode_amplitudes_for(catalog.potential.well_width()))
    return CheckPlan(entry, hopping, survey, quenches, quench, chains, blocks, neighbourhood)


def only_found_by(union: MinimaIndex, minima: list, search: str) -> list:
    """The minima not yet in `union` (added to it), marked found_by = search."""
    fresh = [c for c in minima if union.add(c)[1]]
    for c in fresh:
        c.found_by = search
    return fresh


def finish_check(catalog: Catalog, plan: CheckPlan, results: list) -> CompositionCheck:
    """Merge the results of a plan's tasks (in task order), add what they found that is not
    catalogued, and append the check's record to the entry's completeness history."""
    entry, hopping, quenches, quench = plan.entry, plan.hopping, plan.quenches, plan.quench
    n_chains, n_blocks = len(plan.chains), len(plan.blocks)
    report = merge_chains(entry, catalog.settings, hopping, results[:n_chains])
    survey = merge_survey(quenches, catalog.settings, results[n_chains:n_chains + n_blocks]) if quenches else None
    nbhd = merge_neighbourhood(catalog.settings, results[n_chains + n_blocks:]) if plan.neighbourhood else None
    known_clusters = {k[0] for k in report.visited_known}
    new = list(report.new_clusters)
    union = MinimaIndex.of(new, catalog.settings)
    quench_only = only_found_by(union, survey.new_minima if survey else [], "quench")
    neighbourhood_only = only_found_by(union, nbhd.new_minima if nbhd else [], "neighbourhood")
    new += quench_only + neighbourhood_only
    catalogued_labels = {c.certificate for c in entry.all_minima()}
    n_new_clusters = len({c.certificate for c in new} - catalogued_labels)
    n_new_variants = len(new) - sum(1 for c in new if c.certificate not in catalogued_labels)
    catalogued_before = len(entry.clusters)
    minima_before = len(entry.all_minima())
    reached_bh = report.visited_known
    reached_q = {k for k in survey.first_seen if k[0] != "new"} if survey else set()
    trials_bh, curve_bh = saturation_curve(list(report.first_seen.values()), hopping.steps)
    if new:
        add_minima(catalog, (entry.n_s, entry.n_l), new)
    record = {
        **{f"bh_{k}": v for k, v in hopping.as_dict().items()},
        "steps_total": hopping.steps * hopping.chains,
        "catalogued_clusters": catalogued_before,
        "catalogued_minima": report.catalogued,
        "visited_catalogued_clusters": len(known_clusters),
        "unvisited_clusters": " ".join(str(c.index) for c in entry.clusters if c.index not in known_clusters),
        "visited_catalogued_minima": len(report.visited_known),
        "visited_distinct_minima": len(report.first_seen),
        "last_new_step": report.last_new_step,
        "new_clusters": n_new_clusters,
        "new_variants": n_new_variants,
        "rejected_unstable_trials": report.unstable,
        "rejected_fragmented_trials": report.fragmented,
        # saturation of basin hopping: trials = steps per chain x chains
        "saturation_bh_trials": [t * hopping.chains for t in trials_bh],
        "saturation_bh_minima": curve_bh,
        "quench_runs": quenches,
        "minima_before": minima_before,
        "minima_after": minima_before + len(new),
        "added_by_basin_hopping": len(report.new_clusters),
        "added_by_quench_only": len(quench_only),
        "trial_newton_from": plan.survey.newton_from,
        "ran": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    if survey is not None:
        trials_q, curve_q = saturation_curve(list(survey.first_seen.values()), quenches)
        record.update({
            **{f"quench_{k}": v for k, v in quench.as_dict().items()},
            "quench_seed": hopping.seed,
            "quench_visited_catalogued_minima": len(reached_q),
            "quench_distinct_minima": len(survey.first_seen),
            "quench_new_minima": len(survey.new_minima),
            "quench_last_new_run": survey.last_new_run,
            "quench_fragmented_runs": survey.fragmented,
            "quench_unstable_runs": survey.unstable,
            "saturation_quench_trials": trials_q,
            "saturation_quench_minima": curve_q,
            "catalogued_reached_by_both": len(reached_bh & reached_q),
            "catalogued_reached_by_neither": minima_before - len(reached_bh | reached_q),
        })
    if nbhd is not None:
        copies_nb, curve_nb = saturation_curve(list(nbhd.first_copy.values()), plan.survey.perturbations)
        record.update({
            "nbhd_perturbations": plan.survey.perturbations,
            "nbhd_step_size": plan.survey.perturbation_step,
            "nbhd_pull": plan.survey.perturbation_pull,
            "nbhd_seed": hopping.seed,
            "nbhd_trials": nbhd.trials,
            "nbhd_mode_amplitudes": list(plan.neighbourhood[0].mode_amplitudes),
            "nbhd_mode_trials": nbhd.mode_trials,
            "nbhd_rounds": nbhd.rounds,
            "nbhd_visited_catalogued_minima": len(nbhd.reached),
            "nbhd_new_minima": len(nbhd.new_minima),
            "nbhd_unstable_trials": nbhd.unstable,
            "nbhd_fragmented_trials": nbhd.fragmented,
            "added_by_neighbourhood_only": len(neighbourhood_only),
            "saturation_nbhd_copies": copies_nb,
            "saturation_nbhd_minima": curve_nb,
        })
    entry.record_completeness(record)
    return CompositionCheck((entry.n_s, entry.n_l), record, list(new))


def plan_checks(catalog: Catalog, entries: list[CompositionEntry], hopping: HoppingSettings,
                survey: SurveySettings) -> list[CheckPlan]:
    """plan_check of each entry."""
    return [plan_check(catalog, entry, hopping, survey) for entry in entries]


def run_completeness(catalog: Catalog, entries: list[CompositionEntry], hopping: HoppingSettings,
                     workers: int = 1, progress: bool = False, survey: SurveySettings = SurveySettings(),
                     after_each=None) -> list[CompositionCheck]:
    """Basin hopping and random quenches on each entry (every composition's searches in one map),
    each with the budget `survey` gives it (hopping.steps is replaced by survey.steps_for; quenches
    by survey.quenches_for); each composition's new minima are added and its record appended to
    its completeness history, in order.
    after_each(check) is called with each composition's check as it ends (a build's checkpoint)."""
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(entries), unit="composition", desc="completeness check", leave=False)
    records = []
    plans = plan_checks(catalog, entries, hopping, survey)
    try:
        with Pool(workers) as pool:
            compile_ahead(pool, catalog.potential, CHECK)      # a first run: the kernels compile side by side
            groups = pool.map_groups(run_search, [plan.tasks for plan in plans], chunksize=None)
            for plan, results in zip(plans, groups):
                records.append(finish_check(catalog, plan, results))
                if after_each is not None:
                    after_each(records[-1])
                if bar is not None:
                    bar.update()
    finally:
        if bar is not None:
            bar.close()
    return records
