"""Figures (matplotlib, written to files; no display needed).

Figures are matplotlib.figure.Figure objects drawn straight to their file, so
importing this module chooses no backend and touches no pyplot state (a
notebook's inline backend stays as it was); the file's extension picks the
renderer when the figure is saved.
"""
from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from scipy.stats import spearmanr

from landscape.storage.atomic import atomic_file
from landscape.model.records import Catalog, CompositionEntry, Sample


def _subplots(*args, figsize=None, **kwargs):
    """pyplot.subplots without pyplot: a Figure of its own and its axes."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*args, **kwargs)

CLASS_STYLE = {"isostatic": dict(marker="o", color="tab:blue"),
               "hyperstatic": dict(marker="s", color="tab:red"),
               "hypostatic": dict(marker="^", color="tab:green")}


def _save(fig, out: str, dpi: int) -> None:
    """Write the figure atomically (the format follows out's extension): a full disk or a
    signal never leaves a partial PNG or SVG."""
    with atomic_file(out) as tmp:
        fig.savefig(tmp, dpi=dpi, format=os.path.splitext(out)[1][1:].lower() or None)


def _title(catalog: Catalog) -> str:
    p = catalog.potential
    return f"LJ({p.m:g},{p.n:g}) {p.mixing}, ratio {p.ratio:g}"


def energy_probability(catalog: Catalog, entry: CompositionEntry, sample: Sample, out: str):
    """Probability (log scale) against U/N, points labelled by cluster index.
    Returns (Spearman rho, p-value) over the clusters seen at least once."""
    e = np.array([c.energy_per_bubble for c in entry.clusters])
    p, err = sample.probability, sample.stderr
    seen = p > 0
    rho, pval = spearmanr(e[seen], p[seen]) if seen.sum() > 2 else (np.nan, np.nan)
    fig, ax = _subplots(figsize=(6, 4.5))
    for klass, style in CLASS_STYLE.items():
        mask = seen & np.array([c.contact_class == klass for c in entry.clusters])
        if mask.any():
            ax.errorbar(e[mask], p[mask], yerr=err[mask], linestyle="none", capsize=2, label=klass, **style)
    # labels alternate above/below and left/right by rank in U/N, so neighbours do not overlap
    for rank, (c, x, y) in enumerate(sorted(zip(entry.clusters, e, p), key=lambda t: t[1])):
        if y > 0:
            ax.annotate(str(c.index), (x, y), textcoords="offset points", fontsize=7,
                        xytext=(3 if rank % 2 == 0 else -9, 4 if rank % 4 < 2 else -10))
    ax.set_yscale("log")
    if (~seen).any():
        # never seen: an upper limit (one count would have given 1/n) drawn at the bottom axis
        limit = 1.0 / max(sample.classified, 1)
        ax.plot(e[~seen], np.full(int((~seen).sum()), limit), "v", color="0.4", ms=5,
                label=f"never seen (p < {limit:.1g})")
        for c, x in zip(np.array(entry.clusters, dtype=object)[~seen], e[~seen]):
            ax.annotate(str(c.index), (x, limit), textcoords="offset points", xytext=(2, -10), fontsize=6,
                        color="0.4")
    ax.set_xlabel("U/N  (eps_LL)")
    ax.set_ylabel("probability")
    ax.set_title(f"{entry.name}, {_title(catalog)}\nsample '{sample.name}' ({sample.protocol}, "
                 f"{sample.classified} classified)\nSpearman rho = {rho:.2f} (p = {pval:.2g})", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, dpi=130)
    return float(rho), float(pval)


def class_counts(catalogs: list, out: str):
    """Top: distinct MS clusters (all compositions) against N, log axis, one line per catalogue.
    Bottom: stacked isostatic / hyperstatic / hypostatic counts per composition of the first."""
    catalog = catalogs[0]
    entries = [e for n in catalog.levels() for e in catalog.at(n)]
    fig = Figure(figsize=(max(7, 0.3 * len(entries)), 8))
    top, ax = fig.subplots(2, 1, gridspec_kw={"height_ratios": [1, 1.2]})
    for k, c in enumerate(catalogs):
        sizes = c.levels()
        totals = [sum(len(e.clusters) for e in c.at(n)) for n in sizes]
        top.plot(sizes, totals, "o-", label=_title(c) + f", cutoff {c.potential.cutoff:g}")
        for n, t in zip(sizes, totals if k == 0 else ()):    # numbers for the first only: no clutter
            top.annotate(str(t), (n, t), textcoords="offset points", xytext=(4, -10), fontsize=7)
    top.set_yscale("log")
    top.set_xlabel("N")
    top.set_ylabel("distinct MS clusters, all compositions")
    top.legend(fontsize=7)
    bottom = np.zeros(len(entries))
    labels = [f"N{e.n} {e.name}" for e in entries]
    for klass, style in CLASS_STYLE.items():
        values = np.array([e.class_counts()[klass] for e in entries])
        ax.bar(labels, values, bottom=bottom, color=style["color"], label=klass)
        bottom += values
    ax.set_ylabel("distinct MS clusters")
    ax.set_title(_title(catalog), fontsize=9)
    ax.tick_params(axis="x", rotation=90, labelsize=6)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def saturation(catalog: Catalog, checks: list, out: str):
    """checks: (entry, completeness record) pairs.  Per composition: distinct minima reached
    against trials for each search of the record (basin hopping: steps x chains; quenches:
    runs), the neighbourhood survey's first round (the first k copies of every catalogued minimum:
    k x minima trials) as a curve where the record has it and its whole closure as one point
    (its trials, the distinct minima it reached), with the minima catalogued before and after the
    check as horizontal lines."""
    columns = min(3, len(checks))
    rows = -(-len(checks) // columns)
    fig = Figure(figsize=(4.2 * columns, 3.2 * rows))
    axes = np.atleast_1d(fig.subplots(rows, columns)).ravel()
    for ax, (e, r) in zip(axes, checks):
        ax.plot(r["saturation_bh_trials"], r["saturation_bh_minima"], "-", color="tab:blue",
                label=f"basin hopping ({r['bh_chains']} chains)")
        if r.get("saturation_quench_trials"):
            ax.plot(r["saturation_quench_trials"], r["saturation_quench_minima"], "-", color="tab:orange",
                    label=f"random quenches (packing {r['quench_packing']:g})")
        if "nbhd_trials" in r:
            label = f"neighbourhood survey ({r['nbhd_perturbations']} copies)"
            if r.get("saturation_nbhd_copies"):
                # its first round: the first k copies of every catalogued minimum, k x minima trials
                ax.plot(np.asarray(r["saturation_nbhd_copies"]) * r["minima_before"], r["saturation_nbhd_minima"],
                        "-", color="tab:green", label=label)
                label = "survey with its closure"
            ax.plot([r["nbhd_trials"]], [r["nbhd_visited_catalogued_minima"] + r["nbhd_new_minima"]], "o",
                    color="tab:green", label=label)
        ax.axhline(r["minima_before"], color="0.5", ls=":", lw=1, label="catalogued before")
        ax.axhline(r["minima_after"], color="k", ls="--", lw=1, label="after the check")
        ax.set_title(f"N={e.n} {e.name}", fontsize=9)
        ax.set_xlabel("trials")
        ax.set_ylabel("distinct minima reached")
        ax.xaxis.set_major_locator(MaxNLocator(5))   # six-digit trial counts would run into each other
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))   # counts of minima
    for ax in axes[len(checks):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{_title(catalog)}: saturation of the completeness check", fontsize=10)
    fig.tight_layout()
    _save(fig, out, dpi=120)


# ------------------------------------------------------------------ galleries and potentials

SPECIES_COLOUR = {0: "#f4a259", 1: "#5b8e7d"}   # S orange, L green


def draw_cluster(ax, cluster, potential, gap_threshold: float = 0.45, title: str | None = None):
    """Disks to scale (diameter sigma), contacts as solid lines, near gaps
    (0 < delta < gap_threshold, delta = D / r_infl - 1 of the pair) dashed."""
    from matplotlib.patches import Circle

    p, s = cluster.positions, cluster.species
    d = potential.diameters
    for i in range(cluster.n):
        ax.add_patch(Circle(p[i], d[s[i]] / 2, facecolor=SPECIES_COLOUR[int(s[i])], edgecolor="black",
                            linewidth=0.6, alpha=0.85))
    r_infl = potential.r_inflection
    for i in range(cluster.n):
        for j in range(i + 1, cluster.n):
            xy = np.array([p[i], p[j]]).T
            if cluster.adjacency[i, j]:
                ax.plot(*xy, color="black", linewidth=1.0)
            else:
                gap = np.hypot(*(p[i] - p[j])) / r_infl[s[i], s[j]] - 1.0
                if gap < gap_threshold:
                    ax.plot(*xy, color="crimson", linewidth=0.8, linestyle="--")
    ax.set_aspect("equal")
    ax.set_xlim(p[:, 0].min() - 0.7, p[:, 0].max() + 0.7)
    ax.set_ylim(p[:, 1].min() - 0.7, p[:, 1].max() + 0.7)
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=7)


# a raster gallery's rough cost per panel (benchmarks/figures.py measures it): a warning threshold
GALLERY_LARGE = 300
GALLERY_COST = {"seconds": 0.07, "bytes": 20e3}


def gallery_cost(entry: CompositionEntry) -> tuple[float, float]:
    """(seconds, bytes), roughly, that a PNG gallery of the entry takes (GALLERY_COST per panel)."""
    k = len(entry.clusters)
    return k * GALLERY_COST["seconds"], k * GALLERY_COST["bytes"]


def gallery(catalog: Catalog, entry: CompositionEntry, out: str, columns: int = 6):
    """Every cluster of one composition, in index order, one panel each."""
    K = len(entry.clusters)
    rows = -(-K // columns)
    fig, axes = _subplots(rows, columns, figsize=(1.6 * columns, 1.7 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, c in zip(axes.ravel(), entry.clusters):
        tag = {"hyperstatic": " H", "hypostatic": " P"}.get(c.contact_class, "")
        draw_cluster(ax, c, catalog.potential, title=f"{c.index}: U/N={c.energy_per_bubble:.4f}{tag}")
    fig.suptitle(f"{entry.name}, {_title(catalog)}: {K} MS clusters (H hyperstatic; dashed red: gaps "
                 f"within 45% of the contact distance)", fontsize=9)
    # keep 0.4 inch for the title whatever the height, so it never runs into the first row
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.4 / (1.7 * rows)))
    _save(fig, out, dpi=130)


def pair_potentials(catalog: Catalog, out: str):
    pot = catalog.potential
    fig, ax = _subplots(figsize=(6, 4))
    for (a, b), label, style in (((1, 1), "LL", "-"), ((0, 1), "LS", "--"), ((0, 0), "SS", ":")):
        r = np.linspace(0.9 * pot.sigma[a, b], min(pot.r_cut[a, b], 3.0) * 1.02, 800)
        ax.plot(r, pot.pair_energy(r, a, b), style, label=f"{label}: eps = {pot.eps[a, b]:.3f}, "
                f"r_m = {pot.r_min[a, b]:.3f}")
    ax.axhline(0, color="grey", linewidth=0.5)
    ax.set_ylim(-1.2, 1.0)
    ax.set_xlabel("r  (sigma_LL)")
    ax.set_ylabel("V(r)  (eps_LL)")
    ax.set_title(f"{_title(catalog)}, cutoff {pot.cutoff:g} sigma_ij, well width {pot.well_width():.4f}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def gap_figure(results: list, reference_name: str, out: str):
    """delta against Delta(m, n) and against dL/dS, one point per potential."""
    fig, (left, right) = _subplots(1, 2, figsize=(9, 3.8))
    style = {"closed": dict(marker="o", color="tab:blue"), "open": dict(marker="s", color="tab:red",
                                                                          markerfacecolor="none")}
    labelled = set()
    for r in results:
        label = f"({r.potential.m:g},{r.potential.n:g})"
        legend = f"{r.form} (pair {'in contact' if r.form == 'closed' else 'apart'})"
        kw = dict(linestyle="none", label=legend if r.form not in labelled else None, **style[r.form])
        labelled.add(r.form)
        left.plot(r.potential.well_width(), r.delta, **kw)
        left.annotate(label, (r.potential.well_width(), r.delta), textcoords="offset points", xytext=(4, 4), fontsize=7)
        right.plot(r.dL_over_dS, r.delta, **kw)
        right.annotate(label, (r.dL_over_dS, r.delta), textcoords="offset points", xytext=(4, 4), fontsize=7)
    left.legend(fontsize=8)
    left.set_xlabel("well width Delta(m,n)  (sigma_ij)")
    right.set_xlabel("dL / dS")
    for ax in (left, right):
        ax.set_ylabel("delta = (D - dS) / dS")
    fig.suptitle(f"peripheral gap of {reference_name} (hyperstatic for (12,6)) against the range of the potential", fontsize=9)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def probabilities(catalog: Catalog, entry: CompositionEntry, series: list, out: str):
    """Probability per cluster index of `entry`, one bar group per cluster, one colour per
    sample; samples of other catalogues are matched by certificate, and their clusters
    that `entry` lacks are appended after its last index."""
    labels = [c.certificate for c in entry.clusters]
    extra: list[str] = []
    for _, oe, _ in series:
        for c in oe.clusters:
            if c.certificate not in labels and c.certificate not in extra:
                extra.append(c.certificate)
    columns = labels + extra
    x = np.arange(1, len(columns) + 1)
    width = 0.8 / len(series)
    fig, ax = _subplots(figsize=(max(6, 0.3 * len(columns) * max(1, len(series) / 2)), 4))
    for k, (other, oe, sample) in enumerate(series):
        p = np.zeros(len(columns))
        e = np.zeros(len(columns))
        for c, pk, ek in zip(oe.clusters, sample.probability, sample.stderr):
            j = columns.index(c.certificate)
            p[j], e[j] = pk, ek
        pot = other.potential
        ax.bar(x + (k - (len(series) - 1) / 2) * width, p, width, yerr=e, capsize=1.5,
               label=f"({pot.m:g},{pot.n:g}) {pot.mixing}: {sample.name} ({sample.classified})")
    ax.set_xticks(x)
    ax.set_xticklabels([str(i) if i <= len(labels) else f"+{i - len(labels)}" for i in x], fontsize=7)
    ax.set_xlabel(f"cluster index in {_title(catalog)} (+k: not in this catalogue)")
    ax.set_ylabel("probability")
    ax.set_title(entry.name, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def disconnectivity_graph(catalog: Catalog, entry: CompositionEntry, out: str, sample: Sample | None = None,
                          levels: int = 20):
    """The composition's disconnectivity graph; leaves labelled by cluster index, coloured by
    contact class, or by a sample's probability (log colour scale) when one is given."""
    from matplotlib import cm, colors

    from landscape.transitions.disconnectivity import disconnectivity

    dg = disconnectivity(entry, levels)
    fig, ax = _subplots(figsize=(max(6, 0.28 * len(dg.leaves) + 2), 5))
    for (x0, y0), (x1, y1) in dg.segments:
        ax.plot([x0, x1], [y0, y1], color="0.3", lw=0.9)
    norm = None
    if sample is not None:
        p = sample.probability
        positive = p[p > 0]
        norm = colors.LogNorm(vmin=max(positive.min(), 1e-4), vmax=positive.max()) if positive.size else None
    for i, (x, e) in dg.leaves.items():
        c = entry.clusters[i - 1]
        if norm is not None:
            colour = cm.viridis(norm(max(sample.probability[i - 1], norm.vmin)))
            ax.plot([x], [e], "o", color=colour, ms=6, mec="black", mew=0.4)
        else:
            style = CLASS_STYLE[c.contact_class]
            ax.plot([x], [e], style["marker"], color=style["color"], ms=5)
        ax.annotate(str(i), (x, e), textcoords="offset points", xytext=(0, -10), ha="center", fontsize=7)
    if norm is not None:
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax, label=f"probability ({sample.name})")
    ax.set_xticks([])
    ax.set_ylabel("energy U (eps_LL)")
    note = f"; not joined to cluster 1: {', '.join(map(str, dg.left_out))}" if dg.left_out else ""
    ax.set_title(f"{entry.name}, {_title(catalog)}: {len(entry.transition_states)} transition states{note}",
                 fontsize=9)
    for side in ("top", "right", "bottom"):
        ax.spines[side].set_visible(False)
    fig.tight_layout()
    _save(fig, out, dpi=130)
    return dg


