"""clusters kinetics: the master equation on the transition-state network, cooled from T0 to 0."""
from __future__ import annotations

from landscape.cli._common import format_table
from landscape.settings import BASIN_SAMPLE, CoolingSettings


def add_arguments(p):
    c = CoolingSettings
    p.add_argument("catalog", help="catalogue file (.h5) with transition states")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--rate", type=float, default=c.rate, help=f"cooling rate R, 1e-4..1 (default {c.rate:g})")
    p.add_argument("--t0", type=float, default=c.t0, help=f"initial temperature, eps_LL (default {c.t0:g})")
    p.add_argument("--start", default="equilibrium", choices=["equilibrium", "basin"],
                   help="initial distribution: harmonic equilibrium at T0 (default) or a quench sample's")
    p.add_argument("--basin-sample", default=BASIN_SAMPLE,
                   help=f"with --start basin: the random-quench sample (default: the one named {BASIN_SAMPLE}, "
                        "else the largest quench-protocol sample)")


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.thermodynamics.harmonic import anneal, occupation

    CoolingSettings(t0=args.t0, rate=args.rate)       # the same ranges as protocol 1
    catalog = read_catalog(args.catalog)
    entry = one_entry(catalog, args.composition, args.catalog)
    entry.require_transition_states()
    basin = None
    if args.start == "basin":
        sample = entry.basin_sample(args.basin_sample)
        if sample is None:
            from landscape.errors import InputError
            raise InputError(f"--start basin needs a random-quench sample of {entry.name}; none is stored "
                             f"(clusters sample {args.catalog} --composition {entry.name} --protocol quench)")
        basin = sample.probability
    eq = occupation(entry, [args.t0], catalog.settings.zero_tol)[0]
    final = anneal(entry, catalog.potential, args.t0, args.rate, args.start, catalog.settings.zero_tol, basin=basin)
    rows = [[c.index, c.energy_per_bubble, c.contact_class, float(eq[c.index - 1]), float(final[c.index - 1])]
            for c in entry.clusters]
    print(format_table(["index", "energy_per_bubble", "class", "p_equilibrium_T0", "p_after_cooling"], rows))
    print(f"\nmaster equation over {len(entry.all_minima())} minima and {len(entry.transition_states)} transition "
          f"states of {entry.name}, harmonic TST rates, T from {args.t0:g} to 0 at R = {args.rate:g}, start: "
          f"{args.start}; escape to fragments is not in the network (compare with the runs that stayed whole)")
    return 0
