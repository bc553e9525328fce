"""The `clusters` command line.

    clusters build   [--potential 12,6] [--mixing jkr] [--ratio 1.4] [--cutoff 2.5|none]
                     [--nmax 7] [--compositions all|3S3L,...] [--workers K] [--out PATH]
    clusters counts  CATALOG
    clusters query   CATALOG [--n N] [--composition 3S3L] [--class CLASS] [--sample NAME]
                     [--format table|json|csv]
    clusters complete CATALOG [--n N] [--composition ...] [--steps K] [--chains C] [--seed S]
    clusters sample  CATALOG --protocol quench|basin-hopping|cooling|insertion --composition 3S3L
                     [--runs M] [--seed S] [--name NAME] [--rate R] [--t0 T] [--boundary open|closed]
                     [--order LLLSSS|random|all]
    clusters fit-orders CATALOG --composition 3S3L --target FILE.csv
    clusters plot    CATALOG --kind energy-probability|counts|gallery|potential
                     [--composition 3S3L] [--sample NAME] [--out FILE.png|FILE.svg]
    clusters distance A B [--scale S]      A, B: CATALOG:3S3L:5 or a CSV of species,x,y
    clusters compare CATALOG_A CATALOG_B [--composition 3S3L] [--closest-to FILE.csv]
    clusters gap     --composition 3S3L --potentials 12,6 15,8 20,10 30,50 [--mixing jkr]
    clusters export  CATALOG --format extxyz|json|csv [--composition ...] --out PATH

Bad input: one line on stderr naming the problem, exit status 2.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys
import time

import numpy as np

from landscape.errors import InputError

NMAX_LIMIT = 10


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(message)


def format_table(headers: list[str], rows: list[list]) -> str:
    cells = [[str(h) for h in headers]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(r[k]) for r in cells) for k in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _cell(v) -> str:
    if isinstance(v, float):
        return f"{v:.6f}"
    return str(v)


# ------------------------------------------------------------------ build

def _parse_compositions(text: str | None):
    from landscape.composition import parse_composition
    if text is None or text.strip().lower() == "all":
        return None
    return [parse_composition(t) for t in text.split(",") if t.strip()]


def cmd_build(args) -> int:
    from enumerate.grow import GrowthSettings, grow
    from landscape.catalog import default_path, read_catalog, write_catalog
    from landscape.potential import Potential, parse_cutoff, parse_exponents

    m, n = parse_exponents(args.potential)
    potential = Potential(m, n, args.mixing, args.ratio, parse_cutoff(args.cutoff))
    compositions = _parse_compositions(args.compositions)
    nmax = args.nmax
    if nmax is None:
        nmax = max(a + b for a, b in compositions) if compositions else 7
    if not 2 <= nmax <= NMAX_LIMIT:
        raise InputError(f"--nmax must be between 2 and {NMAX_LIMIT}, got {nmax}")
    for a, b in compositions or []:
        if a + b > nmax:
            raise InputError(f"composition {a}S{b}L has N = {a + b} > --nmax {nmax}")
    workers = _workers(args)
    settings = GrowthSettings()
    out = args.out or default_path(potential)
    reuse = None
    if os.path.exists(out) and args.fresh:
        read_catalog(out)  # --fresh replaces a catalogue, never some other file
    if os.path.exists(out) and not args.fresh:
        existing = read_catalog(out)  # InputError if it is not a catalogue: never overwritten
        if existing.potential != potential or existing.settings != settings.as_dict():
            raise InputError(f"{out} holds a catalogue with other parameters ({existing.potential}); "
                             "choose another --out or remove it")
        reuse = existing
    start = time.perf_counter()
    catalog = grow(potential, nmax, compositions, settings, workers, reuse=reuse,
                   progress=not args.quiet and sys.stderr.isatty())
    if reuse is not None:
        for key, entry in reuse.entries.items():
            catalog.entries.setdefault(key, entry)
    complete_rows = None
    if args.complete:
        hopping = _hopping_settings(args)
        todo = [e for n in catalog.levels() for e in catalog.at(n) if e.clusters and not e.completeness]
        complete_rows = run_completeness(catalog, todo, hopping, workers,
                                         progress=not args.quiet and sys.stderr.isatty())
    write_catalog(catalog, out)
    elapsed = time.perf_counter() - start
    print(counts_table(catalog))
    if complete_rows is not None:
        print("\nbasin-hopping completeness check:")
        print(format_table(COMPLETE_HEADERS, complete_rows))
    grown = sum(e.stats.get("minimisations", 0) for k, e in catalog.entries.items()
                if reuse is None or k not in reuse.entries)
    if reuse is not None and grown == 0:
        print(f"\n{out} already held every requested composition: nothing grown "
              "(use --fresh to grow again, or --out for a new file)")
    print(f"\nwrote {out}  ({potential.name()}, N <= {catalog.nmax}; "
          f"{grown} minimisations in {elapsed:.1f} s"
          f"{', reused ' + str(len(reuse.entries)) + ' compositions' if reuse else ''})")
    return 0


# ------------------------------------------------------------------ counts / query

def counts_table(catalog) -> str:
    rows = []
    for n in catalog.levels():
        for e in catalog.at(n):
            c = e.class_counts()
            rows.append([n, e.name, len(e.clusters), c["isostatic"], c["hyperstatic"], c["hypostatic"],
                         len(e.variants)])
    return format_table(["N", "composition", "total", "isostatic", "hyperstatic", "hypostatic", "variants"], rows)


def cmd_counts(args) -> int:
    from landscape.catalog import read_catalog
    catalog = read_catalog(args.catalog)
    p = catalog.potential
    print(f"# {args.catalog}: LJ({p.m:g},{p.n:g}) {p.mixing} mixing, ratio {p.ratio:g}, cutoff {p.cutoff:g} sigma_ij")
    print(counts_table(catalog))
    return 0


QUERY_KEYS = ["n", "composition", "index", "energy_per_bubble", "n_contacts", "class", "certificate"]


def cmd_query(args) -> int:
    from landscape.catalog import read_catalog
    from landscape.composition import parse_composition
    from landscape.contacts import ISOSTATIC, HYPERSTATIC, HYPOSTATIC
    from landscape.potential import SPECIES_NAMES

    catalog = read_catalog(args.catalog)
    want = parse_composition(args.composition) if args.composition else None
    if args.n is not None and args.n not in catalog.levels():
        raise InputError(f"N = {args.n} is not in {args.catalog} (it holds N = {', '.join(map(str, catalog.levels()))})")
    if want is not None and want not in catalog.entries:
        raise InputError(f"composition {args.composition} is not in {args.catalog}")
    if args.klass is not None and args.klass not in (ISOSTATIC, HYPERSTATIC, HYPOSTATIC):
        raise InputError(f"--class must be isostatic, hyperstatic or hypostatic, got {args.klass!r}")
    if args.sample is not None and want is None:
        raise InputError("--sample needs --composition")
    if args.sample is not None and args.sample not in catalog.entries[want].samples:
        have = ", ".join(sorted(catalog.entries[want].samples)) or "none"
        raise InputError(f"no sample {args.sample!r} in {args.composition} (have: {have})")
    keys = QUERY_KEYS + (["probability", "stderr", "found_by"] if args.sample else [])
    records = []
    for n in catalog.levels():
        if args.n is not None and n != args.n:
            continue
        for e in catalog.at(n):
            if want is not None and (e.n_s, e.n_l) != want:
                continue
            for c in e.clusters:
                if args.klass is not None and c.contact_class != args.klass:
                    continue
                records.append({"n": n, "composition": e.name, "index": c.index,
                                "energy_per_bubble": c.energy_per_bubble, "n_contacts": c.n_contacts,
                                "class": c.contact_class, "certificate": c.certificate,
                                "positions": c.positions.tolist(),
                                "species": [SPECIES_NAMES[s] for s in c.species], "found_by": c.found_by})
                if args.sample is not None:
                    sample = e.samples[args.sample]
                    records[-1]["probability"] = float(sample.probability[c.index - 1])
                    records[-1]["stderr"] = float(sample.stderr[c.index - 1])
    if args.format == "json":
        print(json.dumps(records, indent=1))
    elif args.format == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(keys)
        for r in records:
            writer.writerow([repr(r[k]) if isinstance(r[k], float) else r[k] for k in keys])
        sys.stdout.write(buffer.getvalue())
    else:
        print(format_table(keys, [[r[k] for k in keys] for r in records]))
    return 0


# ------------------------------------------------------------------ completeness, sampling, plots

def _selected_entries(catalog, n, composition):
    from landscape.composition import parse_composition
    if composition:
        keys = [parse_composition(c) for c in composition.split(",") if c.strip()]
        for k in keys:
            if k not in catalog.entries:
                raise InputError(f"composition {k[0]}S{k[1]}L is not in the catalogue")
        return [catalog.entries[k] for k in keys]
    if n is not None and n not in catalog.levels():
        raise InputError(f"N = {n} is not in the catalogue (it holds N = {', '.join(map(str, catalog.levels()))})")
    return [e for m in catalog.levels() if n is None or m == n for e in catalog.at(m) if e.clusters]


def _hopping_settings(args):
    from landscape.basin import HoppingSettings
    for name in ("steps", "chains"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name} must be at least 1")
    if args.step_size <= 0 or args.temperature <= 0:
        raise InputError("--step-size and --temperature must be positive")
    if not 0 <= args.swap <= 1:
        raise InputError("--swap must be a probability in [0, 1]")
    if args.pull < 0:
        raise InputError("--pull must be >= 0")
    return HoppingSettings(args.steps, args.chains, args.step_size, args.temperature, args.swap, args.pull, args.seed)


def run_completeness(catalog, entries, hopping, workers, progress=False) -> list[list]:
    """Basin hopping on each entry; new minima are added (found_by = basin_hopping)."""
    import datetime as dt

    from landscape.basin import hop
    from landscape.cluster import add_minima

    rows = []
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(entries), unit="composition", desc="basin hopping", leave=False)
    for entry in entries:
        report = hop(entry, catalog.potential, catalog.settings, hopping, workers)
        known_clusters = {k[0] for k in report.visited_known}
        new = report.new_clusters
        new_labels = {c.certificate for c in new}
        catalogued_labels = {c.certificate for c in entry.all_minima()}
        n_new_clusters = len(new_labels - catalogued_labels)
        n_new_variants = len(new) - sum(1 for c in new if c.certificate not in catalogued_labels)
        catalogued_before = len(entry.clusters)
        if new:
            add_minima(catalog, (entry.n_s, entry.n_l), new)
        entry.completeness = {
            **{f"bh_{k}": v for k, v in hopping.as_dict().items()},
            "steps_total": hopping.steps * hopping.chains,
            "catalogued_clusters": catalogued_before,
            "catalogued_minima": report.catalogued,
            "visited_catalogued_clusters": len(known_clusters),
            "visited_catalogued_minima": len(report.visited_known),
            "visited_distinct_minima": len(report.first_seen),
            "last_new_step": report.last_new_step,
            "new_clusters": n_new_clusters,
            "new_variants": n_new_variants,
            "rejected_unstable_trials": report.unstable,
            "rejected_fragmented_trials": report.fragmented,
            "ran": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        }
        rows.append([entry.n, entry.name, catalogued_before, len(known_clusters), n_new_clusters,
                     n_new_variants, hopping.steps * hopping.chains, report.last_new_step])
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return rows


COMPLETE_HEADERS = ["N", "composition", "catalogued", "visited", "new", "new_variants", "steps", "last_new_step"]


def cmd_complete(args) -> int:
    from landscape.catalog import read_catalog, write_catalog
    catalog = read_catalog(args.catalog)
    entries = _selected_entries(catalog, args.n, args.composition)
    hopping = _hopping_settings(args)
    rows = run_completeness(catalog, entries, hopping, _workers(args), progress=sys.stderr.isatty())
    write_catalog(catalog, args.catalog)
    print(format_table(COMPLETE_HEADERS, rows))
    found = sum(r[4] + r[5] for r in rows)
    print(f"\n{'no minimum outside the catalogue was found' if not found else f'{found} new minima added (found_by = basin_hopping)'}; "
          f"steps per composition = {hopping.chains} chains x {hopping.steps}; "
          "last_new_step = the step (within a chain) at which the last distinct minimum was first reached")
    return 0


def _workers(args) -> int:
    w = getattr(args, "workers", None)
    if w is not None and w < 1:
        raise InputError(f"--workers must be at least 1, got {w}")
    return w or os.cpu_count() or 1


def cmd_sample(args) -> int:
    from landscape.catalog import read_catalog, write_catalog
    from landscape.sampling import sample_basin_hopping, sample_quench

    catalog = read_catalog(args.catalog)
    if not args.composition:
        raise InputError("--composition is required (e.g. --composition 3S3L)")
    (entry,) = _selected_entries(catalog, None, args.composition)
    if args.runs < 1:
        raise InputError("--runs must be at least 1")
    name = args.name or f"{args.protocol}-seed{args.seed}-runs{args.runs}"
    if "/" in name or not name.strip():
        raise InputError(f"sample name {name!r} is not allowed")
    if name in entry.samples:
        raise InputError(f"{entry.name} already has a sample named {name!r}; choose another --name")
    start = time.perf_counter()
    if args.protocol == "quench":
        args.packing = 0.3 if args.packing is None else args.packing
        if not 0 < args.packing < 0.9:
            raise InputError("--packing must be in (0, 0.9)")
        if args.pull < 0:
            raise InputError("--pull must be >= 0")
        sample = sample_quench(entry, catalog.potential, catalog.settings, args.runs, args.seed, name,
                               args.packing, args.pull, _workers(args))
    elif args.protocol == "basin-hopping":
        from landscape.basin import HoppingSettings
        chains = max(1, min(8, args.runs // 1000 or 1))
        hopping = HoppingSettings(steps=-(-args.runs // chains), chains=chains, seed=args.seed, pull=args.pull)
        sample = sample_basin_hopping(entry, catalog.potential, catalog.settings, hopping, name, _workers(args))
    else:
        from landscape.protocols import all_orders, sample_protocol
        options = dict(t0=args.t0, rate=args.rate, dt=args.dt, gamma=args.gamma, packing=args.packing)
        if args.rate is not None and not 1e-4 <= args.rate <= 1.0:
            raise InputError(f"--rate must be between 1e-4 and 1, got {args.rate}")
        if args.protocol == "insertion" and args.order and args.order.lower() == "all":
            orders = all_orders(entry.n_s, entry.n_l)
            names = [f"{name}-{o}" for o in orders]
            for n in names:
                if n in entry.samples:
                    raise InputError(f"{entry.name} already has a sample named {n!r}; choose another --name")
            rows = []
            for o, n in zip(orders, names):
                smp = sample_protocol(entry, catalog.potential, catalog.settings, "insertion", args.runs, args.seed,
                                      n, order=o, workers=_workers(args), **options)
                entry.samples[n] = smp
                rows.append([o, n, smp.classified, smp.n_fragmented, smp.n_unstable, smp.n_unknown])
            write_catalog(catalog, args.catalog)
            print(format_table(["order", "sample", "classified", "fragmented", "not_ms", "unknown"], rows))
            print(f"\n{len(orders)} insertion orders of {entry.name}, {args.runs} runs each, seed {args.seed}; "
                  f"{time.perf_counter() - start:.1f} s")
            return 0
        sample = sample_protocol(entry, catalog.potential, catalog.settings, args.protocol, args.runs, args.seed,
                                 name, order=args.order, boundary=args.boundary, workers=_workers(args), **options)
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


def cmd_plot(args) -> int:
    from landscape.catalog import read_catalog
    from landscape import plots

    catalog = read_catalog(args.catalog)
    stem = os.path.splitext(os.path.basename(args.catalog))[0]
    if args.kind == "counts":
        out = args.out or f"{stem}_counts.png"
        plots.class_counts(catalog, out)
        print(f"wrote {out}")
        return 0
    if args.kind == "potential":
        out = args.out or f"{stem}_potential.png"
        plots.pair_potentials(catalog, out)
        print(f"wrote {out}")
        return 0
    if args.out and not args.out.lower().endswith((".png", ".svg", ".pdf")):
        raise InputError(f"--out must end in .png, .svg or .pdf, got {args.out!r}")
    if not args.composition:
        raise InputError(f"--kind {args.kind} needs --composition")
    (entry,) = _selected_entries(catalog, None, args.composition)
    if args.kind == "energy-probability":
        if not entry.samples:
            raise InputError(f"{entry.name} has no sample yet; run 'clusters sample' first")
        name = args.sample or sorted(entry.samples)[-1]
        if name not in entry.samples:
            raise InputError(f"no sample {name!r} in {entry.name} (have: {', '.join(sorted(entry.samples))})")
        out = args.out or f"{stem}_{entry.name}_energy-probability.png"
        rho, p = plots.energy_probability(catalog, entry, entry.samples[name], out)
        print(f"wrote {out}\nSpearman rank correlation of probability with U/N: rho = {rho:.3f}, p-value = {p:.3g} "
              f"(clusters seen at least once in sample '{name}')")
        return 0
    if args.kind == "probabilities":
        if not args.samples:
            raise InputError("--kind probabilities needs --samples NAME,NAME or CATALOG:NAME,...")
        series = []
        for spec in args.samples.split(","):
            path, _, sname = spec.rpartition(":") if ":" in spec else ("", "", spec)
            other = read_catalog(path) if path else catalog
            if (entry.n_s, entry.n_l) not in other.entries:
                raise InputError(f"{path} has no composition {entry.name}")
            oe = other.entries[(entry.n_s, entry.n_l)]
            if sname not in oe.samples:
                raise InputError(f"no sample {sname!r} in {entry.name} of {path or args.catalog}")
            series.append((other, oe, oe.samples[sname]))
        out = args.out or f"{stem}_{entry.name}_probabilities.png"
        plots.probabilities(catalog, entry, series, out)
        print(f"wrote {out}")
        return 0
    if args.kind == "gallery":
        out = args.out or f"{stem}_{entry.name}_gallery.png"
        plots.gallery(catalog, entry, out)
        print(f"wrote {out}")
        return 0
    raise InputError(f"unknown plot kind {args.kind!r}")


def cmd_fit_orders(args) -> int:
    from landscape.catalog import read_catalog
    from landscape.protocols import fit_order_weights

    catalog = read_catalog(args.catalog)
    (entry,) = _selected_entries(catalog, None, args.composition)
    samples = [smp for smp in entry.samples.values() if smp.protocol == "insertion"
               and smp.parameters.get("order") not in (None, "random")
               and (args.prefix is None or smp.name.startswith(args.prefix))]
    if not samples:
        raise InputError(f"{entry.name} has no insertion-order samples; run 'clusters sample --protocol insertion "
                         f"--order all' first")
    target = np.zeros(len(entry.clusters))
    try:
        with open(args.target) as f:
            for number, line in enumerate(f, start=1):
                parts = [p.strip() for p in line.split(",")]
                if not line.strip() or line.startswith("#"):
                    continue
                try:
                    index, p = int(parts[0]), float(parts[1])
                except (ValueError, IndexError):
                    if number == 1:
                        continue
                    raise InputError(f"{args.target}:{number}: expected 'index,probability'") from None
                if not 1 <= index <= len(target):
                    raise InputError(f"{args.target}:{number}: cluster index {index} outside 1..{len(target)}")
                target[index - 1] = p
    except OSError as exc:
        raise InputError(f"cannot read {args.target}: {exc.strerror}") from None
    if target.sum() <= 0:
        raise InputError(f"{args.target} holds no positive probability")
    target = target / target.sum()
    w, rms, fitted = fit_order_weights(samples, target)
    print(format_table(["order", "sample", "weight"],
                       [[smp.parameters["order"], smp.name, wk] for smp, wk in zip(samples, w)]))
    print(f"\nrms deviation from the target: {rms:.6f}\n")
    print(format_table(["index", "target", "fitted"], [[k + 1, t, fv] for k, (t, fv) in enumerate(zip(target, fitted))]))
    return 0


# ------------------------------------------------------------------ structure analysis

def _cluster_spec(text: str, scale: float):
    """'CATALOG:3S3L:5' -> (positions, species, label); a CSV path -> the measured cluster."""
    from landscape.catalog import read_catalog
    from landscape.composition import parse_composition
    from landscape.distance import read_coordinates

    parts = text.rsplit(":", 2)
    if len(parts) == 3 and not text.lower().endswith(".csv"):
        path, comp, index = parts
        catalog = read_catalog(path)
        key = parse_composition(comp)
        if key not in catalog.entries:
            raise InputError(f"composition {comp} is not in {path}")
        entry = catalog.entries[key]
        try:
            k = int(index)
        except ValueError:
            raise InputError(f"cluster index must be an integer, got {index!r}") from None
        if not 1 <= k <= len(entry.clusters):
            raise InputError(f"{comp} of {path} has clusters 1..{len(entry.clusters)}, not {k}")
        c = entry.clusters[k - 1]
        return c.positions, c.species, f"{os.path.basename(path)}:{comp}:{k}"
    positions, species = read_coordinates(text, scale)
    return positions, species, text


def cmd_distance(args) -> int:
    from landscape.distance import align
    pa, sa, la = _cluster_spec(args.a, args.scale)
    pb, sb, lb = _cluster_spec(args.b, args.scale)
    al = align(pa, sa, pb, sb)
    print(f"Delta R = {al.distance:.6f} sigma_LL  ({la} vs {lb}; {'with' if al.reflected else 'without'} reflection)")
    return 0


def cmd_compare(args) -> int:
    from landscape.catalog import read_catalog
    from landscape.compare import compare_entries
    from landscape.distance import align, read_coordinates

    a = read_catalog(args.catalog_a)
    if args.closest_to:
        positions, species = read_coordinates(args.closest_to, args.scale)
        n_s = int((species == 0).sum())
        key = (n_s, len(species) - n_s)
        if key not in a.entries:
            raise InputError(f"{args.catalog_a} has no composition {n_s}S{key[1]}L for {args.closest_to}")
        entry = a.entries[key]
        ranked = sorted(((align(positions, species, c.positions, c.species).distance, c) for c in entry.clusters),
                        key=lambda t: t[0])
        print(format_table(["rank", "index", "delta_r", "energy_per_bubble", "class"],
                           [[k, c.index, d, c.energy_per_bubble, c.contact_class]
                            for k, (d, c) in enumerate(ranked, start=1)]))
        return 0
    if not args.catalog_b:
        raise InputError("compare needs two catalogues (or --closest-to FILE.csv)")
    b = read_catalog(args.catalog_b)
    keys = [k for k in a.entries if k in b.entries]
    if args.composition:
        from landscape.composition import parse_composition
        keys = [parse_composition(c) for c in args.composition.split(",")]
        for k in keys:
            if k not in a.entries or k not in b.entries:
                raise InputError(f"composition {k[0]}S{k[1]}L is not in both catalogues")
    keys.sort(key=lambda k: (sum(k), -k[0]))
    for key in keys:
        matches = compare_entries(a.entries[key], b.entries[key], args.threshold)
        ea = a.entries[key]
        names = lambda pairs, e: " ".join(f"{'SL'[e.clusters[0].species[i]]}{i}-{'SL'[e.clusters[0].species[j]]}{j}"
                                          for i, j in pairs)
        rows = [[m.status, m.index_a or "-", m.index_b or "-", m.delta_r,
                 names(m.opened, ea) or "-", names(m.closed, ea) or "-"] for m in matches]
        counts = {st: sum(m.status == st for m in matches) for st in ("same", "changed", "only-in-A", "only-in-B")}
        print(f"# {ea.name}: A = {args.catalog_a} ({len(ea.clusters)}), B = {args.catalog_b} "
              f"({len(b.entries[key].clusters)}): " + ", ".join(f"{v} {k}" for k, v in counts.items()))
        print(format_table(["status", "index_A", "index_B", "delta_r", "opened (A numbering)", "closed"], rows))
        print()
    return 0


def cmd_gap(args) -> int:
    from enumerate.grow import grow
    from landscape.catalog import default_path, read_catalog
    from landscape.composition import parse_composition
    from landscape import gap, plots
    from landscape.potential import Potential, parse_exponents

    key = parse_composition(args.composition)

    def entry_for(potential):
        path = default_path(potential, args.catalogs)
        if os.path.exists(path):
            catalog = read_catalog(path)
            if key in catalog.entries:
                return catalog.entries[key]
        print(f"# {path} not found: growing {args.composition} for {potential.name()} now", file=sys.stderr)
        return grow(potential, sum(key), [key], workers=_workers(args)).entries[key]

    ref_pot = Potential(12, 6, args.mixing)
    reference, pair = gap.reference_cluster(entry_for(ref_pot), ref_pot)
    results = []
    for text in args.potentials:
        pot = Potential(*parse_exponents(text), args.mixing)
        found = gap.follow_gap(reference, pair, entry_for(pot), pot)
        if not found:
            print(f"# ({pot.m:g},{pot.n:g}): neither the closed nor an open form of the cluster is MS", file=sys.stderr)
        results += found
    rows = [[f"({r.potential.m:g},{r.potential.n:g})", r.potential.mixing, r.potential.well_width(), r.form,
             r.index, r.delta_r, r.D, r.dS, r.dL, r.dL_over_dS, r.delta] for r in results]
    print(f"# reference: (12,6) {args.mixing} {args.composition} cluster {reference.index}, small bubbles "
          f"{pair[0]} and {pair[1]} (stored order)")
    print(format_table(["potential", "mixing", "Delta(m,n)", "form", "index", "delta_r_to_ref", "D", "dS", "dL",
                        "dL/dS", "delta"], rows))
    out = args.out or f"gap_{args.composition}_{args.mixing}.png"
    plots.gap_figure(results, f"{args.composition} cluster {reference.index}", out)
    print(f"wrote {out}")
    return 0


def cmd_export(args) -> int:
    from landscape.catalog import read_catalog
    from landscape.export import export

    catalog = read_catalog(args.catalog)
    entries = _selected_entries(catalog, args.n, args.composition)
    count = export(catalog, entries, args.format, args.out)
    print(f"wrote {count} clusters to {args.out} ({args.format})")
    return 0


# ------------------------------------------------------------------ entry point

def _add_hopping_options(p):
    p.add_argument("--steps", type=int, default=2000, help="steps per chain (default 2000)")
    p.add_argument("--chains", type=int, default=4, help="independent chains per composition (default 4)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--step-size", type=float, default=0.35, help="Gaussian displacement, sigma_LL (default 0.35)")
    p.add_argument("--temperature", type=float, default=0.3, help="Metropolis temperature, eps_LL (default 0.3)")
    p.add_argument("--swap", type=float, default=0.1, help="probability of an S<->L swap move (default 0.1)")
    p.add_argument("--pull", type=float, default=0.02, help="centroid pull before each tight minimisation (default 0.02)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="clusters", description="Exact catalogues of mechanically stable 2D bubble clusters.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    b = sub.add_parser("build", help="grow every MS cluster up to N = nmax and write the catalogue")
    b.add_argument("--potential", default="12,6", help="exponents m,n of the generalised LJ potential (default 12,6)")
    b.add_argument("--mixing", default="jkr", help="energy mixing rule: jkr (default), uniform, cubic")
    b.add_argument("--ratio", type=float, default=1.4, help="size ratio sigma_L/sigma_S (default 1.4)")
    b.add_argument("--cutoff", default="2.5", help="cutoff in units of sigma_ij, or 'none' (default 2.5)")
    b.add_argument("--nmax", type=int, default=None, help=f"largest cluster size, 2..{NMAX_LIMIT} (default 7)")
    b.add_argument("--compositions", default=None,
                   help="'all' (default) or a comma list such as 3S3L,2S4L (their ancestors are built too)")
    b.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores); never changes the result")
    b.add_argument("--out", default=None, help="catalogue path (default catalogs/<potential name>.h5)")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.add_argument("--fresh", action="store_true",
                   help="grow everything again and replace --out (its completeness results and samples are dropped)")
    b.add_argument("--complete", action="store_true", help="run the basin-hopping completeness check after growth")
    _add_hopping_options(b)
    b.set_defaults(func=cmd_build)

    c = sub.add_parser("counts", help="table of cluster counts per N and composition")
    c.add_argument("catalog")
    c.set_defaults(func=cmd_counts)

    q = sub.add_parser("query", help="one row per cluster")
    q.add_argument("catalog")
    q.add_argument("--n", type=int, default=None)
    q.add_argument("--composition", default=None)
    q.add_argument("--class", dest="klass", default=None, help="isostatic, hyperstatic or hypostatic")
    q.add_argument("--sample", default=None, help="add this sample's probability and stderr columns")
    q.add_argument("--format", default="table", choices=["table", "json", "csv"])
    q.set_defaults(func=cmd_query)

    k = sub.add_parser("complete", help="basin-hopping completeness check; adds and flags what growth missed")
    k.add_argument("catalog")
    k.add_argument("--n", type=int, default=None)
    k.add_argument("--composition", default=None, help="one or a comma list (default: all)")
    _add_hopping_options(k)
    k.add_argument("--workers", type=int, default=None)
    k.set_defaults(func=cmd_complete)

    sm = sub.add_parser("sample", help="cluster probabilities from a sampling protocol, stored as a named sample")
    sm.add_argument("catalog")
    sm.add_argument("--protocol", required=True, choices=["quench", "basin-hopping", "cooling", "insertion"])
    sm.add_argument("--composition", default=None)
    sm.add_argument("--runs", type=int, default=10000, help="quenches, or basin-hopping steps in all (default 10000)")
    sm.add_argument("--seed", type=int, default=0)
    sm.add_argument("--name", default=None, help="sample name (default <protocol>-seed<S>-runs<M>)")
    sm.add_argument("--packing", type=float, default=None,
                    help="area fraction of the random box / cell (default 0.3)")
    sm.add_argument("--rate", type=float, default=None, help="cooling/insertion: cooling rate R (default 0.1)")
    sm.add_argument("--t0", type=float, default=None, help="cooling/insertion: initial temperature T0 (default 0.2)")
    sm.add_argument("--boundary", default="open", choices=["open", "closed"], help="cooling: open (default) or closed")
    sm.add_argument("--order", default=None, help="insertion: e.g. LLLSSS, random, or all (one sample per order)")
    sm.add_argument("--dt", type=float, default=None, help="time step (default 0.005)")
    sm.add_argument("--gamma", type=float, default=None, help="Langevin friction (default 1)")
    sm.add_argument("--pull", type=float, default=0.02,
                    help="centroid pull during the first descent, eps_LL/sigma_LL^2 (default 0.02; 0 = none)")
    sm.add_argument("--workers", type=int, default=None)
    sm.set_defaults(func=cmd_sample)

    pl = sub.add_parser("plot", help="figures: energy-probability, counts")
    pl.add_argument("catalog")
    pl.add_argument("--kind", required=True,
                    choices=["energy-probability", "counts", "gallery", "potential", "probabilities"])
    pl.add_argument("--samples", default=None, help="probabilities: NAME or CATALOG:NAME, comma separated")
    pl.add_argument("--composition", default=None)
    pl.add_argument("--sample", default=None)
    pl.add_argument("--out", default=None)
    pl.set_defaults(func=cmd_plot)

    fo = sub.add_parser("fit-orders", help="weights of insertion orders that best reproduce a target")
    fo.add_argument("catalog")
    fo.add_argument("--composition", required=True)
    fo.add_argument("--target", required=True, help="CSV of cluster index, probability")
    fo.add_argument("--prefix", default=None, help="use only the order samples whose names start with this")
    fo.set_defaults(func=cmd_fit_orders)

    dist = sub.add_parser("distance", help="configuration-space distance Delta R between two clusters")
    dist.add_argument("a", help="CATALOG:COMPOSITION:INDEX or a CSV file of species,x,y")
    dist.add_argument("b")
    dist.add_argument("--scale", type=float, default=1.0, help="multiply CSV coordinates by this (to sigma_LL)")
    dist.set_defaults(func=cmd_distance)

    cp = sub.add_parser("compare", help="match clusters across two catalogues")
    cp.add_argument("catalog_a")
    cp.add_argument("catalog_b", nargs="?")
    cp.add_argument("--composition", default=None)
    cp.add_argument("--threshold", type=float, default=0.6,
                    help="largest Delta R (sigma_LL) for a 'changed' pair (default 0.6)")
    cp.add_argument("--closest-to", default=None, help="rank A's clusters by Delta R to a measured CSV cluster")
    cp.add_argument("--scale", type=float, default=1.0)
    cp.set_defaults(func=cmd_compare)

    gp = sub.add_parser("gap", help="peripheral gap of the (12,6)-hyperstatic cluster against well width")
    gp.add_argument("--composition", default="3S3L")
    gp.add_argument("--potentials", nargs="+", default=["12,6", "15,8", "20,10", "30,50"])
    gp.add_argument("--mixing", default="jkr")
    gp.add_argument("--catalogs", default="catalogs", help="folder of catalogues to use (default catalogs)")
    gp.add_argument("--out", default=None)
    gp.add_argument("--workers", type=int, default=None)
    gp.set_defaults(func=cmd_gap)

    ex = sub.add_parser("export", help="write clusters as extxyz, json or csv")
    ex.add_argument("catalog")
    ex.add_argument("--format", required=True, choices=["extxyz", "json", "csv"])
    ex.add_argument("--n", type=int, default=None)
    ex.add_argument("--composition", default=None)
    ex.add_argument("--out", required=True)
    ex.set_defaults(func=cmd_export)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as exc:
        print(f"clusters: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("clusters: interrupted; no catalogue was changed", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
