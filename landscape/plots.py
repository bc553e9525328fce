"""Figures (matplotlib, written to files; no display needed)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.stats import spearmanr  # noqa: E402

from landscape.cluster import Catalog, CompositionEntry, Sample  # noqa: E402

CLASS_STYLE = {"isostatic": dict(marker="o", color="tab:blue"),
               "hyperstatic": dict(marker="s", color="tab:red"),
               "hypostatic": dict(marker="^", color="tab:green")}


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
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for klass, style in CLASS_STYLE.items():
        mask = seen & np.array([c.contact_class == klass for c in entry.clusters])
        if mask.any():
            ax.errorbar(e[mask], p[mask], yerr=err[mask], linestyle="none", capsize=2, label=klass, **style)
    for c, x, y in zip(entry.clusters, e, p):
        if y > 0:
            ax.annotate(str(c.index), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
    ax.set_yscale("log")
    ax.set_xlabel("U/N  (eps_LL)")
    ax.set_ylabel("probability")
    ax.set_title(f"{entry.name}, {_title(catalog)}\nsample '{sample.name}' ({sample.protocol}, "
                 f"{sample.classified} classified)\nSpearman rho = {rho:.2f} (p = {pval:.2g})", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return float(rho), float(pval)


def class_counts(catalog: Catalog, out: str):
    """Stacked bars of isostatic / hyperstatic / hypostatic counts per composition."""
    entries = [e for n in catalog.levels() for e in catalog.at(n)]
    labels = [f"N{e.n} {e.name}" for e in entries]
    bottom = np.zeros(len(entries))
    fig, ax = plt.subplots(figsize=(max(6, 0.35 * len(entries)), 4.5))
    for klass, style in CLASS_STYLE.items():
        values = np.array([e.class_counts()[klass] for e in entries])
        ax.bar(labels, values, bottom=bottom, color=style["color"], label=klass)
        bottom += values
    ax.set_ylabel("distinct MS clusters")
    ax.set_title(_title(catalog))
    ax.tick_params(axis="x", rotation=90, labelsize=7)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
