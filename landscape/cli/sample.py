"""clusters sample: cluster probabilities from one protocol, stored in the catalogue as a named sample."""
from __future__ import annotations

import time

from landscape.cli._common import add_quiet, add_seed, add_workers, format_table, progress_bar, seed, workers
from landscape.settings import MIN_CLASSIFIED, SAMPLING_OPTIONS, CoolingSettings, EquilibriumSettings, QuenchSettings

PROTOCOLS = list(SAMPLING_OPTIONS)


def add_arguments(p):
    q, c, e = QuenchSettings, CoolingSettings, EquilibriumSettings
    p.add_argument("catalog", help="catalogue file (.h5); the sample is added to it")
    p.add_argument("--protocol", required=True, choices=PROTOCOLS,
                   help="quench (random starts), basin-hopping, cooling (protocol 1), insertion (protocol 2), "
                        "equilibrium (constant-T Langevin chains with periodic quenches)")
    p.add_argument("--composition", default=None, help="the composition to sample, e.g. 3S3L (required)")
    p.add_argument("--runs", type=int, default=10000, help="quenches, or basin-hopping steps in all (default 10000)")
    add_seed(p)
    p.add_argument("--name", default=None, help="sample name (default <protocol>-seed<S>-runs<M>)")
    p.add_argument("--packing", type=float, default=None,
                   help=f"quench/cooling/insertion: area fraction of the random box / cell (default {q.packing})")
    p.add_argument("--rate", type=float, default=None,
                   help=f"cooling/insertion: cooling rate R, 1e-4..1 (default {c.rate})")
    p.add_argument("--t0", type=float, default=None,
                   help=f"cooling/insertion: initial temperature T0, eps_LL (default {c.t0})")
    p.add_argument("--boundary", default=None, choices=["open", "closed"],
                   help=f"cooling: open or closed walls (default {c.boundary})")
    p.add_argument("--order", default=None, help="insertion: e.g. LLLSSS, random, or all (one sample per order)")
    p.add_argument("--dt", type=float, default=None, help=f"time step (default {c.dt})")
    p.add_argument("--gamma", type=float, default=None, help=f"Langevin friction (default {c.gamma})")
    p.add_argument("--pull", type=float, default=None,
                   help=f"quench/basin-hopping: centroid pull during the first descent, eps_LL/sigma_LL^2 "
                        f"(default {q.pull}; 0 = none)")
    p.add_argument("--temperature", type=float, default=None, help=f"equilibrium: k_B T, eps_LL (default {e.temperature:g})")
    p.add_argument("--chains", type=int, default=None, help=f"equilibrium: independent trajectories (default {e.chains})")
    p.add_argument("--replicas", type=int, default=None,
                   help=f"equilibrium: replica exchange with this many temperatures, geometric from --temperature "
                        f"to --t-max, in each chain (default {e.replicas}: none)")
    p.add_argument("--t-max", dest="t_max", type=float, default=None,
                   help=f"equilibrium: the top of the replica ladder, eps_LL (default {e.t_max:g})")
    p.add_argument("--container-margin", type=float, default=None,
                   help=f"equilibrium: radius of the container about the centre of mass beyond the widest "
                        f"catalogued cluster, sigma_LL (default {e.container_margin:g})")
    p.add_argument("--min-classified", type=float, default=None,
                   help=f"refuse to store a sample with fewer classified runs than this fraction (default {MIN_CLASSIFIED:g})")
    p.add_argument("--keep-failed", action="store_true", help="store the sample even below --min-classified")
    add_workers(p, scheduler=True)
    add_quiet(p)


def _store(path, catalog, entry, samples, args):
    """Merge into the file as it is now (landscape.storage.updates); refuse samples with too few classified runs."""
    from landscape.sampling.quench import check_classified
    from landscape.storage.updates import merge_samples, update_catalog

    for sample in samples.values() if not args.keep_failed else ():
        check_classified(sample, MIN_CLASSIFIED if args.min_classified is None else args.min_classified)
    certificates = [c.certificate for c in entry.clusters]
    entry.samples.update(samples)
    update_catalog(path, merge_samples(path, (entry.n_s, entry.n_l), samples, certificates), computed=catalog)


def run(args) -> int:
    from landscape.errors import InputError
    from landscape.sampling.run import run_protocol
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog

    catalog = read_catalog(args.catalog, lazy=True)
    entry = one_entry(catalog, args.composition, args.catalog)
    if args.min_classified is not None and not 0 <= args.min_classified <= 1:
        raise InputError(f"--min-classified must be a fraction in [0, 1], got {args.min_classified}")
    s = seed(args)
    options = {k: getattr(args, k) for k in sorted({o for opts in SAMPLING_OPTIONS.values() for o in opts})}
    start = time.perf_counter()
    with progress_bar(args, args.runs, "run", f"{args.protocol} {entry.name}") as tick:
        samples = run_protocol(entry, catalog.potential, catalog.settings, args.protocol, args.runs, s, args.name,
                               options, workers(args), progress=tick)
    _store(args.catalog, catalog, entry, samples, args)
    elapsed = time.perf_counter() - start
    if len(samples) > 1:                         # insertion --order all
        print(format_table(["order", "sample", "classified", "fragmented", "not_ms", "unknown"],
                           [[smp.parameters["order"], n, smp.classified, smp.n_fragmented, smp.n_unstable,
                             smp.n_unknown] for n, smp in samples.items()]))
        print(f"\n{len(samples)} insertion orders of {entry.name}, {args.runs} runs each, seed {s}; {elapsed:.1f} s")
        return 0
    (name, sample), = samples.items()
    rows = [[c.index, c.energy_per_bubble, c.contact_class, int(k), p, e]
            for c, k, p, e in zip(entry.clusters, sample.counts, sample.probability, sample.stderr)]
    print(format_table(["index", "energy_per_bubble", "class", "count", "probability", "stderr"], rows))
    print(f"\nsample '{name}' of {entry.name}: {sample.runs} runs, {sample.classified} classified, "
          f"{sample.n_fragmented} fragmented, {sample.n_unstable} not MS, {sample.n_unknown} MS but not in the "
          f"catalogue{f', {sample.n_not_placed} not placed (cell too crowded)' if sample.n_not_placed else ''}; "
          f"seed {sample.seed}; {elapsed:.1f} s")
    if "swap_acceptance" in sample.parameters:
        p = sample.parameters
        print(f"replica exchange: ladder {', '.join(f'{t:g}' for t in p['ladder'])}; swap acceptance "
              f"{', '.join(f'{a:.2f}' for a in p['swap_acceptance'])}; {p['round_trips']} round trips "
              "(a walker from the lowest temperature to the highest and back) while sampling, after a burn-in of "
              f"{', '.join(str(b) for b in p['burn_in_rounds'])} rounds (until every walker had been at the top)")
        print("C(T) / k_B from the replicas' energy fluctuations: "
              + ", ".join(f"{c:.2f}" + ("" if e != e else f" +/- {e:.2f}")
                          for c, e in zip(p["heat_capacity"], p["heat_capacity_stderr"])))
        if -1 in p["burn_in_rounds"]:
            print("warning: in some chains a walker never reached the top of the ladder within the burn-in "
                  "limit; the sample may remember its start (raise --t-max or --replicas)")
    return 0
