"""The command-line shell: usage, version, lazy imports, and thin command modules."""
import ast
import os
import subprocess
import sys

import pytest

from landscape.cli import COMMANDS, command_module, main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
CLI = os.path.join(ROOT, "landscape", "cli")


def test_bare_command_prints_usage_and_version(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: clusters") and all(name in out for name in COMMANDS)
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and "clusters " in capsys.readouterr().out


def test_every_option_has_help_text():
    from landscape.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        for action in p._actions:
            if action.dest != "help":
                assert action.help, f"{name} {action.option_strings or action.dest} has no help"


def test_counts_imports_neither_matplotlib_nor_kernels():
    code = ("import sys; from landscape.cli import main; main(['counts', 'catalogs/lj12-6_jkr.h5']); "
            "print(sorted(m for m in ('matplotlib', 'numba', 'landscape.optimisation.minimize', 'landscape.potentials.energy') "
            "if m in sys.modules), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert done.stderr.strip() == "[]"


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_command_modules_are_thin(name):
    """Parse, call the library, print: no array arithmetic, short, add_arguments + run."""
    module = command_module(name)
    assert callable(module.add_arguments) and callable(module.run)
    source = open(module.__file__).read()
    assert len(source.splitlines()) <= 120
    tree = ast.parse(source)
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    imported = {a.asname or a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))
                for a in n.names}
    assert "np" not in names and "numpy" not in imported


def test_one_process_pool_in_the_package():
    hits = []
    for folder in ("landscape", "enumerate"):
        for base, _, files in os.walk(os.path.join(ROOT, folder)):
            for f in files:
                if f.endswith(".py") and "ProcessPoolExecutor(" in open(os.path.join(base, f)).read():
                    hits.append(f)
    assert hits == ["parallel.py"]


def test_a_command_says_once_when_it_starts_compiling_kernels(capsys):
    """numba's compile event of a package kernel, while a computing command runs, gives one line on
    stderr, once per process; outside a command (or for another library's function) nothing."""
    from numba.core import event

    import landscape.cli as cli
    from landscape.optimisation.minimize import minimize
    cli._announce_compiling()
    state, said = dict(cli._announcing), cli._announcing["said"].value
    try:
        cli._announcing["active"] = False
        cli._announcing["said"].value = 0
        event.start_event("numba:compile", data={"dispatcher": minimize})
        assert capsys.readouterr().err == ""
        cli._announcing["active"] = True
        for _ in range(2):
            event.start_event("numba:compile", data={"dispatcher": minimize})
        assert capsys.readouterr().err.count("compiling numba kernels: once per machine") == 1
    finally:
        cli._announcing.update(state)
        cli._announcing["said"].value = said
