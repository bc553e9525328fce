"""Compositions such as 3S3L: N = N_S + N_L, always written S first, then L."""
from __future__ import annotations

import re

import numpy as np

from landscape.errors import InputError
from landscape.potentials.pair import S, L

NMAX_LIMIT = 11   # the largest cluster size any command accepts

# ASCII digits only: int() would read Arabic-Indic or fullwidth digits as 0-9
_PATTERN = re.compile(r"^\s*([0-9]+)\s*S\s*([0-9]+)\s*L\s*$", re.IGNORECASE | re.ASCII)


def parse_composition(text: str) -> tuple[int, int]:
    """'3S3L' -> (n_S, n_L) = (3, 3)."""
    match = _PATTERN.match(text)
    if not match:
        raise InputError(f"malformed composition {text!r} (expected e.g. 3S3L: small count, 'S', large count, 'L')")
    n_s, n_l = int(match.group(1)), int(match.group(2))
    if n_s + n_l < 2:
        raise InputError(f"composition {text!r} has fewer than 2 bubbles")
    return n_s, n_l


def composition_name(n_s: int, n_l: int) -> str:
    return f"{n_s}S{n_l}L"


def compositions_of(n: int) -> list[tuple[int, int]]:
    """Every (n_S, n_L) with n_S + n_L = n, small-rich first."""
    return [(n - k, k) for k in range(n + 1)]


def species_array(n_s: int, n_l: int) -> np.ndarray:
    """Species of a composition, S first: shape (N,), int64 (0 = S, 1 = L)."""
    return np.array([S] * n_s + [L] * n_l, dtype=np.int64)
