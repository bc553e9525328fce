"""Naming things in catalogues: composition selections and cluster addresses.

    composition list   '3S3L' or '3S3L,2S4L' or 'all'
    cluster address    'CATALOG.h5:3S3L:5'  (catalogue file, composition, 1-based index)

A cluster given on the command line is either an address or a coordinate file
(CSV or extxyz, landscape.storage.coordinates).
"""
from __future__ import annotations

import os

import numpy as np

from landscape.model.records import Catalog, CompositionEntry
from landscape.model.composition import composition_name, parse_composition
from landscape.errors import InputError


def parse_compositions(text: str | None) -> list[tuple[int, int]] | None:
    """'3S3L,2S4L' -> [(3, 3), (2, 4)], each once, in the order given; None or 'all' -> None
    (every composition)."""
    if text is None or text.strip().lower() == "all":
        return None
    keys = list(dict.fromkeys(parse_composition(t) for t in text.split(",") if t.strip()))
    if not keys:
        raise InputError(f"no composition in {text!r}")
    return keys


def _levels(catalog: Catalog) -> str:
    return ", ".join(map(str, catalog.levels()))


def select_entries(catalog: Catalog, n: int | None = None, compositions: str | None = None,
                   where: str = "the catalogue") -> list[CompositionEntry]:
    """The named compositions, else every non-empty composition (of size n, if given)."""
    keys = parse_compositions(compositions)
    if keys is not None:
        for k in keys:
            if k not in catalog.entries:
                raise InputError(f"composition {composition_name(*k)} is not in {where}")
        return [catalog.entries[k] for k in keys]
    if n is not None and n not in catalog.levels():
        raise InputError(f"N = {n} is not in {where} (it holds N = {_levels(catalog)})")
    return [e for m in catalog.levels() if n is None or m == n for e in catalog.at(m) if e.clusters]


def one_entry(catalog: Catalog, composition: str | None, where: str = "the catalogue",
              option: str = "--composition") -> CompositionEntry:
    """Exactly one composition."""
    if not composition:
        raise InputError(f"{option} is required (e.g. {option} 3S3L)")
    keys = parse_compositions(composition)
    if keys is None or len(keys) != 1:
        raise InputError(f"{option} takes one composition here, got {composition!r}")
    return select_entries(catalog, None, composition, where)[0]


def _looks_like_address(text: str) -> bool:
    head = text.split(":", 1)[0]
    return ":" in text and (head.lower().endswith((".h5", ".hdf5")) or os.path.isfile(head)
                            and not text.lower().endswith((".csv", ".xyz", ".extxyz")))


def resolve_cluster(text: str, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray, str]:
    """A cluster address or a coordinate file -> (positions (N, 2), species (N,), label).
    scale applies to coordinate files only."""
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.coordinates import read_coordinates

    if not _looks_like_address(text):
        positions, species = read_coordinates(text, scale)
        return positions, species, text
    parts = text.split(":")
    if len(parts) != 3 or not all(parts):
        raise InputError(f"cluster address {text!r} must be CATALOG:COMPOSITION:INDEX, e.g. "
                         f"{parts[0]}:3S3L:5")
    path, comp, index = parts
    catalog = read_catalog(path)
    entry = one_entry(catalog, comp, path, "the address's composition")
    try:
        k = int(index)
    except ValueError:
        raise InputError(f"cluster index must be an integer, got {index!r} in {text!r}") from None
    if not 1 <= k <= len(entry.clusters):
        raise InputError(f"{comp} of {path} has clusters 1..{len(entry.clusters)}, not {k}")
    c = entry.clusters[k - 1]
    return c.positions, c.species, f"{os.path.basename(path)}:{comp}:{k}"
