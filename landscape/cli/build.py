"""clusters build: grow every MS cluster up to --nmax and write the catalogue."""
from __future__ import annotations

import argparse
import os
import sys
import time

from landscape.cli._common import (COMPLETE_HEADERS, add_hopping_options, add_quiet, add_workers, counts_table,
                                   hopping_settings, progress_wanted, survey_settings, workers)
from landscape.composition import NMAX_LIMIT
from landscape.updates import Checkpoints

AUTO_COMPLETE_FROM = 8   # growth alone misses clusters from N = 7 on; at 8 and above the check is the default


def add_arguments(p):
    p.add_argument("--potential", default="12,6", help="exponents m,n of the generalised LJ potential (default 12,6)")
    p.add_argument("--mixing", default="jkr", help="energy mixing rule: jkr (default), uniform, cubic")
    p.add_argument("--ratio", type=float, default=1.4, help="size ratio sigma_L/sigma_S, >= 1 (default 1.4)")
    p.add_argument("--cutoff", default="2.5", help="cutoff in units of sigma_ij, or 'none' (default 2.5)")
    p.add_argument("--nmax", type=int, default=None,
                   help=f"largest cluster size, 2..{NMAX_LIMIT} (default 7, or the largest of --compositions)")
    p.add_argument("--compositions", default=None,
                   help="'all' (default) or a comma list such as 3S3L,2S4L (their ancestors are built too)")
    add_workers(p, scheduler=True)
    p.add_argument("--out", default=None, help="catalogue path (default catalogs/<potential name>.h5)")
    add_quiet(p)
    p.add_argument("--fresh", action="store_true",
                   help="grow everything again and replace --out (its completeness results and samples are dropped)")
    p.add_argument("--complete", action=argparse.BooleanOptionalAction, default=None,
                   help=f"check each size for minima growth missed (basin hopping, random quenches, the "
                        f"neighbourhood survey) before the next size grows from it (default: on when N >= "
                        f"{AUTO_COMPLETE_FROM})")
    add_hopping_options(p)


def run(args) -> int:
    from enumerate.completeness import run_completeness
    from landscape.cli.complete import completeness_report
    from enumerate.grow import grow, planned
    from landscape.addresses import parse_compositions
    from landscape.catalog import default_path, read_catalog
    from landscape.errors import InputError
    from landscape.potential import Potential, parse_cutoff, parse_exponents
    from landscape.settings import GrowthSettings
    from landscape.updates import chain, check_writable, merge_build, merge_completeness, update_catalog

    m, n = parse_exponents(args.potential)
    potential = Potential(m, n, args.mixing, args.ratio, parse_cutoff(args.cutoff))
    compositions = parse_compositions(args.compositions)
    nmax = args.nmax
    if nmax is None:
        nmax = max(a + b for a, b in compositions) if compositions else 7
    if not 2 <= nmax <= NMAX_LIMIT:
        raise InputError(f"--nmax must be between 2 and {NMAX_LIMIT}, got {nmax}")
    for a, b in compositions or []:
        if a + b > nmax:
            raise InputError(f"composition {a}S{b}L has N = {a + b} > --nmax {nmax}")
    n_workers = workers(args)
    complete = args.complete if args.complete is not None else nmax >= AUTO_COMPLETE_FROM
    if complete and args.complete is None:
        print(f"N = {nmax} >= {AUTO_COMPLETE_FROM}: each size is checked for minima growth missed before the next "
              "grows (--no-complete to skip)", file=sys.stderr)
    # made (and so checked) even when no check runs: a bad check option is refused either way
    hopping, survey = hopping_settings(args), survey_settings(args)
    settings = GrowthSettings()
    out = args.out or default_path(potential)
    reuse = None
    if os.path.exists(out):
        existing = read_catalog(out)  # InputError if it is not a catalogue: never overwritten
        if not args.fresh:
            if existing.potential != potential or existing.settings != settings:
                raise InputError(f"{out} holds a catalogue with other parameters ({existing.potential}); "
                                 "choose another --out or remove it")
            reuse = existing
    plan = planned(nmax, compositions)
    held = sum(k in reuse.entries for k in plan) if reuse is not None else 0
    unchecked = sum(1 for k in plan if k in reuse.entries and not reuse.entries[k].completeness) if held else 0
    if held < len(plan) or args.fresh or (complete and unchecked):
        check_writable(out)      # before the work, not after it
    if 0 < held < len(plan) or (complete and unchecked):
        print(f"resuming: {out} already holds {held} of the {len(plan)} compositions planned"
              + (f", {unchecked} of them not yet checked" if complete and unchecked else "")
              + ("; growing the rest" if held < len(plan) else "; checking those"), file=sys.stderr)
    start = time.perf_counter()
    checks, checked = [], []
    checkpoints = Checkpoints(out, args.fresh, checks)

    def check_level(catalog, n):
        def keep(check):             # every check reaches the file by the next checkpoint
            checks.append(check)
            checkpoints(catalog)
        todo = [e for e in catalog.at(n) if e.clusters and not e.completeness]
        run_completeness(catalog, todo, hopping, n_workers, progress_wanted(args), survey, after_each=keep)
        checked.extend(todo)

    catalog = grow(potential, nmax, compositions, settings, n_workers, reuse=reuse, progress=progress_wanted(args),
                   checkpoint=checkpoints, after_level=check_level if complete else None)
    # the grown compositions the file lacks, then every check's record and minima for those it
    # holds (reused, or written by a checkpoint before their check); a record already there is not repeated
    merges = [merge_build(out, catalog, fresh=args.fresh and not checkpoints.writes), merge_completeness(out, checks)]
    written = update_catalog(out, chain(*merges), computed=catalog, check_parameters=False)  # merge_build checks
    if written is None and checkpoints.writes:
        written = read_catalog(out)              # the last checkpoint wrote everything
    elapsed = time.perf_counter() - start
    print(counts_table(written or catalog))
    if checks:
        print("\ncompleteness check:")
        print(completeness_report(checked, checks, hopping, survey))
    grown = sum(e.stats.get("minimisations", 0) for k, e in catalog.entries.items()
                if reuse is None or k not in reuse.entries)
    if written is None:
        print(f"\n{out} already held every requested composition: nothing grown, the file is untouched "
              "(use --fresh to grow again, or --out for a new file)")
        return 0
    print(f"\nwrote {out}  ({potential.name()}, N <= {written.nmax}; "
          f"{grown} minimisations in {elapsed:.1f} s"
          f"{', reused ' + str(len(reuse.entries)) + ' compositions' if reuse else ''})")
    return 0
