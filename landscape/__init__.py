"""landscape: the physics of small bidisperse 2D bubble clusters.

Potential, energy, gradient, Hessian, minimiser, mechanical-stability test,
contacts, canonical labels and catalogue I/O.  Units: eps_LL, sigma_LL, mass 1, k_B = 1.

Importing the package does one thing besides defining names: it points numba's
cache at a folder keyed on the kernel sources (below).
"""
import hashlib as _hashlib
import os as _os
import re as _re

__version__ = "0.2.0"

_IMPORTS_NUMBA = _re.compile(rb"^\s*(from numba[ .]|import numba)", _re.MULTILINE)


def kernel_sources(package_dir: str) -> list[str]:
    """Every module under package_dir that imports numba, sorted."""
    found = []
    for folder, _, names in _os.walk(package_dir):
        for name in names:
            if name.endswith(".py"):
                path = _os.path.join(folder, name)
                with open(path, "rb") as f:
                    source = f.read()
                if _IMPORTS_NUMBA.search(source):
                        found.append(path)
    return sorted(found)


def kernel_cache_dir(package_dir: str | None = None) -> str:
    """A numba cache folder keyed by the source of every kernel module.

    numba invalidates a cached function when its own file changes, not when a
    kernel it calls from another file does (minimize.py and dynamics.py call
    energy.py): a stale cache would then run old arithmetic, and chaotic runs
    (MD, basin hopping) would no longer reproduce from their seeds.  Keying the
    folder on all kernel sources, found by scanning the package rather than from
    a list, makes any change to any kernel start a clean cache.
    """
    package_dir = package_dir or _os.path.dirname(_os.path.abspath(__file__))
    digest = _hashlib.sha1()
    for path in kernel_sources(package_dir):
        digest.update(_os.path.relpath(path, package_dir).encode() + b"\0")
        with open(path, "rb") as f:
            digest.update(f.read() + b"\0")
    base = _os.environ.get("XDG_CACHE_HOME") or _os.path.join(_os.path.expanduser("~"), ".cache")
    return _os.path.join(base, "bubble-clusters", "numba-" + digest.hexdigest()[:16])


# Only effective if numba has not been imported yet; an explicit NUMBA_CACHE_DIR wins.
_os.environ.setdefault("NUMBA_CACHE_DIR", kernel_cache_dir())
