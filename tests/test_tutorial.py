"""docs/tutorial.ipynb runs top to bottom in a fresh kernel, so it cannot go stale."""
import os

import nbformat
from nbclient import NotebookClient

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOTEBOOK = os.path.join(ROOT, "docs", "tutorial.ipynb")


def run(notebook):
    NotebookClient(notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": ROOT}}).execute()
    return notebook


def test_the_tutorial_notebook_runs_and_shows_what_it_says():
    nb = run(nbformat.read(NOTEBOOK, as_version=4))
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    html = [o["data"]["text/html"] for o in outputs if "data" in o and "text/html" in o["data"]]
    assert any("<table>" in h and "3S3L" in h for h in html)          # the catalogue's counts table
    assert any(h.count("<svg") >= 24 for h in html)                    # the gallery
    assert any("data" in o and "image/png" in o["data"] for o in outputs)   # the disconnectivity graph


if __name__ == "__main__":        # python tests/test_tutorial.py: save the outputs of a fresh run
    nbformat.write(run(nbformat.read(NOTEBOOK, as_version=4)), NOTEBOOK)
