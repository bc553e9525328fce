"""clusters certify: completeness from the graph side (every candidate contact graph, realised)."""
from __future__ import annotations

import os

from landscape.cli._common import (add_quiet, add_seed, add_selection, add_workers, format_table, progress_bar,
                                   seed, workers)
from landscape.errors import InputError
from landscape.settings import CertifySettings


def add_arguments(p):
    d = CertifySettings
    p.add_argument("catalog", help="catalogue file (.h5); the record of each composition (and any minimum "
                                   "found) is written into it")
    add_selection(p, composition_help=f"one or a comma list, e.g. 3S3L,2S4L (default: every composition "
                                      f"with N <= {d.nmax}, or of --n)")
    p.add_argument("--embeddings", type=int, default=d.embeddings,
                   help=f"random drawings of each candidate graph (default {d.embeddings})")
    p.add_argument("--details", default=None,
                   help="also write one CSV row per candidate graph: composition, label, contacts, rigid, "
                        "outcome, drawings with the graph, catalogued minima reached with it, the most frequent "
                        "other minimum reached")
    add_seed(p, d.seed)
    add_workers(p, scheduler=True)
    add_quiet(p)


HEADERS = ["N", "composition", "connected", "uncrowded", "planar", ">=2N-3", "rigid", "catalogued", "new",
           "other_graph", "not_ms", "not_drawn", "clusters", "graph_candidate", "reached"]


def certificate_rows(entries, records) -> list[list]:
    """One row per composition's record (the columns of HEADERS)."""
    rows = []
    for e, r in zip(entries, records):
        planar = r["graphs_planar"] if r["planarity_applied"] else "-"
        rows.append([e.n, e.name, r["graphs_connected"], r["graphs_uncrowded"], planar, r["graphs_iso_or_more"],
                     r["graphs_rigid"], r["outcome_catalogued"], r["outcome_new"], r["outcome_other_graph"],
                     r["outcome_not_ms"], r["outcome_not_drawn"], r["clusters"], r["clusters_among_candidates"],
                     r["clusters_reached"]])
    return rows


LEGEND = ("connected = connected S/L-coloured graphs of the composition (up to isomorphism); uncrowded = those "
          "in which every bubble's contacts fit around it; planar = those also planar (the candidates; '-': "
          "crossing contacts not ruled out for this potential, planarity not used); >=2N-3 and rigid = "
          "candidates with at least 2N - 3 contacts and the generically rigid ones (counted, not pruned: "
          "hypostatic clusters are held by non-contact pairs); catalogued / new / other_graph / not_ms / "
          "not_drawn = what each candidate's drawings relaxed to (a catalogued minimum with its graph, a new "
          "one with its graph, only minima with other graphs, nothing MS, or no drawing had the graph); "
          "clusters = catalogued clusters; graph_candidate = of them, those whose contact graph is a "
          "candidate (all, or the pruning is wrong); reached = those reached from their own graph")


def write_details(path: str, entries, results) -> None:
    """One row per candidate graph (enumerate.certify.Realisation), written atomically."""
    import csv
    from landscape.storage.atomic import atomic_file
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["composition", "label", "contacts", "rigid", "outcome", "drawn", "reached", "other"])
        for e, r in zip(entries, results):
            for g in r.realisations:
                reached = " ".join(f"{i}" + (f"v{v}" if v else "") for i, v in g.reached)
                out.writerow([e.name, g.label, g.contacts, int(g.rigid), g.outcome, g.drawn, reached, g.other])


def run(args) -> int:
    from enumerate.certify import certify
    from landscape.storage.addresses import select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import merge_certificate, update_catalog
    from landscape.settings import CERTIFY_NMAX

    settings = CertifySettings(embeddings=args.embeddings, seed=seed(args))
    if args.details and not os.path.isdir(os.path.dirname(os.path.abspath(args.details))):
        raise InputError(f"--details: no such folder {os.path.dirname(args.details)!r}")
    catalog = read_catalog(args.catalog, lazy=True)
    if args.n is not None and args.n > CERTIFY_NMAX:
        raise InputError(f"--n {args.n}: contact graphs are enumerated for N <= {CERTIFY_NMAX}")
    entries = select_entries(catalog, args.n, args.composition)
    if args.n is None and args.composition is None:
        entries = [e for e in entries if e.n <= settings.nmax]
    too_big = sorted({e.name for e in entries if e.n > CERTIFY_NMAX})
    if too_big:
        raise InputError(f"contact graphs are enumerated for N <= {CERTIFY_NMAX}; {', '.join(too_big)} is larger")
    if not entries:
        raise InputError(f"{args.catalog} holds no composition with N <= {settings.nmax} to certify")
    with progress_bar(args, len(entries), "composition", "graph certificate") as tick:
        results = certify(catalog, entries, settings, workers(args),
                          progress=(lambda _: tick(1)) if tick else None)
    if args.details:
        write_details(args.details, entries, results)
    merge = merge_certificate(args.catalog, results)
    update_catalog(args.catalog, merge, computed=catalog)
    records = [r.record for r in results]
    print(format_table(HEADERS, certificate_rows(entries, records)))
    for e, r in zip(entries, records):
        if r["missing_graphs"]:
            print(f"{e.name}: catalogued clusters whose contact graph is not a candidate (the pruning is wrong): "
                  f"{', '.join(str(c.index) for c in e.clusters if c.certificate in r['missing_graphs'])}")
        if r["clusters_not_reached"]:
            print(f"{e.name}: catalogued clusters not reached from their own graph in {settings.embeddings} "
                  f"drawings: {', '.join(map(str, r['clusters_not_reached']))}")
    added = len(merge.added)
    print(f"\n{'no minimum outside the catalogue was found' if not added else f'{added} new minima added (found_by = graphs)'}; "
          f"{settings.embeddings} drawings per candidate, seed {settings.seed}.\n" + LEGEND)
    return 0