def path_profile(entry: CompositionEntry, steps: list, out: str):
    """Energy profile of a lowest-barrier path: minima and the transition states between them.
    steps: [(cluster index, ts number or None), ...] as network.lowest_barrier_path gives."""
    fig, ax = _subplots(figsize=(max(5, 0.9 * len(steps)), 3.8))
    xs, es, labels = [], [], []
    for k, (i, ts) in enumerate(steps):
        if ts is not None:
            xs.append(2 * k - 1)
            es.append(entry.transition_states[ts - 1].energy)
            labels.append(f"TS {ts}")
        xs.append(2 * k)
        es.append(entry.clusters[i - 1].energy)
        labels.append(str(i))
    ax.plot(xs, es, "-", color="0.5")
    for x, e, label in zip(xs, es, labels):
        ax.plot([x], [e], "o" if not label.startswith("TS") else "^", color="tab:blue" if not label.startswith("TS")
                else "tab:red")
        ax.annotate(label, (x, e), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=8)
    ax.set_xticks([])
    ax.set_ylabel("energy U (eps_LL)")
    ax.set_title(f"{entry.name}: lowest-barrier path {steps[0][0]} -> {steps[-1][0]}", fontsize=9)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def thermo(catalog: Catalog, entry: CompositionEntry, temperatures, out: str):
    """p_i(T) of every cluster (the ones that lead somewhere in the range labelled) and C(T), harmonic
    superposition as lines; the composition's equilibrium samples as points with their errors
    (occupations at the sample's temperature, C(T) on a replica ladder)."""
    from landscape.thermodynamics.harmonic import heat_capacity, occupation

    T = np.asarray(temperatures)
    p = occupation(entry, T, catalog.settings.zero_tol)
    C = heat_capacity(entry, T, catalog.settings.zero_tol)
    fig, (top, bottom) = _subplots(2, 1, figsize=(6.5, 6), sharex=True)
    leaders = sorted(set(np.argmax(p, axis=1)) | set(np.argsort(-p[-1])[:3]))
    for k in range(p.shape[1]):
        style = CLASS_STYLE[entry.clusters[k].contact_class]
        lead = k in leaders
        top.plot(T, p[:, k], color=style["color"], lw=1.6 if lead else 0.6, alpha=1.0 if lead else 0.5)
        if lead:
            j = int(np.argmax(p[:, k]))
            top.annotate(str(k + 1), (T[j], p[j, k]), textcoords="offset points", xytext=(2, 3), fontsize=7)
    sampled = [smp for smp in entry.samples.values() if smp.protocol == "equilibrium"]
    markers = "osD^v<>p"
    for j, smp in enumerate(sampled):
        t, mark = smp.parameters["temperature"], markers[j % len(markers)]
        seen = smp.probability > 0
        top.errorbar(np.full(seen.sum(), t), smp.probability[seen], yerr=smp.stderr[seen], linestyle="none",
                     marker=mark, ms=3, capsize=2, color="0.2", label=smp.name)
        if "heat_capacity" in smp.parameters:
            bottom.errorbar(smp.parameters["ladder"], smp.parameters["heat_capacity"],
                            yerr=np.nan_to_num(smp.parameters["heat_capacity_stderr"]), linestyle="none",
                            marker=mark, ms=4, capsize=2, label=f"{smp.name} (replica energies)")
    top.set_yscale("log")
    top.set_ylim(1e-4, 1.05)
    top.set_ylabel("p_i(T)")
    top.set_title(f"{entry.name}, {_title(catalog)}: harmonic superposition (lines; red: hyperstatic)"
                  + ("\nequilibrium samples (points, with their errors)" if sampled else ""), fontsize=9)
    bottom.plot(T, C, color="black", label="harmonic")
    bottom.legend(fontsize=7)
    bottom.set_xlabel("k_B T (eps_LL)")
    bottom.set_ylabel("C(T) / k_B")
    fig.tight_layout()
    _save(fig, out, dpi=130)


