"""Clusters and disconnectivity graphs as inline SVG text (for the HTML catalogue and Jupyter).

A cluster is drawn to scale: disks of diameter sigma_i (S orange, L green), contacts as solid
lines between centres, gaps within 45 % of contact (normalised gap < 0.45) dashed red, as in
the PNG gallery.  Strings only: no file is written here.
"""
from __future__ import annotations

from html import escape

from landscape.identity.contacts import normalised_gaps

COLOURS = ("#f4a259", "#5b8e7d")     # S orange, L green
NEAR_GAP = 0.45


def cluster_svg(cluster, potential, size: int = 140, label: str | None = None) -> str:
    """One cluster, positions (N, 2) in sigma_LL, scaled into a size x size box."""
    p = cluster.positions
    d = potential.diameters[cluster.species]
    lo = (p - d[:, None] / 2).min(axis=0)
    hi = (p + d[:, None] / 2).max(axis=0)
    span = float(max(hi - lo)) * 1.08
    scale = size / span
    centre = (lo + hi) / 2

    def xy(q):
        return (q[0] - centre[0]) * scale + size / 2, size / 2 - (q[1] - centre[1]) * scale

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
             f'viewBox="0 0 {size} {size}" class="cluster">']
    gaps = normalised_gaps(p, cluster.species, potential)
    for i in range(cluster.n):
        for j in range(i + 1, cluster.n):
            (x0, y0), (x1, y1) = xy(p[i]), xy(p[j])
            if cluster.adjacency[i, j]:
                parts.append(f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" stroke="black" '
                             'stroke-width="1.2"/>')
            elif 0 <= gaps[i, j] < NEAR_GAP:
                parts.append(f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" stroke="#c0392b" '
                             'stroke-width="1" stroke-dasharray="3,2"/>')
    for i in range(cluster.n):
        x, y = xy(p[i])
        parts.insert(1, f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{d[i] / 2 * scale:.1f}" '
                        f'fill="{COLOURS[cluster.species[i]]}" stroke="black" stroke-width="0.6" opacity="0.9"/>')
    if label:
        parts.append(f'<text x="3" y="12" font-size="11" font-family="sans-serif">{escape(label)}</text>')
    parts.append("</svg>")
    return "".join(parts)


def disconnectivity_svg(entry, link=lambda index: f"{index}.html", width: int = 720, height: int = 360,
                        levels: int = 20) -> str:
    """The composition's disconnectivity graph with each leaf a link (link(index) -> URL)."""
    from landscape.transitions.disconnectivity import disconnectivity

    dg = disconnectivity(entry, levels)
    if not dg.leaves:
        return "<p>No transition states joined to cluster 1.</p>"
    xs = [x for seg in dg.segments for x, _ in seg]
    es = [e for seg in dg.segments for _, e in seg]
    x0, x1, e0, e1 = min(xs), max(xs), min(es), max(es)
    pad = 30

    def X(x):
        return pad + (x - x0) / max(x1 - x0, 1e-9) * (width - 2 * pad)

    def Y(e):
        return pad / 2 + (e1 - e) / max(e1 - e0, 1e-9) * (height - 2 * pad)

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" class="dg">']
    for (a, b), (c, d) in dg.segments:
        parts.append(f'<line x1="{X(a):.1f}" y1="{Y(b):.1f}" x2="{X(c):.1f}" y2="{Y(d):.1f}" stroke="#444"/>')
    for i, (x, e) in sorted(dg.leaves.items()):
        colour = "#c0392b" if entry.clusters[i - 1].contact_class == "hyperstatic" else "#2c6fbb"
        parts.append(f'<a href="{link(i)}"><circle cx="{X(x):.1f}" cy="{Y(e):.1f}" r="5" fill="{colour}"/>'
                     f'<text x="{X(x):.1f}" y="{Y(e) + 16:.1f}" font-size="10" text-anchor="middle" '
                     f'font-family="sans-serif">{i}</text></a>')
    parts.append(f'<text x="4" y="{height - 4}" font-size="10" font-family="sans-serif">energy axis: '
                 f'{e0:.3f} to {e1:.3f} eps_LL</text></svg>')
    return "".join(parts)


def gallery_html(catalog, entry, size: int = 110) -> str:
    """Every cluster of a composition as a row of inline SVGs (Jupyter)."""
    cells = [f'<div style="display:inline-block;margin:2px;text-align:center;font:11px sans-serif">'
             f'{cluster_svg(c, catalog.potential, size)}<br>{c.index}: U/N {c.energy_per_bubble:.4f}</div>'
             for c in entry.clusters]
    return f"<div><b>{escape(entry.name)}</b> ({len(entry.clusters)} clusters)<br>{''.join(cells)}</div>"
