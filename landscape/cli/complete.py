"""clusters complete: the completeness check of a catalogue (basin hopping, random quenches, the
neighbourhood survey)."""
from __future__ import annotations

from enumerate.check_record import REPORT_HEADERS, report_rows
from landscape.cli._common import (add_hopping_options, add_quiet, add_selection, add_workers,
                                   format_table, hopping_settings, progress_wanted, survey_settings,
                                   workers)


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5); rewritten with what the check adds and records")
    add_selection(p)
    add_hopping_options(p)
    add_workers(p, scheduler=True)
    add_quiet(p)


def run(args) -> int:
    from enumerate.completeness import run_completeness
    from landscape.storage.addresses import select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import merge_completeness, update_catalog

    catalog = read_catalog(args.catalog, lazy=True)
    entries = select_entries(catalog, args.n, args.composition)
    hopping, survey = hopping_settings(args), survey_settings(args)
    checks = run_completeness(catalog, entries, hopping, workers(args), progress_wanted(args), survey)
    update_catalog(args.catalog, merge_completeness(args.catalog, checks), computed=catalog)
    print(completeness_report(entries, checks, hopping, survey))
    return 0


def completeness_report(entries, checks, hopping, survey) -> str:
    """The table of a check, the catalogued clusters basin hopping missed, and the legend."""
    lines = [format_table(REPORT_HEADERS, report_rows(entries, [c.record for c in checks]))]
    for e, c in zip(entries, checks):
        if c.record["unvisited_clusters"]:
            lines.append(f"{e.name}: catalogued clusters basin hopping did not visit: {c.record['unvisited_clusters']}")
    found = sum(len(c.new_minima) for c in checks)
    lines.append(f"\n{'no minimum outside the catalogue was found' if not found else f'{found} new minima added'}; "
                 + (f"budget: {survey.effort:g} trials of basin hopping and of the quenches per catalogued minimum (at least "
                    f"{survey.MIN_TRIALS})" if survey.steps is None or survey.quenches is None else "fixed budget")
                 + f", basin hopping in {hopping.chains} chains, quenches at packing {survey.packing}"
                 + (f", neighbourhood survey: {survey.perturbations} Gaussian displacements (std "
                    f"{survey.perturbation_step:g}, pull {survey.perturbation_pull:g}) of each minimum"
                    if survey.perturbations else ", neighbourhood survey: no Gaussian displacements")
                 + (" and its normal-mode displacements by +/-" + ",".join(f"{a:g}" for a in survey.mode_amplitudes)
                    + " sigma_LL (for the (12,6) well)" if survey.mode_amplitudes else " and no normal-mode displacements")
                 + f"; every trial's L-BFGS hands over to Newton at max|grad| < {survey.newton_from:g}.\n"
                 "minima = catalogued minima (clusters and variants) before the check; *_reached = how many of "
                 "them each search reached; *_new = minima it added (q_new: those basin hopping did not find; "
                 "nb_new: those neither of the others found); "
                 "*_last_new = the trial at which the search last reached a minimum it had not reached before "
                 "(basin hopping: step within a chain), of all trials; *_tail = distinct minima first reached in "
                 "the last fifth of the trials (0 = flat: saturated as far as the search shows); saturation curves: "
                 "clusters plot --kind saturation")
    return "\n".join(lines)
