"""landscape: the physics of small bidisperse 2D bubble clusters, one subpackage per concern.

Units throughout: energy eps_LL, length sigma_LL, mass 1, k_B = 1.

The subpackages, lowest layer first (LAYERS below; a module may import its own layer and
those below it, never one above, function-level imports included; the test suite checks it):

    errors, parallel   one-line input errors; the one parallel seam (processes or Dask)
    potentials         the pair law, energy, gradient and Hessian
    settings           every default, as frozen settings classes
    model              Cluster, Sample, CompositionEntry, Catalog; composition names
    identity           contacts, canonical labels, the same-minimum rule, alignment
    optimisation       minimisers, the mechanical-stability test, quench classification
    storage            the HDF5 catalogue, locked updates, coordinate files, atomic writes
    sampling           quench, basin hopping, the paper's MD protocols
    enumerate          (top-level package) growth by sites, the completeness check
    transitions        saddle searches, floppy walks, connection, network, disconnectivity
    thermodynamics     harmonic superposition, HTST rates, explain
    analysis           identify a measured cluster; the peripheral gap
    views              figures, the HTML site, exports
    cli                the `clusters` command: parses and prints

Importing the package does two things besides defining names: it points numba's cache at
a folder keyed on the kernel sources, and inside IPython it registers how a Catalog is
shown (register_notebook_view).
"""
import hashlib as _hashlib
import os as _os
import re as _re
import sys as _sys

__version__ = "0.2.0"

LAYERS = ("landscape.errors landscape.parallel", "landscape.potentials", "landscape.settings",
          "landscape.model", "landscape.identity", "landscape.optimisation", "landscape.storage",
          "landscape.sampling", "enumerate", "landscape.transitions", "landscape.thermodynamics",
          "landscape.analysis", "landscape.views", "landscape.cli")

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


def register_notebook_view(shell=None) -> bool:
    """Let Jupyter show a Catalog as its counts table.  Registered with IPython by type name,
    so the data model imports no view; the view is imported when a catalogue is first shown.
    shell: the IPython shell (default: the running one).  Returns whether one was found."""
    if shell is None:
        ipython = _sys.modules.get("IPython")
        shell = ipython.get_ipython() if ipython is not None else None
    if shell is None:
        return False

    def html(catalog):
        from landscape.views.site import notebook_html
        return notebook_html(catalog)

    shell.display_formatter.formatters["text/html"].for_type_by_name("landscape.model.records", "Catalog", html)
    return True


register_notebook_view()