def explain(catalog: Catalog, entry: CompositionEntry, sample: Sample, predictions: dict, out: str):
    """Each prediction against the measured probability, log axes, one panel per prediction."""
    measured, err = sample.probability, sample.stderr
    fig, axes = _subplots(1, len(predictions), figsize=(3.6 * len(predictions), 3.6), squeeze=False)
    low = max(1e-4, 0.5 * min(v[v > 0].min() for v in [measured, *predictions.values()] if np.any(v > 0)))
    for ax, (name, pred) in zip(axes[0], predictions.items()):
        for klass, style in CLASS_STYLE.items():
            mask = np.array([c.contact_class == klass for c in entry.clusters]) & (measured > 0)
            if mask.any():
                ax.errorbar(pred[mask].clip(low), measured[mask], yerr=err[mask], linestyle="none", capsize=2,
                            label=klass, ms=4, **style)
        ax.plot([low, 1], [low, 1], color="0.6", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{name} prediction")
        ax.set_title(name, fontsize=9)
    axes[0][0].set_ylabel(f"measured ({sample.name})")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{entry.name}, {_title(catalog)}", fontsize=9)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def sweep_figure(folder: str, kind: str, out: str):
    """One of the sweep-* figures of the sweep in `folder` (its sweep.json)."""
    from landscape.analysis.sweep import read_table
    from landscape.errors import InputError
    if kind not in ("sweep-gap", "sweep-counts", "sweep-correlation"):
        raise InputError(f"{folder} is a folder: --kind {kind} draws one catalogue (.h5); the sweep-* kinds "
                         "draw a sweep's folder")
    grid, rows = read_table(folder)
    {"sweep-gap": sweep_gap, "sweep-counts": sweep_counts, "sweep-correlation": sweep_correlation}[kind](grid, rows, out)


def _sweep_series(rows: list, composition: str | None = None) -> dict:
    """{(m, n, mixing): rows sorted by ratio} of a sweep table (rows as dicts), one composition or all."""
    series = {}
    for r in rows:
        if composition is None or r["composition"] == composition:
            series.setdefault((r["m"], r["n"], r["mixing"]), []).append(r)
    return {k: sorted(v, key=lambda r: r["ratio"]) for k, v in sorted(series.items())}


def sweep_gap(grid: dict, rows: list, out: str):
    """The paper's gap figure: delta = (D - dS)/dS of cluster 5 (3S3L) against dL/dS, one curve per (m, n)
    and mixing rule, the closed form (pair in contact) filled, the open form (pair apart) hollow;
    inset-like right panel: delta against the well width Delta(m, n) at every ratio."""
    fig, (left, right) = _subplots(1, 2, figsize=(10, 4))
    from matplotlib import rcParams
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    for k, ((m, n, mixing), series) in enumerate(_sweep_series(rows, "3S3L").items()):
        colour = colours[k % len(colours)]
        label = f"({m:g},{n:g}) {mixing}"
        for form, face in (("closed", colour), ("open", "none")):
            pts = [(r["dL_over_dS"], r[f"gap_{form}"], r["well_width"]) for r in series
                   if r[f"gap_{form}"] is not None and r["dL_over_dS"] is not None]
            if not pts:
                continue
            x, y, w = map(np.array, zip(*pts))
            left.plot(x, y, "-o" if form == "closed" else "--s", color=colour, markerfacecolor=face, ms=4,
                      label=label if form == "closed" or not any(r["gap_closed"] is not None for r in series)
                      else None)
            right.plot(w, y, "o" if form == "closed" else "s", color=colour, markerfacecolor=face, ms=4)
    left.set_xlabel("dL / dS (mean L-L over mean S-S contact distance in the cluster)")
    right.set_xlabel("well width Delta(m,n)  (sigma_ij)")
    for ax in (left, right):
        ax.set_ylabel("delta = (D - dS) / dS")
    left.legend(fontsize=7)
    fig.suptitle("peripheral gap of the (12,6) hyperstatic 3S3L cluster across size ratios "
                 "(filled: pair in contact, hollow: apart)", fontsize=9)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def sweep_counts(grid: dict, rows: list, out: str):
    """MS clusters per N (summed over compositions) against the size ratio, one panel per (m, n) and
    mixing rule, one line per N."""
    series = {}
    for r in rows:
        series.setdefault((r["m"], r["n"], r["mixing"]), {}).setdefault(r["N"], {}).setdefault(r["ratio"], 0)
        series[(r["m"], r["n"], r["mixing"])][r["N"]][r["ratio"]] += r["total"]
    keys = sorted(series)
    cols = min(4, len(keys))
    rows_n = (len(keys) + cols - 1) // cols
    fig, axes = _subplots(rows_n, cols, figsize=(3.2 * cols, 2.8 * rows_n), squeeze=False, sharex=True)
    for ax, key in zip(axes.ravel(), keys):
        for N, by_ratio in sorted(series[key].items()):
            ratios = sorted(by_ratio)
            ax.plot(ratios, [by_ratio[q] for q in ratios], "-o", ms=3, label=f"N = {N}")
        ax.set_yscale("log")
        ax.set_title(f"({key[0]:g},{key[1]:g}) {key[2]}", fontsize=9)
        ax.set_xlabel("sigma_L / sigma_S")
    for ax in axes.ravel()[len(keys):]:
        ax.set_visible(False)
    axes[0][0].set_ylabel("MS clusters (all compositions)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, dpi=130)


def sweep_correlation(grid: dict, rows: list, out: str):
    """Spearman's rho of the quench probability with U/N against the size ratio, one line per (m, n) and
    mixing rule (negative: the lower U/N, the more probable); for 3S3L, or where the sweep lacks it
    for its largest composition."""
    from landscape.errors import InputError
    if not any(r["spearman_rho"] is not None for r in rows):
        raise InputError("this sweep has no samples: run `clusters sweep` with --sample quench")
    names = {r["composition"] for r in rows}
    composition = "3S3L" if "3S3L" in names else max(rows, key=lambda r: (r["N"], r["total"]))["composition"]
    series = _sweep_series(rows, composition)
    fig, ax = _subplots(figsize=(5.5, 3.8))
    for (m, n, mixing), s in series.items():
        pts = [(r["ratio"], r["spearman_rho"]) for r in s if r["spearman_rho"] is not None]
        if pts:
            ax.plot(*zip(*pts), "-o", ms=3, label=f"({m:g},{n:g}) {mixing}")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("sigma_L / sigma_S")
    ax.set_ylabel(f"Spearman rho (probability, U/N), {composition}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, dpi=130)
