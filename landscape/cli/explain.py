"""clusters explain: each cluster's measured probability beside the equilibrium, basin-volume,
kinetic and basin-then-anneal predictions (and, for a protocol-2 sample, the assembly chain's),
with how well each agrees."""
from __future__ import annotations

from landscape.cli._common import add_seed, add_workers, format_table, seed, workers
from landscape.settings import BASIN_SAMPLE


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) with transition states")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--sample", required=True, help="the measured sample (a cooling or insertion protocol: its T0 and R are used)")
    p.add_argument("--basin-sample", default=BASIN_SAMPLE, help=f"the random-quench sample for the basin volumes "
                                                                f"(default: the one named {BASIN_SAMPLE}, else the "
                                                                "largest quench-protocol sample; left out if there "
                                                                "is none)")
    p.add_argument("--t0", type=float, default=None, help="override the sample's T0")
    p.add_argument("--rate", type=float, default=None, help="override the sample's cooling rate")
    p.add_argument("--assembly-runs", type=int, default=None,
                   help="protocol-2 samples: the assembly chain's insertions per insertion step, shared among its "
                        "states (landscape.sampling.assembly; default 2000)")
    add_seed(p)
    add_workers(p)


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.thermodynamics.explain import agreement, cooling_parameters, sample_predictions
    from landscape.transitions.network import barriers_to_global_minimum
    from landscape.settings import CoolingSettings

    if args.assembly_runs is not None and not 1 <= args.assembly_runs <= 100_000:
        from landscape.errors import InputError
        raise InputError(f"--assembly-runs must be in [1, 100000], got {args.assembly_runs}")
    catalog = read_catalog(args.catalog, lazy=True)
    entry = one_entry(catalog, args.composition, args.catalog)
    sample = entry.sample_named(args.sample)
    t0, rate = cooling_parameters(sample, args.t0, args.rate)
    CoolingSettings(t0=t0, rate=rate)
    basin = entry.basin_sample(args.basin_sample)
    pred, chain = sample_predictions(catalog, entry, sample, t0, rate, basin, args.assembly_runs, seed(args),
                                     workers(args))
    made_from = [next(iter(chain.through[j]), "-") for j in range(len(entry.clusters))] if chain else None
    barriers = barriers_to_global_minimum(entry)
    names = list(pred)
    # protocol 1's decomposition: what the collapse into the basins makes, what rearrangement moves
    moved = pred["basin_anneal"] - pred["basin"] if "basin_anneal" in pred else None
    rows = [[c.index, c.energy_per_bubble, c.contact_class, float(sample.probability[c.index - 1]),
             float(sample.stderr[c.index - 1])] + [float(pred[k][c.index - 1]) for k in names]
            + ([float(moved[c.index - 1])] if moved is not None else [])
            + [barriers.get(c.index, "apart")] + ([made_from[c.index - 1]] if made_from else []) for c in entry.clusters]
    print(f"# {entry.name} of {args.catalog}: sample '{args.sample}' ({sample.protocol}, {sample.classified} "
          f"classified runs), T0 = {t0:g}, R = {rate:g}")
    print(format_table(["index", "energy_per_bubble", "class", "measured", "stderr"] + names
                       + (["by_rearrangement"] if moved is not None else []) + ["barrier_to_1"]
                       + (["assembled_mostly_from"] if made_from else []), rows))
    if made_from:
        print(f"# assembly: chain of {chain.runs} insertions per step, seed {chain.seed}; fragmented "
              f"{chain.fragmented:.3f} predicted, {sample.n_fragmented / max(sample.runs, 1):.3f} measured; "
              f"other {chain.lost['other']:.3f}, not placed {chain.lost['not_placed']:.3f}, pruned "
              f"{chain.lost['pruned']:.3f}; errors of the chain's probabilities up to {chain.stderr.max():.3f}; "
              f"chance alone gives a total variation up to {chain.noise(sample.classified):.3f} (95 %)")
    if "basin_anneal" in pred and sample.protocol == "cooling":
        from landscape.thermodynamics.explain import evaporated_share
        moved = 0.5 * float(abs(pred["basin_anneal"] - pred["basin"]).sum())
        print(f"# basin_anneal: the gas collapses into the basins of '{basin.name}' (assembly), then "
              f"rearranges as it cools (it moves {moved:.3f} of the probability); evaporation from those "
              f"clusters while they cool (HTST, tight transition state) loses "
              f"{evaporated_share(entry, catalog.potential, t0, rate, basin):.2g} of the runs, against "
              f"{sample.n_fragmented / max(sample.runs, 1):.3f} of the sample's runs ending in pieces")
    print()
    metrics = [[k, a.total_variation, a.spearman_rho, f"{a.spearman_p:.3g}", f"{a.chi2_p:.3g}", a.bins]
               for k, a in ((k, agreement(sample, pred[k])) for k in names)]
    print(format_table(["prediction", "total_variation", "spearman_rho", "spearman_p", "chi2_p", "chi2_bins"],
                       metrics))
    return 0

