"""Exports: extended XYZ (readable by ASE), JSON and CSV.

extxyz: one frame per cluster; symbols are the dummy element X (ASE reads it),
the species S/L is the per-bubble property 'bubble', 'diameter' is sigma_i (the
potential's length) and 'radius' = 2^(1/6) sigma_i / 2, half the pair distance of
the potential's minimum, so that disks drawn with it touch exactly where bubbles
are in contact at r_m (r_m,ij = radius_i + radius_j for every pair).  The comment
line carries composition, index, energy, energy_per_bubble, n_contacts, class and
certificate; the certificate is written 'nauty:<hex>' because readers such as
ase.io.read turn a value that looks numeric (400000000000000080, 7e47) into a
number even when quoted.  z = 0 for every bubble.
"""
from __future__ import annotations

import csv
import json

from landscape.storage.atomic import atomic_file
from landscape.potentials.pair import SPECIES_NAMES

FORMATS = ("extxyz", "json", "csv")
CERTIFICATE_PREFIX = "nauty:"


def contact_radius(diameter: float) -> float:
    """2^(1/6) sigma / 2: disks of these radii touch at the potential's minimum r_m."""
    return 2.0 ** (1.0 / 6.0) * diameter / 2.0


def _records(catalog, entries):
    for e in entries:
        for c in e.clusters:
            yield e, c


def extxyz_frame(entry, c, diameters) -> str:
    """One cluster as an extxyz frame (the layout in this module's docstring); diameters (2,)."""
    lines = [str(c.n),
             'Properties=species:S:1:pos:R:3:bubble:S:1:diameter:R:1:radius:R:1 pbc="F F F" '
             f"composition={entry.name} index={c.index} energy={float(c.energy)!r} "
             f"energy_per_bubble={float(c.energy_per_bubble)!r} n_contacts={c.n_contacts} "
             f"class={c.contact_class} certificate={CERTIFICATE_PREFIX}{c.certificate}"]
    lines += [f"X {float(x)!r} {float(y)!r} 0.0 {SPECIES_NAMES[s]} {float(diameters[s])!r} "
              f"{float(contact_radius(diameters[s]))!r}" for (x, y), s in zip(c.positions, c.species)]
    return "\n".join(lines) + "\n"


def cluster_record(entry, cluster, sample=None) -> dict:
    """One cluster as plain values (what `clusters query` and the JSON export show):
    n, composition, index, energy_per_bubble, n_contacts, class, ambiguous (a Hessian
    eigenvalue inside the MS test's ambiguity window), certificate, positions [[x, y], ...],
    species ["S", "L", ...], found_by, and with a Sample its probability and stderr."""
    c = cluster
    record = {"n": entry.n, "composition": entry.name, "index": c.index,
              "energy_per_bubble": c.energy_per_bubble, "n_contacts": c.n_contacts,
              "class": c.contact_class, "ambiguous": c.ambiguous, "certificate": c.certificate,
              "positions": c.positions.tolist(),
              "species": [SPECIES_NAMES[s] for s in c.species], "found_by": c.found_by}
    if sample is not None:
        record["probability"] = float(sample.probability[c.index - 1])
        record["stderr"] = float(sample.stderr[c.index - 1])
    return record


def _write_atomic(path: str, write):
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as f:
        write(f)


def export(catalog, entries, fmt: str, path: str) -> int:
    d = catalog.potential.diameters
    rows = list(_records(catalog, entries))

    def extxyz(f):
        for e, c in rows:
            f.write(extxyz_frame(e, c, d))

    def as_json(f):
        json.dump([dict(cluster_record(e, c), energy=c.energy) for e, c in rows], f, indent=1)

    def as_csv(f):
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["composition", "index", "bubble", "species", "x", "y", "diameter", "energy_per_bubble", "class"])
        for e, c in rows:
            for k, ((x, y), s) in enumerate(zip(c.positions, c.species)):
                w.writerow([e.name, c.index, k, SPECIES_NAMES[s], repr(float(x)), repr(float(y)), repr(float(d[s])),
                            repr(float(c.energy_per_bubble)), c.contact_class])

    _write_atomic(path, {"extxyz": extxyz, "json": as_json, "csv": as_csv}[fmt])
    return len(rows)


def _end_name(end) -> str:
    if end.kind != "minimum":
        return end.kind
    return f"{end.index}" if end.variant == 0 else f"{end.index}v{end.variant}"


def transition_state_record(entry, number: int, ts) -> dict:
    """One transition state as plain values (`clusters query --transition-states`): its number,
    energies, negative eigenvalue, the two minima it joins (index, 'v' variant, or what the
    descent ended in) with the barrier from each, the contacts that break and form, and in JSON
    its positions and species."""
    from landscape.transitions.network import rearrangement_type
    return {"n": entry.n, "composition": entry.name, "ts": number, "energy": ts.energy,
            "energy_per_bubble": ts.energy / entry.n, "negative_eigenvalue": ts.negative_eigenvalue,
            "from": _end_name(ts.ends[0]), "to": _end_name(ts.ends[1]),
            "barrier_from": ts.barrier_from(0), "barrier_to": ts.barrier_from(1), "degenerate": ts.degenerate,
            "rearrangement": rearrangement_type(ts), "found_by": ts.found_by,
            "positions": ts.positions.tolist(), "species": [SPECIES_NAMES[s] for s in ts.species]}
