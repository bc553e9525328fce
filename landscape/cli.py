"""The `clusters` command line.

    clusters build   [--potential 12,6] [--mixing jkr] [--ratio 1.4] [--cutoff 2.5|none]
                     [--nmax 7] [--compositions all|3S3L,...] [--workers K] [--out PATH]
    clusters counts  CATALOG
    clusters query   CATALOG [--n N] [--composition 3S3L] [--class CLASS] [--format table|json|csv]

Bad input: one line on stderr naming the problem, exit status 2.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys
import time

from landscape.errors import InputError

NMAX_LIMIT = 10


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(message)


def format_table(headers: list[str], rows: list[list]) -> str:
    cells = [[str(h) for h in headers]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(r[k]) for r in cells) for k in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _cell(v) -> str:
    if isinstance(v, float):
        return f"{v:.6f}"
    return str(v)


# ------------------------------------------------------------------ build

def _parse_compositions(text: str | None):
    from landscape.composition import parse_composition
    if text is None or text.strip().lower() == "all":
        return None
    return [parse_composition(t) for t in text.split(",") if t.strip()]


def cmd_build(args) -> int:
    from enumerate.grow import GrowthSettings, grow
    from landscape.catalog import default_path, read_catalog, write_catalog
    from landscape.potential import Potential, parse_cutoff, parse_exponents

    m, n = parse_exponents(args.potential)
    potential = Potential(m, n, args.mixing, args.ratio, parse_cutoff(args.cutoff))
    compositions = _parse_compositions(args.compositions)
    nmax = args.nmax
    if nmax is None:
        nmax = max(a + b for a, b in compositions) if compositions else 7
    if not 2 <= nmax <= NMAX_LIMIT:
        raise InputError(f"--nmax must be between 2 and {NMAX_LIMIT}, got {nmax}")
    for a, b in compositions or []:
        if a + b > nmax:
            raise InputError(f"composition {a}S{b}L has N = {a + b} > --nmax {nmax}")
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    settings = GrowthSettings()
    out = args.out or default_path(potential)
    reuse = None
    if os.path.exists(out):
        existing = read_catalog(out)  # InputError if it is not a catalogue: never overwritten
        if existing.potential != potential or existing.settings != settings.as_dict():
            raise InputError(f"{out} holds a catalogue with other parameters ({existing.potential}); "
                             "choose another --out or remove it")
        reuse = existing
    start = time.perf_counter()
    catalog = grow(potential, nmax, compositions, settings, args.workers, reuse=reuse,
                   progress=not args.quiet and sys.stderr.isatty())
    if reuse is not None:
        for key, entry in reuse.entries.items():
            catalog.entries.setdefault(key, entry)
    write_catalog(catalog, out)
    elapsed = time.perf_counter() - start
    print(counts_table(catalog))
    grown = sum(e.stats.get("minimisations", 0) for k, e in catalog.entries.items()
                if reuse is None or k not in reuse.entries)
    print(f"\nwrote {out}  ({potential.name()}, N <= {catalog.nmax}; "
          f"{grown} minimisations in {elapsed:.1f} s"
          f"{', reused ' + str(len(reuse.entries)) + ' compositions' if reuse else ''})")
    return 0


# ------------------------------------------------------------------ counts / query

def counts_table(catalog) -> str:
    rows = []
    for n in catalog.levels():
        for e in catalog.at(n):
            c = e.class_counts()
            rows.append([n, e.name, len(e.clusters), c["isostatic"], c["hyperstatic"], c["hypostatic"],
                         len(e.variants)])
    return format_table(["N", "composition", "total", "isostatic", "hyperstatic", "hypostatic", "variants"], rows)


def cmd_counts(args) -> int:
    from landscape.catalog import read_catalog
    catalog = read_catalog(args.catalog)
    p = catalog.potential
    print(f"# {args.catalog}: LJ({p.m:g},{p.n:g}) {p.mixing} mixing, ratio {p.ratio:g}, cutoff {p.cutoff:g} sigma_ij")
    print(counts_table(catalog))
    return 0


QUERY_KEYS = ["n", "composition", "index", "energy_per_bubble", "n_contacts", "class", "certificate"]


def cmd_query(args) -> int:
    from landscape.catalog import read_catalog
    from landscape.composition import parse_composition
    from landscape.contacts import ISOSTATIC, HYPERSTATIC, HYPOSTATIC
    from landscape.potential import SPECIES_NAMES

    catalog = read_catalog(args.catalog)
    want = parse_composition(args.composition) if args.composition else None
    if args.n is not None and args.n not in catalog.levels():
        raise InputError(f"N = {args.n} is not in {args.catalog} (it holds N = {', '.join(map(str, catalog.levels()))})")
    if want is not None and want not in catalog.entries:
        raise InputError(f"composition {args.composition} is not in {args.catalog}")
    if args.klass is not None and args.klass not in (ISOSTATIC, HYPERSTATIC, HYPOSTATIC):
        raise InputError(f"--class must be isostatic, hyperstatic or hypostatic, got {args.klass!r}")
    records = []
    for n in catalog.levels():
        if args.n is not None and n != args.n:
            continue
        for e in catalog.at(n):
            if want is not None and (e.n_s, e.n_l) != want:
                continue
            for c in e.clusters:
                if args.klass is not None and c.contact_class != args.klass:
                    continue
                records.append({"n": n, "composition": e.name, "index": c.index,
                                "energy_per_bubble": c.energy_per_bubble, "n_contacts": c.n_contacts,
                                "class": c.contact_class, "certificate": c.certificate,
                                "positions": c.positions.tolist(),
                                "species": [SPECIES_NAMES[s] for s in c.species]})
    if args.format == "json":
        print(json.dumps(records, indent=1))
    elif args.format == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(QUERY_KEYS)
        for r in records:
            writer.writerow([repr(r[k]) if isinstance(r[k], float) else r[k] for k in QUERY_KEYS])
        sys.stdout.write(buffer.getvalue())
    else:
        print(format_table(QUERY_KEYS, [[r[k] for k in QUERY_KEYS] for r in records]))
    return 0


# ------------------------------------------------------------------ entry point

def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="clusters", description="Exact catalogues of mechanically stable 2D bubble clusters.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    b = sub.add_parser("build", help="grow every MS cluster up to N = nmax and write the catalogue")
    b.add_argument("--potential", default="12,6", help="exponents m,n of the generalised LJ potential (default 12,6)")
    b.add_argument("--mixing", default="jkr", help="energy mixing rule: jkr (default), uniform, cubic")
    b.add_argument("--ratio", type=float, default=1.4, help="size ratio sigma_L/sigma_S (default 1.4)")
    b.add_argument("--cutoff", default="2.5", help="cutoff in units of sigma_ij, or 'none' (default 2.5)")
    b.add_argument("--nmax", type=int, default=None, help=f"largest cluster size, 2..{NMAX_LIMIT} (default 7)")
    b.add_argument("--compositions", default=None,
                   help="'all' (default) or a comma list such as 3S3L,2S4L (their ancestors are built too)")
    b.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores); never changes the result")
    b.add_argument("--out", default=None, help="catalogue path (default catalogs/<potential name>.h5)")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.set_defaults(func=cmd_build)

    c = sub.add_parser("counts", help="table of cluster counts per N and composition")
    c.add_argument("catalog")
    c.set_defaults(func=cmd_counts)

    q = sub.add_parser("query", help="one row per cluster")
    q.add_argument("catalog")
    q.add_argument("--n", type=int, default=None)
    q.add_argument("--composition", default=None)
    q.add_argument("--class", dest="klass", default=None, help="isostatic, hyperstatic or hypostatic")
    q.add_argument("--format", default="table", choices=["table", "json", "csv"])
    q.set_defaults(func=cmd_query)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as exc:
        print(f"clusters: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("clusters: interrupted; no catalogue was changed", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
