"""clusters sample: cluster probabilities from one protocol, stored in the catalogue as a named sample."""
from __future__ import annotations

import time

from landscape.cli._common import add_quiet, add_seed, add_workers, format_table, progress_wanted, seed, workers
from landscape.settings import CoolingSettings, InsertionSettings, QuenchSettings

PROTOCOLS = ["quench", "basin-hopping", "cooling", "insertion"]


def add_arguments(p):
    q, c = QuenchSettings, CoolingSettings
    p.add_argument("catalog", help="catalogue file (.h5); the sample is added to it")
    p.add_argument("--protocol", required=True, choices=PROTOCOLS,
                   help="quench (random starts), basin-hopping, cooling (protocol 1), insertion (protocol 2)")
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
    add_workers(p)
    add_quiet(p)


def _given(args, *names) -> dict:
    return {k: getattr(args, k) for k in names if getattr(args, k) is not None}


def _check_name(entry, name):
    from landscape.errors import InputError
    if "/" in name or not name.strip() or name.strip() in (".", ".."):
        raise InputError(f"sample name {name!r} is not allowed (no '/', not empty, not '.' or '..')")
    if name in entry.samples:
        raise InputError(f"{entry.name} already has a sample named {name!r}; choose another --name")


def run(args) -> int:
    from landscape.addresses import one_entry
    from landscape.catalog import read_catalog, write_catalog
    from landscape.errors import InputError
    from landscape.protocols import all_orders, sample_all_orders, sample_protocol
    from landscape.sampling import hopping_for_runs, sample_basin_hopping, sample_quench

    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    if not 1 <= args.runs <= 10**9:
        raise InputError(f"--runs must be in [1, 1e9], got {args.runs}")
    s = seed(args)
    name = args.name or f"{args.protocol}-seed{s}-runs{args.runs}"
    _check_name(entry, name)
    n_workers = workers(args)
    pot, growth = catalog.potential, catalog.settings
    bar = None
    if progress_wanted(args):
        from tqdm import tqdm
        bar = tqdm(total=args.runs, unit="run", desc=f"{args.protocol} {entry.name}", leave=False)
    tick = (lambda k: bar.update(min(k, bar.total - bar.n))) if bar is not None else None
    start = time.perf_counter()
    try:
        if args.protocol == "quench":
            quench = QuenchSettings(**_given(args, "packing", "pull"))
            sample = sample_quench(entry, pot, growth, args.runs, s, name, quench, n_workers, progress=tick)
        elif args.protocol == "basin-hopping":
            sample = sample_basin_hopping(entry, pot, growth, hopping_for_runs(args.runs, s, args.pull), name,
                                          n_workers)
        elif args.protocol == "cooling":
            cooling = CoolingSettings(**_given(args, "t0", "rate", "dt", "gamma", "packing", "boundary"))
            sample = sample_protocol(entry, pot, growth, cooling, args.runs, s, name, n_workers, progress=tick)
        else:
            if args.order is None:
                raise InputError("the insertion protocol needs --order (e.g. LLLSSS, random or all)")
            options = _given(args, "t0", "rate", "dt", "gamma", "packing")
            if args.order.lower() == "all":
                for o in all_orders(entry.n_s, entry.n_l):
                    _check_name(entry, f"{name}-{o}")
                samples = sample_all_orders(entry, pot, growth, InsertionSettings(**options), args.runs, s, name,
                                            n_workers)
                entry.samples.update(samples)
                write_catalog(catalog, args.catalog)
                print(format_table(["order", "sample", "classified", "fragmented", "not_ms", "unknown"],
                                   [[smp.parameters["order"], n, smp.classified, smp.n_fragmented, smp.n_unstable,
                                     smp.n_unknown] for n, smp in samples.items()]))
                print(f"\n{len(samples)} insertion orders of {entry.name}, {args.runs} runs each, seed {s}; "
                      f"{time.perf_counter() - start:.1f} s")
                return 0
            insertion = InsertionSettings(order=args.order, **options)
            sample = sample_protocol(entry, pot, growth, insertion, args.runs, s, name, n_workers, progress=tick)
    finally:
        if bar is not None:
            bar.close()
    entry.samples[name] = sample
    write_catalog(catalog, args.catalog)
    elapsed = time.perf_counter() - start
    rows = [[c.index, c.energy_per_bubble, c.contact_class, int(k), p, e]
            for c, k, p, e in zip(entry.clusters, sample.counts, sample.probability, sample.stderr)]
    print(format_table(["index", "energy_per_bubble", "class", "count", "probability", "stderr"], rows))
    print(f"\nsample '{name}' of {entry.name}: {sample.runs} runs, {sample.classified} classified, "
          f"{sample.n_fragmented} fragmented, {sample.n_unstable} not MS, {sample.n_unknown} MS but not in the "
          f"catalogue; seed {sample.seed}; {elapsed:.1f} s")
    return 0
