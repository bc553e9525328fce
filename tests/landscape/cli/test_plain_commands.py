"""A user's first natural command: every command with only its required arguments, on a freshly
built catalogue (N <= 6), answers with a result or, where it cannot, one line and exit 2."""
import os

import pytest

from landscape.storage.hdf5 import read_catalog
from landscape.cli import COMMANDS, main


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("plain") / "c.h5")
    assert main(["build", "--nmax", "6", "--out", path, "--quiet"]) == 0
    return path


def answer(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    if code != 0:
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and lines[0].startswith("clusters: error:"), (argv, code, err)
    return code, out, err


def test_every_command_with_only_its_required_arguments(capsys, fresh, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    c = fresh
    cluster = read_catalog(c).entries[(3, 3)].clusters[0]
    with open("m.csv", "w") as f:
        f.writelines(f"{'SL'[s]},{x},{y}\n" for s, (x, y) in zip(cluster.species, cluster.positions))
    works = [
        ["build"],                                   # the README's first command, in an empty folder
        ["counts", c], ["query", c], ["complete", c], ["certify", c],
        ["connect", c],                              # its N = 2 walk once crashed on a fresh catalogue
        ["sample", c, "--protocol", "quench", "--composition", "3S3L"],
        ["thermo", c, "--composition", "3S3L"], ["kinetics", c, "--composition", "3S3L"],
        ["paths", c, "--composition", "3S3L", "--from", "1", "--to", "2"],
        ["distance", f"{c}:3S3L:1", f"{c}:3S3L:2"], ["compare", c, c],
        ["export", c, "--format", "csv", "--out", "x.csv"], ["html", c, "--out", "site"],
        ["identify", c, "m.csv"], ["gap"],
        ["plot", c, "--kind", "potential"], ["plot", c, "--kind", "counts"], ["plot", c, "--kind", "saturation"],
        ["verify", c], ["rates", c, "--composition", "3S3L", "--from", "1", "--to", "2"],
    ]
    for argv in works:
        code, out, err = answer(capsys, argv)
        assert code == 0, (argv, err)
    assert os.path.isfile("lj12-6_jkr.h5")                # no catalogs/ folder here: the current one
    assert read_catalog(c).entries[(1, 1)].connect          # connect stored the N = 2 network too
    sample = next(iter(read_catalog(c).entries[(3, 3)].samples))
    # these need an option that depends on what is asked: one line saying which
    for argv, needs in [(["plot", c, "--kind", "gallery"], "--composition"),
                        (["fit-orders", c, "--composition", "3S3L", "--target", "m.csv"], "insertion"),
                        (["explain", c, "--composition", "3S3L", "--sample", sample], "--t0")]:
        code, _, err = answer(capsys, argv)
        assert code == 2 and needs in err, (argv, err)
    # sweep's first natural command (`clusters sweep --out DIR`, the default grid) is
    # tests/landscape/analysis/test_sweep.py's default_sweep
    covered = {argv[0] for argv in works} | {"fit-orders", "explain", "plot", "sweep"}
    assert covered == set(COMMANDS)
    # every plot kind, given the composition (and a sample) it needs
    for kind in ("gallery", "energy-probability", "probabilities", "disconnectivity", "thermo", "explain"):
        code, _, err = answer(capsys, ["plot", c, "--kind", kind, "--composition", "3S3L", "--sample", sample,
                                       "--samples", sample, "--out", f"{kind}.png"])
        if kind == "explain":   # explains a cooling sample only; a quench sample gets one line saying so
            assert code == 0 or "cooling" in err, (kind, err)
        else:
            assert code == 0 and os.path.getsize(f"{kind}.png") > 0, (kind, err)
