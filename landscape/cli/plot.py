"""clusters plot: figures of a catalogue (PNG, SVG or PDF)."""
from __future__ import annotations

import os
import sys

KINDS = ["energy-probability", "counts", "gallery", "potential", "probabilities", "disconnectivity", "thermo",
         "explain", "saturation", "sweep-gap", "sweep-counts", "sweep-correlation"]


def add_arguments(p):
    p.add_argument("catalog", help="catalogue file (.h5); for the sweep-* kinds the folder of a `clusters sweep`")
    p.add_argument("--kind", required=True, choices=KINDS,
                   help="gallery (every cluster of a composition), potential (pair potentials), counts (per N), "
                        "energy-probability (a sample against U/N), probabilities (several samples by index), "
                        "disconnectivity (the transition-state network; --sample colours it), thermo (p_i(T), C(T)), "
                        "explain (predictions against --sample), saturation (the completeness check's searches; "
                        "--composition, or every checked composition of --n); of a sweep's folder: sweep-gap, "
                        "sweep-counts, sweep-correlation (docs/sweeps.md)")
    p.add_argument("--composition", default=None,
                   help="the composition, e.g. 3S3L: needed by gallery, energy-probability, probabilities, "
                        "disconnectivity, thermo and explain; saturation: one composition instead of --n")
    p.add_argument("--sample", default=None,
                   help="energy-probability: the sample (default: the last by name); disconnectivity: colour by it")
    p.add_argument("--samples", default=None, help="probabilities: NAME or CATALOG:NAME, comma separated")
    p.add_argument("--with", dest="others", default=None,
                   help="counts: more catalogues (comma separated) drawn beside this one against N")
    p.add_argument("--n", type=int, default=None, help="saturation: every checked composition of this N (default: the largest checked N)")
    p.add_argument("--out", default=None, help="figure file, .png, .svg or .pdf (default "
                   "<catalog>_<composition>_<kind>.png in the current folder; the path is printed)")


def _wrote(out: str) -> int:
    print(f"wrote {out}")
    return 0


def run(args) -> int:
    from landscape.cli._common import check_figure_path
    from landscape.views import plots
    from landscape.storage.addresses import one_entry
    from landscape.storage.hdf5 import read_catalog
    from landscape.errors import InputError

    check_figure_path(args.out, "--out")
    if args.kind.startswith("sweep-") or os.path.isdir(args.catalog):   # a sweep's folder
        plots.sweep_figure(args.catalog, args.kind, out := args.out or f"{os.path.basename(args.catalog)}_{args.kind}.png")
        return _wrote(out)
    catalog = read_catalog(args.catalog)
    stem = os.path.splitext(os.path.basename(args.catalog))[0]
    if args.kind == "counts":
        out = args.out or f"{stem}_counts.png"
        others = [read_catalog(path) for path in args.others.split(",")] if args.others else []
        plots.class_counts([catalog] + others, out)
        return _wrote(out)
    if args.kind == "saturation":
        from enumerate.check_record import checked_entries, shown_curves
        chosen = [one_entry(catalog, args.composition, args.catalog)] if args.composition else None
        checks = [(e, shown_curves(e)) for e in checked_entries(catalog, args.catalog, args.n, chosen)]
        plots.saturation(catalog, checks, out := args.out or f"{stem}_saturation.png")
        return _wrote(out)
    if args.kind == "potential":
        out = args.out or f"{stem}_potential.png"
        plots.pair_potentials(catalog, out)
        return _wrote(out)
    entry = one_entry(catalog, args.composition, args.catalog)
    if args.kind == "disconnectivity":
        entry.require_transition_states()
        colour = entry.sample_named(args.sample) if args.sample is not None else None
        out = args.out or f"{stem}_{entry.name}_disconnectivity.png"
        dg = plots.disconnectivity_graph(catalog, entry, out, colour)
        if dg.left_out:
            print(f"not joined to cluster 1 (left out): {' '.join(map(str, dg.left_out))}")
        return _wrote(out)
    if args.kind == "thermo":
        from landscape.thermodynamics.harmonic import parse_temperatures
        out = args.out or f"{stem}_{entry.name}_thermo.png"
        plots.thermo(catalog, entry, parse_temperatures("0.01:0.5:200"), out)
        return _wrote(out)
    if args.kind == "explain":
        from landscape.thermodynamics.explain import sample_predictions
        if args.sample not in entry.samples:
            raise InputError("--kind explain needs --sample NAME of a cooling or insertion sample")
        sample = entry.samples[args.sample]
        pred, _ = sample_predictions(catalog, entry, sample, basin_sample=entry.basin_sample())
        out = args.out or f"{stem}_{entry.name}_explain.png"
        plots.explain(catalog, entry, sample, pred, out)
        return _wrote(out)
    if args.kind == "energy-probability":
        name = args.sample or max(entry.samples, default="")
        sample = entry.sample_named(name)
        out = args.out or f"{stem}_{entry.name}_energy-probability.png"
        rho, p = plots.energy_probability(catalog, entry, sample, out)
        print(f"wrote {out}\nSpearman rank correlation of probability with U/N: rho = {rho:.3f}, p-value = {p:.3g} "
              f"(clusters seen at least once in sample '{name}')")
        return 0
    if args.kind == "probabilities":
        if not args.samples:
            raise InputError("--kind probabilities needs --samples NAME,NAME or CATALOG:NAME,...")
        series = []
        for spec in args.samples.split(","):
            path, _, sname = spec.rpartition(":")
            other = read_catalog(path) if path else catalog
            if (entry.n_s, entry.n_l) not in other.entries:
                raise InputError(f"{path} has no composition {entry.name}")
            oe = other.entries[(entry.n_s, entry.n_l)]
            if sname not in oe.samples:
                raise InputError(f"no sample {sname!r} in {entry.name} of {path or args.catalog}")
            series.append((other, oe, oe.samples[sname]))
        out = args.out or f"{stem}_{entry.name}_probabilities.png"
        plots.probabilities(catalog, entry, series, out)
        return _wrote(out)
    out = args.out or f"{stem}_{entry.name}_gallery.png"
    if len(entry.clusters) > plots.GALLERY_LARGE:
        seconds, size = plots.gallery_cost(entry)
        print(f"note: a gallery of {len(entry.clusters)} clusters: about {seconds:.0f} s and "
              f"{size / 1e6:.0f} MB as PNG; `clusters html` shows them page by page", file=sys.stderr)
    plots.gallery(catalog, entry, out)
    return _wrote(out)
