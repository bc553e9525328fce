"""Generalised Lennard-Jones (m, n) pair potential for bidisperse disks.

Units: energies in eps_LL, lengths in sigma_LL (the large diameter is 1),
mass 1, k_B = 1.  Species are integers: 0 = small (S), 1 = large (L).

    V(r) = eps_ij [ 2^(m/6) n/(m-n) (sigma_ij/r)^m - 2^(n/6) m/(m-n) (sigma_ij/r)^n ]

with sigma_ij = (sigma_i + sigma_j)/2, minimum -eps_ij at r_m = 2^(1/6) sigma_ij,
truncated (not shifted) at r_c = cutoff * sigma_ij.  The formula is symmetric
under m <-> n, so (30, 50) has repulsive exponent 50.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, asdict

import numpy as np

from landscape.errors import InputError

MIXING_RULES = ("jkr", "uniform", "cubic")
# Where the minimiser and the MS test are exercised (tests and shipped catalogues: exponents
# 6..50, ratios 1..1.4); outside, steep walls or vanishing wells make the tight minimisation
# unreliable (e.g. 1e9,6 overflows the Hessian, 1000,999 leaves a dimer no stable distance).
EXPONENT_RANGE = (2.0, 64.0)
RATIO_MAX = 3.0
S, L = 0, 1
SPECIES_NAMES = ("S", "L")


def mixing_energy(mixing: str, sigma_i: float, sigma_j: float, sigma_L: float = 1.0) -> float:
    """eps_ij of one species pair, normalised so that eps_LL = 1."""
    if mixing == "uniform":
        return 1.0
    if mixing == "jkr":
        return (sigma_i * sigma_j / (sigma_i + sigma_j)) / (sigma_L / 2.0)
    if mixing == "cubic":
        return ((sigma_i + sigma_j) / 2.0 / sigma_L) ** 3
    raise InputError(f"unknown mixing rule {mixing!r} (choose from {', '.join(MIXING_RULES)})")


def well_width(m: float, n: float) -> float:
    """Delta(m, n) in units of sigma_ij: from V = 0 to the inflection point of the (m, n) law."""
    m, n = float(m), float(n)
    return 2.0 ** (1.0 / 6.0) * (((m + 1.0) / (n + 1.0)) ** (1.0 / (m - n)) - (n / m) ** (1.0 / (m - n)))


@dataclass(frozen=True)
class Potential:
    """One (m, n) potential with its mixing rule, size ratio and cutoff.

    cutoff is in units of sigma_ij; math.inf means untruncated.
    """

    m: float = 12.0
    n: float = 6.0
    mixing: str = "jkr"
    ratio: float = 1.4
    cutoff: float = 2.5

    def __post_init__(self):
        for name, value in (("m", self.m), ("n", self.n)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"exponent {name} must be a positive number, got {value!r}")
        for name, value in (("m", self.m), ("n", self.n)):
            if not EXPONENT_RANGE[0] <= value <= EXPONENT_RANGE[1]:
                raise InputError(f"exponent {name} = {value:g} is outside {EXPONENT_RANGE[0]:g}..{EXPONENT_RANGE[1]:g}, "
                                 "the range in which the minimiser is validated")
        if self.m == self.n:
            raise InputError(f"exponents must differ (m = n = {self.m:g} is not a valid potential)")
        if not (math.isfinite(self.ratio) and 1.0 <= self.ratio <= RATIO_MAX):
            raise InputError(f"size ratio sigma_L/sigma_S must be a number in [1, {RATIO_MAX:g}], got {self.ratio!r}")
        if self.mixing not in MIXING_RULES:
            raise InputError(f"unknown mixing rule {self.mixing!r} (choose from {', '.join(MIXING_RULES)})")
        if not (self.cutoff > 2.0 ** (1.0 / 6.0)):
            raise InputError(f"cutoff must exceed the minimum 2^(1/6) sigma_ij (or be 'none'), got {self.cutoff!r}")

    # --- species tables, shape (2, 2), indexed [species_i, species_j] ---
    @functools.cached_property
    def diameters(self) -> np.ndarray:
        """sigma of S and L, shape (2,)."""
        return np.array([1.0 / self.ratio, 1.0])

    @functools.cached_property
    def sigma(self) -> np.ndarray:
        d = self.diameters
        return 0.5 * (d[:, None] + d[None, :])

    @functools.cached_property
    def eps(self) -> np.ndarray:
        d = self.diameters
        return np.array([[mixing_energy(self.mixing, d[a], d[b]) for b in range(2)] for a in range(2)])

    @functools.cached_property
    def r_min(self) -> np.ndarray:
        """Position of the minimum, 2^(1/6) sigma_ij."""
        return 2.0 ** (1.0 / 6.0) * self.sigma

    @functools.cached_property
    def r_cut(self) -> np.ndarray:
        return self.cutoff * self.sigma

    @functools.cached_property
    def r_inflection(self) -> np.ndarray:
        """Inflection point of the attractive tail: the contact distance."""
        m, n = self.m, self.n
        return self.r_min * ((m + 1.0) / (n + 1.0)) ** (1.0 / (m - n))

    def well_width(self) -> float:
        """Delta(m, n) in units of sigma_ij: from V = 0 to the inflection point."""
        return well_width(self.m, self.n)

    def stiffest_curvature(self) -> float:
        """max over species pairs of V''(r_m) = eps_ij m n / r_m,ij^2 (eps_LL / sigma_LL^2)."""
        return float(np.max(self.eps * self.m * self.n / self.r_min**2))

    def coefficients(self) -> tuple[float, float]:
        """(A, B) with V = eps [A (s/r)^m - B (s/r)^n]."""
        m, n = self.m, self.n
        return 2.0 ** (m / 6.0) * n / (m - n), 2.0 ** (n / 6.0) * m / (m - n)

    def pair_energy(self, r, a: int, b: int):
        """V(r) for species pair (a, b); r array-like in sigma_LL."""
        r = np.asarray(r, dtype=float)
        A, B = self.coefficients()
        q = self.sigma[a, b] / r
        v = self.eps[a, b] * (A * q**self.m - B * q**self.n)
        return np.where(r < self.r_cut[a, b], v, 0.0)

    def tables(self):
        """Arrays the numba kernels take: sigma, eps, r_cut (each (2, 2)) and m, n (as
        exponents.Exponent: each exponent pair compiles kernels of its own, with m, n constants).
        Computed once per Potential (the species tables are cached: read them, do not write)."""
        return self._tables

    @functools.cached_property
    def _tables(self):
        from landscape.potentials.exponents import Exponent     # imports numba: only where kernels run
        rc = self.r_cut if math.isfinite(self.cutoff) else np.full((2, 2), np.inf)
        return (np.ascontiguousarray(self.sigma), np.ascontiguousarray(self.eps),
                np.ascontiguousarray(rc), Exponent(self.m), Exponent(self.n))

    def name(self) -> str:
        """Catalogue file stem, e.g. lj12-6_jkr, lj30-50_jkr_r1.2."""
        stem = f"lj{_fmt(self.m)}-{_fmt(self.n)}_{self.mixing}"
        if self.ratio != 1.4:
            stem += f"_r{_fmt(self.ratio)}"
        if self.cutoff != 2.5:
            stem += "_rcnone" if math.isinf(self.cutoff) else f"_rc{_fmt(self.cutoff)}"
        return stem

    def as_dict(self) -> dict:
        return asdict(self)


def _fmt(x: float) -> str:
    return f"{x:g}"


def parse_exponents(text: str) -> tuple[float, float]:
    """'12,6' -> (12.0, 6.0)."""
    parts = text.replace(" ", "").split(",")
    if len(parts) != 2:
        raise InputError(f"potential must be given as m,n (e.g. 12,6), got {text!r}")
    try:
        m, n = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"potential exponents must be numbers, got {text!r}") from None
    return m, n


def parse_cutoff(text: str) -> float:
    if str(text).lower() in ("none", "inf"):
        return math.inf
    try:
        return float(text)
    except ValueError:
        raise InputError(f"cutoff must be a number (units of sigma_ij) or 'none', got {text!r}") from None
