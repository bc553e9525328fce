"""Thermodynamics and kinetics cost: clusters thermo and kinetics for every composition of a catalogue.

    python benchmarks/thermo.py [--catalog lj12-6_jkr]

Times the harmonic occupation and heat capacity at 50 temperatures and the annealed master
equation (T0 = 0.2, R = 0.1) for every composition that has transition states.
"""
from __future__ import annotations

import argparse
import time

from landscape.storage.hdf5 import read_catalog, resolve_catalog
from landscape.thermodynamics.harmonic import anneal, heat_capacity, occupation


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default="lj12-6_jkr")
    args = ap.parse_args()
    catalog = read_catalog(resolve_catalog(args.catalog))
    entries = [e for n in catalog.levels() for e in catalog.at(n) if e.connect and len(e.clusters)]
    T = [0.01 + 0.01 * k for k in range(50)]
    t = time.perf_counter()
    for e in entries:
        occupation(e, T)
        heat_capacity(e, T)
    thermo = time.perf_counter() - t
    t = time.perf_counter()
    for e in entries:
        anneal(e, catalog.potential, 0.2, 0.1)
    kinetics = time.perf_counter() - t
    minima = sum(len(e.all_minima()) for e in entries)
    ts = sum(len(e.transition_states) for e in entries)
    print(f"# {args.catalog}: {len(entries)} compositions with transition states, {minima} minima, {ts} TS")
    print(f"{'what':<44} {'wall s':>7}")
    print(f"{'thermo (p_i(T), C(T), 50 temperatures)':<44} {thermo:7.2f}")
    print(f"{'kinetics (master equation, T0 0.2, R 0.1)':<44} {kinetics:7.2f}")
    print(f"{'together':<44} {thermo + kinetics:7.2f}")


if __name__ == "__main__":
    main()
