"""docs/api.md lists names a user can import: every one of them imports."""
import importlib
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_every_name_docs_api_lists_imports():
    text = open(os.path.join(ROOT, "docs", "api.md")).read()
    names = re.findall(r"^- `((?:landscape|enumerate)\.[\w.]+)`", text, flags=re.M)
    assert len(names) > 40
    missing = []
    for dotted in names:
        module, _, name = dotted.rpartition(".")
        if not hasattr(importlib.import_module(module), name):
            missing.append(dotted)
    assert not missing, f"docs/api.md lists names that do not exist: {missing}"


def test_the_file_format_example_reads_a_shipped_catalogue(monkeypatch, capsys):
    text = open(os.path.join(ROOT, "docs", "file-format.md")).read()
    code = text.split("```python\n")[1].split("```")[0]
    assert "landscape" not in code                      # without this package
    monkeypatch.chdir(ROOT)
    exec(compile(code, "docs/file-format.md", "exec"), {})
    assert "24 clusters" in capsys.readouterr().out
