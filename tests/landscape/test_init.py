"""The numba cache folder is keyed on every kernel module, found by scanning the package."""
import os
import shutil

import landscape
from landscape import kernel_cache_dir, kernel_sources

PACKAGE = os.path.dirname(os.path.abspath(landscape.__file__))


def test_every_numba_module_is_a_kernel_source():
    found = {os.path.basename(p) for p in kernel_sources(PACKAGE)}
    using_numba = set()
    for folder, _, names in os.walk(PACKAGE):
        for name in names:
            if name.endswith(".py"):
                with open(os.path.join(folder, name)) as f:
                    if any(line.startswith(("from numba", "import numba")) for line in f):
                        using_numba.add(name)
    assert found == using_numba and {"energy.py", "minimize.py", "dynamics.py", "hessian.py"} <= found


def test_editing_any_kernel_changes_the_cache_folder(tmp_path):
    copy = tmp_path / "landscape"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    base = kernel_cache_dir(str(copy))
    assert base == kernel_cache_dir(PACKAGE)
    for path in kernel_sources(str(copy)):
        original = open(path).read()
        with open(path, "a") as f:
            f.write("\n# edited\n")
        assert kernel_cache_dir(str(copy)) != base, path
        with open(path, "w") as f:
            f.write(original)
        assert kernel_cache_dir(str(copy)) == base
    # a kernel module nobody listed anywhere counts as soon as it exists
    (copy / "new_kernel.py").write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x\n")
    assert kernel_cache_dir(str(copy)) != base
    os.remove(copy / "new_kernel.py")
    # a module without kernels does not
    with open(copy / "errors.py", "a") as f:
        f.write("\n# edited\n")
    assert kernel_cache_dir(str(copy)) == base
