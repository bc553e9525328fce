"""clusters rates: first-passage times and rate constants between clusters, by graph transformation."""
from __future__ import annotations

import json

from landscape.cli._common import add_seed, format_table, seed


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5) with transition states (clusters connect)")
    p.add_argument("--composition", required=True, help="the composition, e.g. 3S3L")
    p.add_argument("--from", dest="source", required=True, help="cluster index, or a comma list (a set)")
    p.add_argument("--to", dest="target", required=True, help="cluster index, or a comma list (a set)")
    p.add_argument("--temperatures", default="0.1", help="k_B T in eps_LL: one value, a comma list or "
                                                         "FIRST:LAST:COUNT (default 0.1)")
    p.add_argument("--format", default="table", choices=["table", "json"], help="output format (default table)")
    p.add_argument("--kmc", type=int, default=0, metavar="TRAJECTORIES",
                   help="also the forward first-passage time by kinetic Monte Carlo with this many trajectories "
                        "(a stochastic check; default 0: none)")
    add_seed(p)
    p.add_argument("--committors", action="store_true",
                   help="also, at the first temperature, the probability from each other cluster of reaching "
                        "the --to set before the --from set, and the direct transition states between the sets")


def _indices(text: str, option: str) -> list[int]:
    from landscape.errors import InputError
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise InputError(f"{option} takes cluster indices separated by commas, got {text!r}") from None
    if not values or min(values) < 1:
        raise InputError(f"{option} takes cluster indices 1, 2, ..., got {text!r}")
    return values


def run(args) -> int:
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.thermodynamics.harmonic import parse_temperatures
    from landscape.errors import InputError
    from landscape.thermodynamics.rates import (committors, direct_rates, first_passage, first_passage_kmc,
                                                first_passage_linear, members, network)

    catalog = read_catalog(args.catalog, lazy=True)
    entry = one_entry(catalog, args.composition, args.catalog)
    source, target = _indices(args.source, "--from"), _indices(args.target, "--to")
    if not 0 <= args.kmc <= 10**7:
        raise InputError(f"--kmc must be in [0, 1e7] trajectories, got {args.kmc}")
    rows, first = [], None
    for T in parse_temperatures(args.temperatures):
        net = network(entry, catalog.potential, float(T))
        first = first or net
        a, b = members(net, source), members(net, target)
        forward, backward = first_passage(net, a, b), first_passage(net, b, a)
        try:
            linear = first_passage_linear(net, a, b)
        except Exception:                     # a singular system: the cross-check is left out
            linear = float("nan")
        balance = forward.rate_nss * forward.p_source / (backward.rate_nss * backward.p_source)
        rows.append({"T": float(T), "mfpt_forward": forward.mfpt, "mfpt_backward": backward.mfpt,
                     "k_nss_forward": forward.rate_nss, "k_nss_backward": backward.rate_nss,
                     "k_mfpt_forward": forward.rate, "p_from": forward.p_source, "p_to": backward.p_source,
                     "mfpt_forward_linear_solve": linear, "detailed_balance": balance})
        if args.kmc:
            rows[-1]["mfpt_forward_kmc"], rows[-1]["kmc_stderr"] = first_passage_kmc(net, a, b, args.kmc, seed(args))
    extra = {}
    if args.committors:
        net, T0 = first, rows[0]["T"]
        q = committors(net, members(net, source), members(net, target))
        best = {}
        for (index, variant), value in zip(net.keys, q):       # a cluster's own minimum, not its variants
            if variant == 0:
                best[index] = value
        extra = {"T": T0, "committors": {str(i): float(v) for i, v in sorted(best.items())},
                 "direct": [{"from": a, "to": b, "barrier": e, "k": k}
                            for a, b, e, k in direct_rates(entry, catalog.potential, source, target, T0)]}
    if args.format == "json":
        print(json.dumps({"passages": rows, **({"at_first_temperature": extra} if extra else {})}, indent=1))
        return 0
    keys = list(rows[0])
    print(f"# {entry.name} of {args.catalog}: from {args.source} to {args.target} (forward) and back, "
          "by graph transformation over the stored transition states (HTST rates)")
    print(format_table(keys, [[f"{r[k]:.6g}" for k in keys] for r in rows]))
    print("\nmfpt: mean first-passage time (the start set in local equilibrium); k_nss: rate constant that obeys "
          "detailed balance (k_nss p = k_nss' p', the last column is their ratio); mfpt_forward_linear_solve: the "
          "same by a dense solve of the master equation, which loses its digits at low T")
    if extra:
        print(f"\n# at T = {extra['T']:g}: committor q = probability of reaching {args.target} before {args.source}")
        print(format_table(["cluster", "q"], [[i, f"{v:.6g}"] for i, v in extra["committors"].items()]))
        print(f"\n# transition states leading directly from {args.source} to {args.target}"
              + ("" if extra["direct"] else ": none"))
        if extra["direct"]:
            print(format_table(["from", "to", "barrier", "k"],
                               [[d["from"], d["to"], f"{d['barrier']:.6g}", f"{d['k']:.6g}"] for d in extra["direct"]]))
    return 0
