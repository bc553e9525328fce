"""Every sampling protocol behind one call: what `clusters sample` runs.

run_protocol checks the request (the protocol, the number of runs, the sample names, and
that every option given is one the protocol uses), builds the protocol's settings from the
options given (the rest are the settings' defaults) and runs it.
"""
from __future__ import annotations

from landscape.errors import InputError
from landscape.model.records import CompositionEntry, Sample
from landscape.potentials.pair import Potential
from landscape.sampling.protocols import all_orders, sample_all_orders, sample_equilibrium, sample_protocol
from landscape.sampling.quench import check_sample_name, hopping_for_runs, sample_basin_hopping, sample_quench
from landscape.settings import (SAMPLING_OPTIONS, CoolingSettings, EquilibriumSettings, GrowthSettings,
                                InsertionSettings, QuenchSettings)

MAX_RUNS = 10**9
OPTIONS = SAMPLING_OPTIONS
PROTOCOLS = tuple(OPTIONS)


def default_name(protocol: str, seed: int, runs: int) -> str:
    return f"{protocol}-seed{seed}-runs{runs}"


def run_protocol(entry: CompositionEntry, potential: Potential, settings: GrowthSettings, protocol: str,
                 runs: int, seed: int, name: str | None = None, options: dict | None = None, workers: int = 1,
                 progress=None) -> dict[str, Sample]:
    """Run `protocol` on `entry` and return {name: Sample}: one sample, or with insertion order
    'all' one per distinct order, named NAME-ORDER.  options: {option: value} of OPTIONS[protocol]
    (None values are ignored); settings: the catalogue's GrowthSettings; progress(k): k more runs done."""
    if protocol not in OPTIONS:
        raise InputError(f"unknown protocol {protocol!r} (choose from {', '.join(PROTOCOLS)})")
    if not 1 <= runs <= MAX_RUNS:
        raise InputError(f"--runs must be in [1, 1e9], got {runs}")
    given = {k: v for k, v in (options or {}).items() if v is not None}
    unused = [k for k in given if k not in OPTIONS[protocol]]
    if unused:
        raise InputError(f"--{unused[0].replace('_', '-')} is not used by --protocol {protocol} "
                         f"(it takes: {', '.join('--' + o for o in OPTIONS[protocol])})")
    name = default_name(protocol, seed, runs) if name is None else name
    check_sample_name(entry, name)
    if protocol == "quench":
        return {name: sample_quench(entry, potential, settings, runs, seed, name, QuenchSettings(**given), workers,
                                    progress=progress)}
    if protocol == "basin-hopping":
        hopping = hopping_for_runs(runs, seed, given.get("pull", QuenchSettings.pull))
        return {name: sample_basin_hopping(entry, potential, settings, hopping, name, workers)}
    if protocol == "equilibrium":
        return {name: sample_equilibrium(entry, potential, settings, EquilibriumSettings(**given), runs, seed, name,
                                         workers)}
    if protocol == "cooling":
        return {name: sample_protocol(entry, potential, settings, CoolingSettings(**given), runs, seed, name, workers,
                                      progress=progress)}
    order = given.pop("order", None)
    if order is None:
        raise InputError("the insertion protocol needs --order (e.g. LLLSSS, random or all)")
    if order.lower() == "all":
        for o in all_orders(entry.n_s, entry.n_l):
            check_sample_name(entry, f"{name}-{o}")
        return sample_all_orders(entry, potential, settings, InsertionSettings(**given), runs, seed, name, workers)
    return {name: sample_protocol(entry, potential, settings, InsertionSettings(order=order, **given), runs, seed,
                                  name, workers, progress=progress)}
