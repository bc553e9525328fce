"""A static, browsable HTML catalogue: opens from the file system, no server, no network.

    index.html               sizes and compositions with counts (classes, variants, found by, TS)
    3S3L.html                every cluster as an inline SVG card, sortable (index, U/N, contacts,
                             each sample's probability) and filtered by a search box (index or
                             class); the disconnectivity graph with clickable leaves
    3S3L/5.html              one cluster: drawing, coordinates (copyable; extxyz and CSV
                             downloads), certificate, contacts, Hessian eigenvalues, parents,
                             where it was found, every sample's probability, the transition
                             states it takes part in and the clusters they lead to

The JavaScript (sorting and search) is the few lines below, in each composition page.  A
composition page honours '#sort=KEY&q=TEXT' in its address, so a view can be linked to.  The
site is written to a temporary folder and renamed into place.
"""
from __future__ import annotations

import os
from html import escape

from landscape.storage.atomic import atomic_folder
from landscape.model.records import MINIMUM, Catalog, CompositionEntry
from landscape.identity.contacts import contact_names
from landscape.errors import InputError
from landscape.views.export import extxyz_frame
from landscape.potentials.pair import SPECIES_NAMES
from landscape.views.svg import cluster_svg, disconnectivity_svg

MARKER = ".bubble-clusters-site"
STYLE = """body{font:14px sans-serif;margin:1.5em;max-width:1100px}table{border-collapse:collapse}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#f3f3f3}
.card{display:inline-block;margin:3px;padding:3px;border:1px solid #ddd;text-align:center;font-size:11px;
width:130px;vertical-align:top}.card a{text-decoration:none;color:#000}.hyperstatic{border-color:#c0392b}
pre{background:#f7f7f7;padding:6px;overflow:auto}"""
SCRIPT = """<script>
function apply(){
  const key=document.getElementById('sort').value, q=document.getElementById('q').value.trim().toLowerCase();
  const box=document.getElementById('cards'), cards=[...box.children];
  const desc=key.endsWith('-desc'), k=key.replace('-desc','');
  cards.sort((a,b)=>(parseFloat(a.dataset[k])-parseFloat(b.dataset[k]))*(desc?-1:1));
  let shown=0;
  for(const c of cards){box.appendChild(c);
    const hit=!q||c.dataset.klass===q||c.dataset.index===q||c.dataset.klass.startsWith(q);
    c.style.display=hit?'':'none'; shown+=hit;}
  document.getElementById('shown').textContent=shown;
}
function fromHash(){const h=new URLSearchParams(location.hash.slice(1));
  if(h.get('sort'))document.getElementById('sort').value=h.get('sort');
  if(h.get('q')!==null)document.getElementById('q').value=h.get('q');apply();}
window.addEventListener('DOMContentLoaded',fromHash);
</script>"""


def _page(title: str, body: str, up: str = "") -> str:
    nav = f'<p><a href="{up}index.html">catalogue index</a></p>' if up is not None else ""
    return (f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>{escape(title)}</title>'
            f'<style>{STYLE}</style></head><body>{nav}<h1>{escape(title)}</h1>{body}</body></html>')


def _table(headers, rows) -> str:
    head = "".join(f"<th>{escape(str(h))}</th>" for h in headers)
    return "<table><tr>" + head + "</tr>" + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>"
                                                   for r in rows) + "</table>"


def _name(catalog: Catalog) -> str:
    p = catalog.potential
    return f"LJ({p.m:g},{p.n:g}) {p.mixing} mixing, ratio {p.ratio:g}, cutoff {p.cutoff:g} sigma_ij"


def notebook_html(catalog: Catalog) -> str:
    """The counts table as Jupyter shows a Catalog (links inert: there is no site beside it)."""
    body = index_page(catalog)
    return body[body.index("<h1>"):body.index("</body>")].replace('href="', 'data-href="')


def index_page(catalog: Catalog) -> str:
    rows = []
    for n in catalog.levels():
        for e in catalog.at(n):
            c = e.class_counts()
            found = {}
            for cl in e.clusters:
                found[cl.found_by] = found.get(cl.found_by, 0) + 1
            rows.append([n, f'<a href="{e.name}.html">{e.name}</a>', len(e.clusters), c["isostatic"],
                         c["hyperstatic"], c["hypostatic"], len(e.variants),
                         escape(", ".join(f"{k} {v}" for k, v in sorted(found.items()))),
                         len(e.transition_states) if e.connect else "-", len(e.samples)])
    return _page(f"MS clusters: {_name(catalog)}",
                 _table(["N", "composition", "clusters", "isostatic", "hyperstatic", "hypostatic", "variants",
                         "found by", "transition states", "samples"], rows), up=None)


