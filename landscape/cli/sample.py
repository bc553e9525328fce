"""clusters sample: cluster probabilities from one protocol, stored in the catalogue as a named sample."""
from __future__ import annotations

import time

from landscape.cli._common import add_quiet, add_seed, add_workers, format_table, progress_bar, seed, workers
from landscape.settings import CoolingSettings, EquilibriumSettings, InsertionSettings, QuenchSettings

PROTOCOLS = ["quench", "basin-hopping", "cooling", "insertion", "equilibrium"]


def add_arguments(p):
    q, c = QuenchSettings, CoolingSettings
    p.add_argument("catalog", help="catalogue file (.h5); the sample is added to it")
    p.add_argument("--protocol", required=True, choices=PROTOCOLS,
                   help="quench (random starts), basin-hopping, cooling (protocol 1), insertion (protocol 2), "
                        "equilibrium (constant-T Langevin chains with periodic quenches)")
    p.add_argument("--composition", default=None, help="the composition to sample, e.g. 3S3L (required)")
    p.add_argument("--runs", type=int, default=10000, help="quenches, or basin-hopping steps in all (default 10000)")
    add_seed(p)
    p.add_argument("--name", default=None, help="sample name (default <protocol>-seed<S>-runs<M>)")
    p.add_argument("--packing", type=float, default=None,
                   help=f"area fraction of the random box / cell (default {q.packing})")
    p.add_argument("--rate", type=float, default=None,
                   help=f"cooling/insertion: cooling rate R, 1e-4..1 (default {c.rate})")
    p.add_argument("--t0", type=float, default=None,
                   help=f"cooling/insertion: initial temperature T0, eps_LL (default {c.t0})")
    p.add_argument("--boundary", default=c.boundary, choices=["open", "closed"],
                   help=f"cooling: open or closed walls (default {c.boundary})")
    p.add_argument("--order", default=None, help="insertion: e.g. LLLSSS, random, or all (one sample per order)")
    p.add_argument("--dt", type=float, default=None, help=f"time step (default {c.dt})")
    p.add_argument("--gamma", type=float, default=None, help=f"Langevin friction (default {c.gamma})")
    p.add_argument("--pull", type=float, default=q.pull,
                   help=f"quench/basin-hopping: centroid pull during the first descent, eps_LL/sigma_LL^2 "
                        f"(default {q.pull}; 0 = none)")
    p.add_argument("--temperature", type=float, default=None, help="equilibrium: k_B T, eps_LL (default 0.1)")
    p.add_argument("--chains", type=int, default=None, help="equilibrium: independent trajectories (default 4)")
    p.add_argument("--min-classified", type=float, default=None,
                   help="refuse to store a sample with fewer classified runs than this fraction (default 0.01)")
    p.add_argument("--keep-failed", action="store_true", help="store the sample even below --min-classified")
    add_workers(p, scheduler=True)
    add_quiet(p)


def _given(args, *names) -> dict:
    return {k: getattr(args, k) for k in names if getattr(args, k) is not None}


def _store(path, catalog, entry, samples, args):
    """Merge into the file as it is now (landscape.updates); refuse samples with too few classified runs."""
    from landscape.sampling import MIN_CLASSIFIED, check_classified
    from landscape.updates import merge_samples, update_catalog

    for sample in samples.values() if not args.keep_failed else ():
        check_classified(sample, MIN_CLASSIFIED if args.min_classified is None else args.min_classified)
    certificates = [c.certificate for c in entry.clusters]
    entry.samples.update(samples)
    update_catalog(path, merge_samples(path, (entry.n_s, entry.n_l), samples, certificates), computed=catalog)


def run(args) -> int:
    from landscape.addresses import one_entry
    from landscape.catalog import read_catalog
    from landscape.errors import InputError
    from landscape.protocols import all_orders, sample_all_orders, sample_equilibrium, sample_protocol
    from landscape.sampling import check_sample_name, hopping_for_runs, sample_basin_hopping, sample_quench

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    if args.min_classified is not None and not 0 <= args.min_classified <= 1:
        raise InputError(f"--min-classified must be a fraction in [0, 1], got {args.min_classified}")
    if not 1 <= args.runs <= 10**9:
        raise InputError(f"--runs must be in [1, 1e9], got {args.runs}")
    s = seed(args)
    name = f"{args.protocol}-seed{s}-runs{args.runs}" if args.name is None else args.name
    check_sample_name(entry, name)
    n_workers = workers(args)
    pot, growth = catalog.potential, catalog.settings
    start = time.perf_counter()
    with progress_bar(args, args.runs, "run", f"{args.protocol} {entry.name}") as tick:
        if args.protocol == "quench":
            quench = QuenchSettings(**_given(args, "packing", "pull"))
            sample = sample_quench(entry, pot, growth, args.runs, s, name, quench, n_workers, progress=tick)
        elif args.protocol == "basin-hopping":
            sample = sample_basin_hopping(entry, pot, growth, hopping_for_runs(args.runs, s, args.pull), name,
                                          n_workers)
        elif args.protocol == "equilibrium":
            eq = EquilibriumSettings(**_given(args, "temperature", "chains", "dt", "gamma", "packing"))
            sample = sample_equilibrium(entry, pot, growth, eq, args.runs, s, name, n_workers)
        elif args.protocol == "cooling":
            cooling = CoolingSettings(**_given(args, "t0", "rate", "dt", "gamma", "packing", "boundary"))
            sample = sample_protocol(entry, pot, growth, cooling, args.runs, s, name, n_workers, progress=tick)
        else:
            if args.order is None:
                raise InputError("the insertion protocol needs --order (e.g. LLLSSS, random or all)")
            options = _given(args, "t0", "rate", "dt", "gamma", "packing")
            if args.order.lower() == "all":
                for o in all_orders(entry.n_s, entry.n_l):
                    check_sample_name(entry, f"{name}-{o}")
                samples = sample_all_orders(entry, pot, growth, InsertionSettings(**options), args.runs, s, name,
                                            n_workers)
                _store(args.catalog, catalog, entry, samples, args)
                print(format_table(["order", "sample", "classified", "fragmented", "not_ms", "unknown"],
                                   [[smp.parameters["order"], n, smp.classified, smp.n_fragmented, smp.n_unstable,
                                     smp.n_unknown] for n, smp in samples.items()]))
                print(f"\n{len(samples)} insertion orders of {entry.name}, {args.runs} runs each, seed {s}; "
                      f"{time.perf_counter() - start:.1f} s")
                return 0
            insertion = InsertionSettings(order=args.order, **options)
            sample = sample_protocol(entry, pot, growth, insertion, args.runs, s, name, n_workers, progress=tick)
    _store(args.catalog, catalog, entry, {name: sample}, args)
    elapsed = time.perf_counter() - start
    rows = [[c.index, c.energy_per_bubble, c.contact_class, int(k), p, e]
            for c, k, p, e in zip(entry.clusters, sample.counts, sample.probability, sample.stderr)]
    print(format_table(["index", "energy_per_bubble", "class", "count", "probability", "stderr"], rows))
    print(f"\nsample '{name}' of {entry.name}: {sample.runs} runs, {sample.classified} classified, "
          f"{sample.n_fragmented} fragmented, {sample.n_unstable} not MS, {sample.n_unknown} MS but not in the "
          f"catalogue{f', {sample.n_not_placed} not placed (cell too crowded)' if sample.n_not_placed else ''}; "
          f"seed {sample.seed}; {elapsed:.1f} s")
    return 0
