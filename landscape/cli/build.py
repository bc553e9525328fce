"""clusters build: grow every MS cluster up to --nmax and write the catalogue."""
from __future__ import annotations

import argparse
import sys

from landscape.cli._common import (add_hopping_options, add_quiet, add_workers, counts_table,
                                   hopping_settings, progress_wanted, survey_settings, workers)
from landscape.model.composition import NMAX_LIMIT
from landscape.potentials.pair import Potential
from landscape.settings import CHECK_FROM_N, NMAX_DEFAULT


def add_arguments(p):
    d = Potential
    p.add_argument("--potential", default=f"{d.m:g},{d.n:g}",
                   help=f"exponents m,n of the generalised LJ potential (default {d.m:g},{d.n:g})")
    p.add_argument("--mixing", default=d.mixing, help=f"energy mixing rule: jkr, uniform, cubic (default {d.mixing})")
    p.add_argument("--ratio", type=float, default=d.ratio, help=f"size ratio sigma_L/sigma_S, >= 1 (default {d.ratio:g})")
    p.add_argument("--cutoff", default=f"{d.cutoff:g}", help=f"cutoff in units of sigma_ij, or 'none' (default {d.cutoff:g})")
    p.add_argument("--nmax", type=int, default=None,
                   help=f"largest cluster size, 2..{NMAX_LIMIT} (default {NMAX_DEFAULT}, or the largest of --compositions)")
    p.add_argument("--compositions", default=None,
                   help="'all' (default) or a comma list such as 3S3L,2S4L (their ancestors are built too)")
    add_workers(p, scheduler=True)
    p.add_argument("--out", default=None,
                   help="catalogue path (default: catalogs/<potential name>.h5 where there is a catalogs/ folder "
                        "here, as in a checkout; else <potential name>.h5 in the current folder)")
    add_quiet(p)
    p.add_argument("--fresh", action="store_true",
                   help="grow everything again and replace --out (its completeness results and samples are dropped)")
    p.add_argument("--complete", action=argparse.BooleanOptionalAction, default=None,
                   help=f"check each size for minima growth missed (basin hopping, random quenches, the "
                        f"neighbourhood survey) before the next size grows from it (default: on when N >= "
                        f"{CHECK_FROM_N})")
    add_hopping_options(p)


def run(args) -> int:
    from enumerate.build import build, plan_build
    from landscape.cli.complete import completeness_report
    from landscape.potentials.pair import parse_cutoff, parse_exponents
    from landscape.storage.addresses import parse_compositions
    from landscape.storage.hdf5 import default_path

    m, n = parse_exponents(args.potential)
    potential = Potential(m, n, args.mixing, args.ratio, parse_cutoff(args.cutoff))
    out = args.out or default_path(potential)
    # the check's settings are made (and so checked) even when no check runs
    hopping, survey = hopping_settings(args), survey_settings(args)
    plan = plan_build(out, potential, args.nmax, parse_compositions(args.compositions), args.complete, args.fresh)
    n_workers = workers(args)
    if plan.complete and args.complete is None:
        print(f"N = {plan.nmax} >= {CHECK_FROM_N}: each size is checked for minima growth missed before the next "
              "grows (--no-complete to skip)", file=sys.stderr)
    if plan.resuming:
        print(f"resuming: {out} already holds {plan.held} of the {plan.planned} compositions planned"
              + (f", {plan.unchecked} of them not yet checked" if plan.complete and plan.unchecked else "")
              + ("; growing the rest" if plan.held < plan.planned else "; checking those"), file=sys.stderr)
    result = build(plan, potential, hopping, survey, args.fresh, n_workers, progress_wanted(args))
    print(counts_table(result.written or result.catalog))
    if result.checks:
        print("\ncompleteness check:")
        print(completeness_report(result.checked, result.checks, hopping, survey))
    if result.written is None:
        print(f"\n{out} already held every requested composition: nothing grown, the file is untouched "
              "(use --fresh to grow again, or --out for a new file)")
        return 0
    reused = plan.reuse
    print(f"\nwrote {out}  ({potential.name()}, N <= {result.written.nmax}; "
          f"{result.minimisations} minimisations in {result.seconds:.1f} s"
          f"{', reused ' + str(len(reused.entries)) + ' compositions' if reused else ''})")
    return 0
