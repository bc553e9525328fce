"""The layer contract: a module imports only its own layer and those below (landscape.LAYERS),
function-level imports included, and no private name crosses a module border."""
import ast
import os

import landscape

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAYERS = [layer.split() for layer in landscape.LAYERS]


def layer_of(module: str) -> int | None:
    """The index in LAYERS of the layer holding `module` (None: not ours, or the root package)."""
    for k, names in enumerate(LAYERS):
        if any(module == n or module.startswith(n + ".") for n in names):
            return k
    return None


def modules():
    for top in ("landscape", "enumerate"):
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            for name in files:
                if name.endswith(".py"):
                    path = os.path.join(folder, name)
                    dotted = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                    yield dotted.removesuffix(".__init__"), path


def imports(path: str, module: str):
    """(line, imported module, names) for every import in the file, at any depth."""
    package = module if path.endswith("__init__.py") else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(open(path).read(), path)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, []
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            names = [a.name for a in node.names]
            yield node.lineno, base, names
            for name in names:                       # `from landscape import gap` imports a module
                yield node.lineno, f"{base}.{name}", []


def test_every_module_has_a_layer():
    missing = [m for m, _ in modules() if m not in ("landscape", "enumerate") and layer_of(m) is None]
    assert not missing, f"modules in no layer of landscape.LAYERS: {missing}"


def test_no_module_imports_a_higher_layer():
    upward = []
    for module, path in modules():
        if module == "landscape":       # the root: the version, the numba cache, the notebook hook
            continue
        own = layer_of(module)
        for line, target, _ in imports(path, module):
            theirs = layer_of(target)
            if own is not None and theirs is not None and theirs > own:
                upward.append(f"{os.path.relpath(path, ROOT)}:{line} imports {target}")
    assert not upward, "imports of a higher layer:\n" + "\n".join(upward)


def test_no_private_name_crosses_a_module_border():
    crossing = []
    for module, path in modules():
        for line, target, names in imports(path, module):
            if target.startswith(("landscape", "enumerate")) and target != module:
                for name in names:
                    if name.startswith("_") and not name.startswith("__"):
                        crossing.append(f"{os.path.relpath(path, ROOT)}:{line} imports {target}.{name}")
    assert not crossing, "private names imported across modules:\n" + "\n".join(crossing)


def test_the_checker_sees_an_upward_import(tmp_path):
    bad = tmp_path / "x.py"
    bad.write_text("def f():\n    from landscape.views.plots import gallery\n")
    found = [t for _, t, _ in imports(str(bad), "landscape.model.x")]
    assert layer_of(found[0]) > layer_of("landscape.model.x")
