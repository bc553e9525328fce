"""clusters gap: the peripheral gap of the (12,6)-hyperstatic cluster across potentials (the paper's Fig. on delta)."""
from __future__ import annotations

import sys

from landscape.cli._common import add_workers, format_table, workers


def add_arguments(p):
    p.add_argument("--composition", default="3S3L", help="composition (default 3S3L)")
    p.add_argument("--potentials", nargs="+", default=["12,6", "15,8", "20,10", "30,50"],
                   help="exponent pairs m,n (default 12,6 15,8 20,10 30,50)")
    p.add_argument("--mixing", default="jkr", help="mixing rule (default jkr)")
    p.add_argument("--catalogs", default="catalogs", help="folder of catalogues to use (default catalogs)")
    p.add_argument("--out", default=None,
                   help="figure file (default gap_<composition>_<mixing>.png in the current folder; the path is printed)")
    add_workers(p)


def run(args) -> int:
    from landscape.analysis import gap
    from landscape.views import plots
    from landscape.storage.addresses import parse_compositions
    from landscape.errors import InputError
    from landscape.potentials.pair import Potential, parse_exponents

    keys = parse_compositions(args.composition)
    if keys is None or len(keys) != 1:
        raise InputError(f"--composition takes one composition, got {args.composition!r}")
    key = keys[0]
    n_workers = workers(args)

    def entry_for(potential):
        return gap.entry_for(potential, key, args.catalogs, n_workers, notice=lambda m: print(m, file=sys.stderr))

    ref_pot = Potential(12, 6, args.mixing)
    reference, pair = gap.reference_cluster(entry_for(ref_pot), ref_pot)
    results = []
    for text in args.potentials:
        pot = Potential(*parse_exponents(text), args.mixing)
        found = gap.follow_gap(reference, pair, entry_for(pot), pot)
        if not found:
            print(f"# ({pot.m:g},{pot.n:g}): neither the closed nor an open form of the cluster is MS", file=sys.stderr)
        results += found
    rows = [[f"({r.potential.m:g},{r.potential.n:g})", r.potential.mixing, r.potential.well_width(), r.form,
             r.index, r.delta_r, r.D, r.dS, r.dL, r.dL_over_dS, r.delta] for r in results]
    print(f"# reference: (12,6) {args.mixing} {args.composition} cluster {reference.index}, small bubbles "
          f"{pair[0]} and {pair[1]} (stored order)")
    print(format_table(["potential", "mixing", "Delta(m,n)", "form", "index", "delta_r_to_ref", "D", "dS", "dL",
                        "dL/dS", "delta"], rows))
    out = args.out or f"gap_{args.composition}_{args.mixing}.png"
    plots.gap_figure(results, f"{args.composition} cluster {reference.index}", out)
    print(f"wrote {out}")
    return 0
