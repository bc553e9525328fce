"""clusters explain: each cluster's measured probability beside the equilibrium, basin-volume and
kinetic predictions, with how well each agrees."""
from __future__ import annotations

from landscape.cli._common import format_table


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) with transition states")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--sample", required=True, help="the measured sample (a cooling protocol: its T0 and R are used)")
    p.add_argument("--basin-sample", default="quench", help="the random-quench sample for the basin volumes "
                                                            "(default quench; left out if absent)")
    p.add_argument("--t0", type=float, default=None, help="override the sample's T0")
    p.add_argument("--rate", type=float, default=None, help="override the sample's cooling rate")


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.thermodynamics.explain import agreement, cooling_parameters, predictions
    from landscape.transitions.network import barriers_to_global_minimum
    from landscape.settings import CoolingSettings

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    sample = entry.sample_named(args.sample)
    t0, rate = cooling_parameters(sample, args.t0, args.rate)
    CoolingSettings(t0=t0, rate=rate)
    basin = entry.samples.get(args.basin_sample)
    pred = predictions(entry, catalog.potential, t0, rate, basin)
    barriers = barriers_to_global_minimum(entry)
    names = list(pred)
    rows = [[c.index, c.energy_per_bubble, c.contact_class, float(sample.probability[c.index - 1]),
             float(sample.stderr[c.index - 1])] + [float(pred[k][c.index - 1]) for k in names]
            + [barriers.get(c.index, "apart")] for c in entry.clusters]
    print(f"# {entry.name} of {args.catalog}: sample '{args.sample}' ({sample.protocol}, {sample.classified} "
          f"classified runs), T0 = {t0:g}, R = {rate:g}")
    print(format_table(["index", "energy_per_bubble", "class", "measured", "stderr"] + names + ["barrier_to_1"], rows))
    print()
    metrics = [[k, a.total_variation, a.spearman_rho, f"{a.spearman_p:.3g}", f"{a.chi2_p:.3g}", a.bins]
               for k, a in ((k, agreement(sample, pred[k])) for k in names)]
    print(format_table(["prediction", "total_variation", "spearman_rho", "spearman_p", "chi2_p", "chi2_bins"],
                       metrics))
    return 0
