"""The HTML catalogue, opened in a real headless Chromium: counts, energies, sorting, search."""
import json
import os
import re
import shutil
import subprocess

import pytest

from landscape.storage.hdf5 import read_catalog
from landscape.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SHIPPED = os.path.join(ROOT, "catalogs", "lj12-6_jkr.h5")
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site") / "site"
    assert main(["html", SHIPPED, "--out", str(out)]) == 0
    return out


def dom(url):
    if BROWSER is None:
        pytest.skip("no Chromium here: .ci/run installs Debian's chromium; apt-get install chromium to run this")
    done = subprocess.run([BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", url],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_every_composition_page_lists_its_clusters(site, capsys):
    catalog = read_catalog(SHIPPED)
    for n in catalog.levels():
        for e in catalog.at(n):
            page = (site / f"{e.name}.html").read_text()
            assert page.count('class="card ') == len(e.clusters)
    assert main(["counts", SHIPPED]) == 0
    counts = {line.split()[1]: int(line.split()[2]) for line in capsys.readouterr().out.splitlines()
              if re.match(r"^\s*\d+\s+\d+S\d+L", line)}
    index = (site / "index.html").read_text()
    for name, total in counts.items():
        assert re.search(rf'<a href="{name}.html">{name}</a></td><td>{total}</td>', index)


def test_in_the_browser_cards_sort_and_filter(site, capsys):
    page = f"file://{site}/3S3L.html"
    full = dom(page)
    assert full.count('class="card ') == 24 and 'id="shown">24<' in full
    filtered = dom(page + "#q=hyperstatic")
    assert 'id="shown">2<' in filtered
    highest_first = dom(page + "#sort=energy-desc")
    order = [int(i) for i in re.findall(r'class="card [a-z]+" data-index="(\d+)"', highest_first)]
    assert order == list(range(24, 0, -1))
    assert main(["query", SHIPPED, "--composition", "3S3L", "--format", "json"]) == 0
    records = json.loads(capsys.readouterr().out)
    cluster = dom(f"file://{site}/3S3L/5.html")
    shown = re.search(r'id="energy">([-0-9.]+)<', cluster).group(1)
    assert shown == f"{records[4]['energy_per_bubble']:.6f}"
    assert "Transition states" in cluster and 'href="4.html"' in cluster


def test_an_unrelated_folder_is_not_replaced(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep")
    assert main(["html", SHIPPED, "--out", str(tmp_path)]) == 2
    assert "not a catalogue site" in capsys.readouterr().err
    assert (tmp_path / "mine.txt").read_text() == "keep"


def test_jupyter_shows_a_catalog_as_its_counts_table(site):
    import landscape
    catalog = read_catalog(SHIPPED)

    class Formatter:                       # IPython's HTML formatter, as far as the hook uses it
        def for_type_by_name(self, module, name, func):
            self.registered = (module, name, func)

    formatter = Formatter()
    shell = type("Shell", (), {"display_formatter": type("D", (), {"formatters": {"text/html": formatter}})()})()
    assert landscape.register_notebook_view(shell)
    module, name, func = formatter.registered
    assert (module, name) == (type(catalog).__module__, type(catalog).__name__)
    html = func(catalog)
    assert "3S3L" in html and "<table>" in html
    from landscape.views.svg import gallery_html
    assert gallery_html(catalog, catalog.entries[(3, 3)]).count("<svg") == 24
