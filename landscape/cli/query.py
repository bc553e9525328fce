"""clusters query: one row per cluster, as a table, JSON (with positions) or CSV."""
from __future__ import annotations

import csv
import io
import json
import sys

from landscape.cli._common import format_table

KEYS = ["n", "composition", "index", "energy_per_bubble", "n_contacts", "class", "ambiguous", "certificate"]
TS_KEYS = ["n", "composition", "ts", "energy", "negative_eigenvalue", "from", "to", "barrier_from", "barrier_to",
           "degenerate", "rearrangement", "found_by"]


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5)")
    p.add_argument("--n", type=int, default=None, help="only clusters of this size N")
    p.add_argument("--composition", default=None, help="only this composition, e.g. 3S3L")
    p.add_argument("--class", dest="klass", default=None, help="isostatic, hyperstatic or hypostatic")
    p.add_argument("--sample", default=None,
                   help="add this sample's probability and stderr columns (needs --composition)")
    p.add_argument("--transition-states", action="store_true",
                   help="one row per stored transition state instead (clusters connect)")
    p.add_argument("--format", default="table", choices=["table", "json", "csv"], help="output format (default table)")


def run(args) -> int:
    from landscape.storage.addresses import one_entry, select_entries
    from landscape.storage.hdf5 import read_catalog
    from landscape.identity.contacts import HYPERSTATIC, HYPOSTATIC, ISOSTATIC
    from landscape.errors import InputError
    from landscape.views.export import cluster_record, transition_state_record

    catalog = read_catalog(args.catalog, lazy=True)
    if args.n is not None and args.n not in catalog.levels():
        raise InputError(f"N = {args.n} is not in {args.catalog} "
                         f"(it holds N = {', '.join(map(str, catalog.levels()))})")
    want = one_entry(catalog, args.composition, args.catalog) if args.composition else None
    if args.klass is not None and args.klass not in (ISOSTATIC, HYPERSTATIC, HYPOSTATIC):
        raise InputError(f"--class must be isostatic, hyperstatic or hypostatic, got {args.klass!r}")
    if args.sample is not None and want is None:
        raise InputError("--sample needs --composition")
    sample = None
    if args.sample is not None:
        sample = want.sample_named(args.sample)
    keys = KEYS + (["probability", "stderr", "found_by"] if sample is not None else [])
    entries = [want] if want is not None else select_entries(catalog, args.n)
    if args.transition_states:
        keys = TS_KEYS
        records = [transition_state_record(e, k, ts) for e in entries if args.n is None or e.n == args.n
                   for k, ts in enumerate(e.transition_states, start=1)]
    else:
        records = [cluster_record(e, c, sample) for e in entries if args.n is None or e.n == args.n
                   for c in e.clusters if args.klass is None or c.contact_class == args.klass]
    if args.format == "json":
        print(json.dumps(records, indent=1))
    elif args.format == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(keys)
        for r in records:
            writer.writerow([repr(r[k]) if isinstance(r[k], float) else r[k] for k in keys])
        sys.stdout.write(buffer.getvalue())
    else:
        print(format_table(keys, [[r[k] for k in keys] for r in records]))
    return 0