def composition_page(catalog: Catalog, entry: CompositionEntry) -> str:
    samples = sorted(entry.samples)
    options = [("index", "index"), ("energy", "U/N"), ("energy-desc", "U/N, highest first"),
               ("contacts-desc", "contacts, most first")]
    options += [(f"p{k}-desc", f"probability in {s}") for k, s in enumerate(samples)]
    controls = ('<p>sort by <select id="sort" onchange="apply()">'
                + "".join(f'<option value="{v}">{escape(t)}</option>' for v, t in options)
                + '</select> search (index or class) <input id="q" oninput="apply()" size="12"> '
                f'showing <span id="shown">{len(entry.clusters)}</span> of {len(entry.clusters)}</p>')
    cards = []
    for c in entry.clusters:
        data = {"index": c.index, "energy": f"{c.energy_per_bubble!r}", "contacts": c.n_contacts,
                "klass": c.contact_class}
        data.update({f"p{k}": f"{float(entry.samples[s].probability[c.index - 1])!r}" for k, s in enumerate(samples)})
        attrs = " ".join(f'data-{k}="{escape(str(v))}"' for k, v in data.items())
        cards.append(f'<div class="card {c.contact_class}" {attrs}><a href="{entry.name}/{c.index}.html">'
                     f'{cluster_svg(c, catalog.potential, 120)}<br><b>{c.index}</b> U/N '
                     f'<span class="energy">{c.energy_per_bubble:.6f}</span><br>{c.n_contacts} contacts, '
                     f'{c.contact_class}</a></div>')
    body = controls + f'<div id="cards">{"".join(cards)}</div>'
    if entry.connect:
        body += (f"<h2>Disconnectivity graph ({len(entry.transition_states)} transition states)</h2>"
                 + disconnectivity_svg(entry, link=lambda i: f"{entry.name}/{i}.html"))
    return _page(f"{entry.name}: {len(entry.clusters)} clusters ({_name(catalog)})", body + SCRIPT)


def cluster_page(catalog: Catalog, entry: CompositionEntry, c) -> str:
    from urllib.parse import quote
    csv = "species,x,y\n" + "".join(f"{SPECIES_NAMES[s]},{x!r},{y!r}\n" for (x, y), s in
                                    zip(c.positions.tolist(), c.species))
    pairs = contact_names([(i, j) for i in range(c.n) for j in range(i + 1, c.n) if c.adjacency[i, j]], c.species)
    parents = " ".join(f'<a href="../{p.split(":")[0]}/{p.split(":")[1].split("v")[0]}.html">{escape(p)}</a>'
                       if ":" in p else escape(p) for p in c.parents) or "-"
    facts = _table(["what", "value"], [
        ["U (eps_LL)", f"{c.energy:.9f}"], ["U/N", f'<span id="energy">{c.energy_per_bubble:.6f}</span>'],
        ["contacts", f"{c.n_contacts} ({c.contact_class})"], ["certificate", f"<code>{escape(c.certificate)}</code>"],
        ["found by", escape(c.found_by)], ["parents", parents],
        ["max |grad|", f"{c.gradient_max:.2e}"], ["variants", sum(v.index == c.index for v in entry.variants)]])
    probs = _table(["sample", "protocol", "probability", "stderr", "count"],
                   [[escape(n), escape(s.protocol), f"{float(s.probability[c.index - 1]):.6f}",
                     f"{float(s.stderr[c.index - 1]):.6f}", int(s.counts[c.index - 1])]
                    for n, s in sorted(entry.samples.items())]) if entry.samples else "<p>no sample stored</p>"
    ts_rows = []
    for k, ts in enumerate(entry.transition_states, start=1):
        ends = ts.ends
        for side in (0, 1):
            me, other = ends[side], ends[1 - side]
            if me.kind == MINIMUM and me.index == c.index and me.variant == 0:
                to = (f'<a href="{other.index}.html">{other.index}</a>' if other.kind == MINIMUM
                      else escape(other.kind))
                ts_rows.append([k, to, f"{ts.barrier_from(side):.6f}", f"{ts.energy:.6f}",
                                "yes" if ts.degenerate else "no"])
                break
    network = (_table(["TS", "leads to", "barrier (eps_LL)", "U_TS", "degenerate"], ts_rows)
               if entry.connect else "<p>no transition states stored (clusters connect)</p>")
    body = (f"<div>{cluster_svg(c, catalog.potential, 260)}</div>{facts}"
            f"<h2>Coordinates (sigma_LL)</h2><pre id='coords'>{escape(csv)}</pre>"
            f'<p><a download="{entry.name}_{c.index}.csv" href="data:text/csv,{quote(csv)}">CSV</a> '
            f'<a download="{entry.name}_{c.index}.xyz" href="data:text/plain,{quote(extxyz_frame(entry, c, catalog.potential.diameters))}">'
            f"extxyz</a></p><h2>Contacts</h2><p>{pairs}</p>"
            f"<h2>Hessian eigenvalues</h2><p>{' '.join(f'{w:.4g}' for w in c.eigenvalues)}</p>"
            f"<h2>Probabilities</h2>{probs}<h2>Transition states</h2>{network}")
    return _page(f"{entry.name} cluster {c.index}", body, up="../")


def write_site(catalog: Catalog, out: str) -> int:
    """Write the site into folder `out` (replacing a site written there before; any other
    non-empty folder is refused).  Returns the number of pages."""
    out = os.path.abspath(out)
    if os.path.exists(out) and (not os.path.isdir(out) or (os.listdir(out) and
                                                           not os.path.exists(os.path.join(out, MARKER)))):
        raise InputError(f"{out} exists and is not a catalogue site written by this package; choose another --out")
    pages = 0
    with atomic_folder(out) as tmp:
        def put(rel, text):
            nonlocal pages
            path = os.path.join(tmp, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            pages += 1
        put("index.html", index_page(catalog))
        for n in catalog.levels():
            for e in catalog.at(n):
                put(f"{e.name}.html", composition_page(catalog, e))
                for c in e.clusters:
                    put(f"{e.name}/{c.index}.html", cluster_page(catalog, e, c))
        open(os.path.join(tmp, MARKER), "w").close()
    return pages
