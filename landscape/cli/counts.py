"""clusters counts: the number of clusters per N and composition, by contact class."""
from __future__ import annotations

from enumerate.check_record import REPORT_HEADERS, report_rows
from landscape.cli._common import counts_table, format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--checks", action="store_true",
                   help="also the evidence of the strongest completeness check stored with each composition (the most "
                        "trials, the latest among equals) "
                        "(the table 'clusters complete' prints when it runs; checks stored before saturation "
                        "curves existed are named, not tabulated), and the graph-side certificate of each "
                        "composition 'clusters certify' has run on")


def run(args) -> int:
    from landscape.storage.hdf5 import read_catalog

    catalog = read_catalog(args.catalog)
    p = catalog.potential
    print(f"# {args.catalog}: LJ({p.m:g},{p.n:g}) {p.mixing} mixing, ratio {p.ratio:g}, cutoff {p.cutoff:g} sigma_ij")
    print(counts_table(catalog))
    if args.checks:
        from enumerate.check_record import shown_curves
        entries = [e for n in catalog.levels() for e in catalog.at(n)]
        checked = [(e, shown_curves(e)) for e in entries]
        checked = [(e, r) for e, r in checked if r]
        older = [e.name for e in entries if e.completeness and not shown_curves(e)]
        if older:
            print(f"\n# {len(older)} compositions hold only checks from before saturation curves were "
                  f"stored (basin hopping alone), not shown: {' '.join(older)}")
        if not checked:
            print("\n# no completeness check with saturation curves stored; run 'clusters complete' "
                  "(or a build with --complete)")
        else:
            print(f"\n# the strongest completeness check of each of {len(checked)} compositions (most trials) "
                  "(columns as 'clusters complete' prints them: minima = catalogued minima before that check; "
                  "*_last_new = the trial of each search's last first reach of a minimum, basin hopping's a step "
                  "within a chain; *_tail = minima first reached in the last fifth of the trials)")
            print(format_table(REPORT_HEADERS, report_rows([e for e, _ in checked], [r for _, r in checked])))
        certified = [e for e in entries if e.graph_certificate]
        if certified:
            from landscape.cli.certify import HEADERS, certificate_rows
            print(f"\n# the graph-side certificate of {len(certified)} compositions ('clusters certify'; columns as "
                  "it prints them)")
            print(format_table(HEADERS, certificate_rows(certified, [e.graph_certificate for e in certified])))
    return 0
