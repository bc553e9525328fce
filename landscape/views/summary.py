"""The tables of catalogs/README.md, made from the shipped files themselves.

    python -m landscape.views.summary           # rewrites the generated part of catalogs/README.md
    python -m landscape.views.summary --check   # exit 1 when it differs from the files

Per N and composition, each catalogue's clusters with their hyperstatic (h) and variant (v)
counts, and every cluster the MS test flags ambiguous.  tests/landscape/views/test_summary.py
fails when catalogs/README.md is stale.
"""
from __future__ import annotations

import argparse
import os
import sys

from landscape.storage.hdf5 import read_catalog, shipped_catalogs

BEGIN, END = "<!-- begin: python -m landscape.views.summary -->", "<!-- end: python -m landscape.views.summary -->"


def _cell(entry) -> str:
    if entry is None:
        return ""
    h = sum(c.contact_class == "hyperstatic" for c in entry.clusters)
    notes = [f"{h}h"] if h else []
    if entry.variants:
        notes.append(f"{len(entry.variants)}v")
    return f"{len(entry.clusters)}" + (f" ({', '.join(notes)})" if notes else "")


def summary() -> str:
    """The generated part of catalogs/README.md (markdown)."""
    catalogs = {name: read_catalog(path) for name, path in shipped_catalogs().items()}
    names = list(catalogs)
    keys = sorted({k for c in catalogs.values() for k in c.entries}, key=lambda k: (sum(k), -k[0]))
    lines = ["| N | composition | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    for n_s, n_l in keys:
        cells = [_cell(c.entries.get((n_s, n_l))) for c in catalogs.values()]
        lines.append(f"| {n_s + n_l} | {n_s}S{n_l}L | " + " | ".join(cells) + " |")
    for n in sorted({sum(k) for k in keys}):
        totals = [str(sum(len(e.clusters) for e in c.at(n))) if n in c.levels() else "" for c in catalogs.values()]
        lines.append(f"| {n} | all | " + " | ".join(totals) + " |")
    lines += ["", "Clusters the MS test flags ambiguous (a Hessian eigenvalue inside its ambiguity window):", ""]
    flagged = [(name, e, c) for name, cat in catalogs.items() for e in cat.entries.values() for c in e.clusters
               if c.ambiguous]
    lines += [f"- {name}: {e.name} cluster {c.index}, U = {c.energy:.6f}" for name, e, c in flagged] or ["- none"]
    return "\n".join(lines) + "\n"


def readme_path() -> str:
    return os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "catalogs", "README.md")


def rewritten(text: str) -> str:
    """catalogs/README.md with its generated part replaced by summary()."""
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{summary()}{END}{tail}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 when catalogs/README.md is stale")
    args = ap.parse_args(argv)
    path = readme_path()
    text = open(path).read()
    if args.check:
        same = rewritten(text) == text
        print(f"{path} is {'up to date' if same else 'stale: run python -m landscape.views.summary'}")
        return 0 if same else 1
    with open(path, "w") as f:
        f.write(rewritten(text))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
