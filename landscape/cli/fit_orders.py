"""clusters fit-orders: non-negative weights of insertion-order samples that best reproduce a target."""
from __future__ import annotations

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) holding insertion-order samples")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--target", required=True, help="CSV of cluster index, probability (normalised here)")
    p.add_argument("--prefix", default=None, help="use only the order samples whose names start with this")


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.coordinates import read_target
    from landscape.errors import InputError
    from landscape.sampling.protocols import fit_order_weights

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    samples = [smp for smp in entry.samples.values() if smp.protocol == "insertion"
               and smp.parameters.get("order") not in (None, "random")
               and (args.prefix is None or smp.name.startswith(args.prefix))]
    if not samples:
        raise InputError(f"{entry.name} has no insertion-order samples; run 'clusters sample --protocol insertion "
                         f"--order all' first")
    target = read_target(args.target, len(entry.clusters))
    w, rms, fitted = fit_order_weights(samples, target)
    print(format_table(["order", "sample", "weight"],
                       [[smp.parameters["order"], smp.name, wk] for smp, wk in zip(samples, w)]))
    print(f"\nrms deviation from the target: {rms:.6f}\n")
    print(format_table(["index", "target", "fitted"], [[k + 1, t, fv] for k, (t, fv) in enumerate(zip(target, fitted))]))
    return 0
