"""clusters sweep: one catalogue per (m, n) x mixing x size ratio, and the table of them all."""
from __future__ import annotations

import sys
import time

from landscape.cli._common import add_quiet, add_seed, add_workers, format_table, progress_bar, seed, workers


def add_arguments(p):
    from landscape.analysis.sweep import SweepGrid
    g = SweepGrid()
    p.add_argument("--out", required=True, help="folder of the sweep: one catalogue per grid point, sweep.csv, "
                                                "sweep.json (created; a rerun builds only the missing points)")
    p.add_argument("--potentials", nargs="+", default=[f"{m},{n}" for m, n in g.potentials],
                   help="exponent pairs m,n (default " + " ".join(f"{m},{n}" for m, n in g.potentials) + ")")
    p.add_argument("--mixing", default=",".join(g.mixings),
                   help=f"comma list of mixing rules: jkr, cubic, uniform (default {','.join(g.mixings)})")
    p.add_argument("--ratios", default="1.0:2.0:11",
                   help="size ratios sigma_L/sigma_S: FIRST:LAST:COUNT or a comma list (default 1.0:2.0:11)")
    p.add_argument("--cutoff", default=str(g.cutoff), help=f"cutoff in sigma_ij, or 'none' (default {g.cutoff:g})")
    p.add_argument("--nmax", type=int, default=g.nmax, help=f"largest cluster size, 2..8 (default {g.nmax})")
    p.add_argument("--compositions", default=None, help="'all' (default) or a comma list such as 3S3L,2S4L")
    p.add_argument("--sample", choices=["quench"], default=None,
                   help="also sample every composition of every point (quench probabilities, Spearman rho)")
    p.add_argument("--runs", type=int, default=1000, help="with --sample: runs per composition (default 1000)")
    add_seed(p)
    add_workers(p, scheduler=True)
    add_quiet(p)


def run(args) -> int:
    from landscape.analysis.sweep import SweepGrid, parse_ratios, run_sweep, sweep_rows, write_table
    from landscape.potentials.pair import parse_cutoff, parse_exponents
    from landscape.storage.addresses import parse_compositions

    compositions = parse_compositions(args.compositions)
    grid = SweepGrid(tuple(parse_exponents(t) for t in args.potentials),
                     tuple(dict.fromkeys(m.strip() for m in args.mixing.split(",") if m.strip())),
                     parse_ratios(args.ratios), parse_cutoff(args.cutoff), args.nmax,
                     tuple(compositions) if compositions else None,
                     args.runs if args.sample else 0, seed(args))
    points = grid.points()
    start = time.perf_counter()
    with progress_bar(args, len(points), "point", "sweep") as tick:
        done = run_sweep(grid, args.out, workers(args), progress=(lambda path: tick(1)) if tick else None)
        built, kept, extended = done.built, done.kept, done.extended
        if tick:
            tick(len(kept))
    if kept:
        print(f"{len(kept)} of {len(points)} grid points already in {args.out}: kept; built the other "
              f"{len(built)}", file=sys.stderr)
    if extended:
        print(f"{len(extended)} grid point file(s) in {args.out} held part of the grid's work (another grid's "
              f"compositions, no check, or no sample): extended, keeping what they held", file=sys.stderr)
    rows = sweep_rows(grid, args.out, done.read)
    csv_path, json_path = write_table(rows, grid, args.out)
    shown = [r for r in rows if r.composition == "3S3L"] or [r for r in rows if r.N == grid.nmax]
    print(format_table(["m,n", "mixing", "ratio", "composition", "total", "iso", "hyper", "hypo", "gap_closed",
                        "gap_open", "spearman_rho"],
                       [[f"{r.m:g},{r.n:g}", r.mixing, r.ratio, r.composition, r.total, r.isostatic, r.hyperstatic,
                         r.hypostatic, "-" if r.gap_closed is None else r.gap_closed,
                         "-" if r.gap_open is None else r.gap_open,
                         "-" if r.spearman_rho is None else r.spearman_rho] for r in shown]))
    print(f"\n{len(points)} grid points ({len(built)} built, {len(kept)} kept) in {args.out}; every composition in "
          f"{csv_path} and {json_path}; {time.perf_counter() - start:.1f} s.  Figures: clusters plot {args.out} "
          "--kind sweep-gap | sweep-counts | sweep-correlation")
    return 0
