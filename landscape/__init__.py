"""landscape: the physics of small bidisperse 2D bubble clusters.

Potential, energy, gradient, Hessian, minimiser, mechanical-stability test,
contacts, canonical labels and catalogue I/O.  Units: eps_LL, sigma_LL, mass 1, k_B = 1.
"""
import hashlib as _hashlib
import os as _os

__version__ = "0.1.0"


def _kernel_cache_dir() -> str:
    """A numba cache folder keyed by the source of every kernel module.

    numba invalidates a cached function when its own file changes, not when a
    kernel it calls from another file does (minimize.py and dynamics.py call
    energy.py): a stale cache would then run old arithmetic, and chaotic runs
    (MD, basin hopping) would no longer reproduce from their seeds.  Keying the
    folder on all kernel sources makes any change start a clean cache.
    """
    here = _os.path.dirname(_os.path.abspath(__file__))
    digest = _hashlib.sha1()
    for name in ("energy.py", "hessian.py", "minimize.py", "dynamics.py"):
        with open(_os.path.join(here, name), "rb") as f:
            digest.update(f.read())
    base = _os.environ.get("XDG_CACHE_HOME") or _os.path.join(_os.path.expanduser("~"), ".cache")
    return _os.path.join(base, "bubble-clusters", "numba-" + digest.hexdigest()[:16])


# Only effective if numba has not been imported yet; an explicit NUMBA_CACHE_DIR wins.
_os.environ.setdefault("NUMBA_CACHE_DIR", _kernel_cache_dir())
