"""clusters sweep: grid points built through the parallel seam, resumed, equal on Dask and locally,
and equal to the shipped catalogues at their own ratio."""
import csv
import json
import os

import numpy as np
import pytest

from landscape.analysis.sweep import SweepGrid, pairs_taking_turns, parse_ratios, point_path
from landscape.cli import main
from landscape.errors import InputError
from landscape.storage.hdf5 import read_catalog

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def _counts(path, nmax):
    catalog = read_catalog(path)
    return {key: (len(e.clusters), e.class_counts(), len(e.variants)) for key, e in catalog.entries.items()
            if sum(key) <= nmax}


def test_ratios_and_grid_refuse_bad_input():
    assert parse_ratios("1.0:2.0:11")[:3] == (1.0, 1.1, 1.2) and len(parse_ratios("1.0:2.0:11")) == 11
    assert parse_ratios("1.4,1.2,1.4") == (1.4, 1.2)
    for bad in ("1:2", "a,b", "nan", "1:2:0"):
        with pytest.raises(InputError, match="--ratios"):
            parse_ratios(bad)
    with pytest.raises(InputError, match="ratio"):
        SweepGrid(ratios=(0.5,))
    with pytest.raises(InputError, match="--nmax"):
        SweepGrid(nmax=11)
    with pytest.raises(InputError, match="split it"):
        SweepGrid(ratios=parse_ratios("1:2:100000"))


def test_exponent_pairs_take_turns_so_that_first_workers_compile_different_pairs():
    points = SweepGrid().points()
    order = pairs_taking_turns(points)
    assert sorted(map(repr, order)) == sorted(map(repr, points))          # every point, once
    pairs = [(p.m, p.n) for p in order]
    assert pairs[:4] == [(12, 6), (15, 8), (20, 10), (30, 50)] and pairs[4:8] == pairs[:4]
    for pair in set(pairs):                                               # each pair's points in grid order
        assert [p for p in order if (p.m, p.n) == pair] == [p for p in points if (p.m, p.n) == pair]


def test_a_file_in_the_way_of_the_folder_is_one_line(tmp_path, capsys):
    (tmp_path / "f").write_text("mine")
    assert main(["sweep", "--out", str(tmp_path / "f"), "--ratios", "1.4", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a folder" in err[0] and (tmp_path / "f").read_text() == "mine"


@pytest.fixture(scope="module")
def default_sweep(tmp_path_factory):
    """The first natural command: `clusters sweep --out DIR`, the default grid (4 potentials x jkr, cubic
    x 11 ratios, N <= 6, 88 points), on the test machine's cores."""
    folder = str(tmp_path_factory.mktemp("sweep") / "sw")
    assert main(["sweep", "--out", folder]) == 0
    return folder


def test_the_default_sweep_reproduces_the_paper_at_ratio_1_4(default_sweep, capsys):
    rows = list(csv.DictReader(open(os.path.join(default_sweep, "sweep.csv"))))
    assert len([f for f in os.listdir(default_sweep) if f.endswith(".h5")]) == 88
    assert len(rows) == 88 * 25                                   # the 25 compositions of N <= 6
    gap = {(float(r["m"]), float(r["n"]), r["mixing"], float(r["ratio"])): r for r in rows
           if r["composition"] == "3S3L"}
    # the paper at ratio 1.4, JKR: delta ~ 0.05 for the long-ranged (12,6) and (15,8), the pair in
    # contact; ~ 0.35 for the short-ranged (30,50), the pair apart (its closed form is not MS)
    for mn in ((12, 6), (15, 8)):
        assert 0 < float(gap[(*mn, "jkr", 1.4)]["gap_closed"]) < 0.1
    assert gap[(30, 50, "jkr", 1.4)]["gap_closed"] == ""
    assert 0.25 < float(gap[(30, 50, "jkr", 1.4)]["gap_open"]) < 0.45
    for r in gap.values():                                        # dL/dS follows the ratio
        if r["dL_over_dS"]:
            assert abs(float(r["dL_over_dS"]) - float(r["ratio"])) < 0.1
    # every cluster against its match at the reference ratio (1.4): itself there, Delta R > 0 elsewhere
    table = json.load(open(os.path.join(default_sweep, "sweep.json")))["rows"]
    at = {(r["m"], r["mixing"], r["ratio"], r["composition"]): r for r in table}
    here = at[(12.0, "jkr", 1.4, "3S3L")]
    assert here["reference_index"] == list(range(1, here["total"] + 1))
    assert max(here["delta_r_to_reference"]) < 1e-9                 # itself, to round-off
    far = at[(12.0, "jkr", 2.0, "3S3L")]
    assert all(d is None or d > 0 for d in far["delta_r_to_reference"]) and far["matched_at_reference"] > 0
    # the ratio 1.4 points are the shipped catalogues, N <= 6
    for name in ("lj12-6_jkr", "lj15-8_jkr", "lj20-10_jkr", "lj30-50_jkr", "lj12-6_cubic"):
        assert _counts(os.path.join(default_sweep, name + ".h5"), 6) == \
            _counts(os.path.join(ROOT, "catalogs", name + ".h5"), 6), name
    capsys.readouterr()
    for kind in ("sweep-gap", "sweep-counts"):
        png = os.path.join(os.path.dirname(default_sweep), f"{kind}.png")
        assert main(["plot", default_sweep, "--kind", kind, "--out", png]) == 0
        assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    for kind, says in (("sweep-correlation", "--sample quench"), ("gallery", "sweep-*")):
        assert main(["plot", default_sweep, "--kind", kind]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and says in err[0]


def test_a_killed_sweep_builds_only_the_missing_points(default_sweep, capsys):
    """On the (12,6) JKR line of the default sweep's folder (11 points, every one there): its table, then
    two points removed, as if the sweep had been killed before they landed (points land whole or not at
    all); the rerun builds just those two and writes the same table."""
    line = ["sweep", "--out", default_sweep, "--potentials", "12,6", "--mixing", "jkr", "--quiet"]
    assert main(line) == 0
    assert "11 of 11 grid points already in" in capsys.readouterr().err
    table = open(os.path.join(default_sweep, "sweep.csv")).read()
    points = SweepGrid(potentials=((12, 6),), mixings=("jkr",)).points()
    gone = [point_path(default_sweep, p) for p in (points[2], points[7])]
    for path in gone:
        os.remove(path)
    assert main(line) == 0
    assert "9 of 11 grid points already in" in capsys.readouterr().err
    assert all(os.path.exists(p) for p in gone)
    assert open(os.path.join(default_sweep, "sweep.csv")).read() == table


def test_an_unreadable_point_file_is_refused_in_one_line_and_left_alone(tmp_path, capsys):
    folder = tmp_path / "s"
    folder.mkdir()
    grid = SweepGrid(potentials=((12, 6),), mixings=("jkr",), ratios=(1.4, 1.6), nmax=3)
    mine = point_path(str(folder), grid.points()[1])
    open(mine, "w").write("not a catalogue")
    argv = ["sweep", "--out", str(folder), "--potentials", "12,6", "--mixing", "jkr", "--ratios", "1.4,1.6",
            "--nmax", "3", "--quiet"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and mine in err[0] and "move it away" in err[0]
    assert open(mine).read() == "not a catalogue" and sorted(os.listdir(folder)) == [os.path.basename(mine)]


def test_a_point_file_holding_part_of_the_work_is_extended_keeping_what_it_held(tmp_path, capsys):
    folder = str(tmp_path / "s")
    argv = ["sweep", "--out", folder, "--potentials", "12,6", "--mixing", "jkr", "--ratios", "1.4", "--quiet"]
    assert main(argv + ["--nmax", "4"]) == 0
    path = point_path(folder, SweepGrid(potentials=((12, 6),), mixings=("jkr",), ratios=(1.4,)).points()[0])
    assert main(["sample", path, "--composition", "2S2L", "--runs", "50", "--protocol", "quench", "--quiet"]) == 0
    before = read_catalog(path)
    names = set(before.entries[(2, 2)].samples)
    capsys.readouterr()
    assert main(argv + ["--nmax", "5"]) == 0
    err = capsys.readouterr().err
    assert "1 grid point file(s)" in err and "extended" in err
    after = read_catalog(path)
    assert set(after.entries[(2, 2)].samples) == names and names       # the user's sample is still there
    assert all(sum(k) <= 5 for k in after.entries) and (3, 2) in after.entries and (2, 3) in after.entries
    assert all(e.completeness for k, e in after.entries.items() if sum(k) >= 2)
    for key, entry in before.entries.items():                          # and the clusters it held, unchanged
        assert [c.certificate for c in after.entries[key].clusters] == [c.certificate for c in entry.clusters]


def test_a_point_file_written_by_another_command_meanwhile_is_not_written_over(tmp_path, monkeypatch):
    from landscape.analysis import sweep
    from landscape.storage.updates import Conflict
    folder = str(tmp_path / "s")
    grid = SweepGrid(potentials=((12, 6),), mixings=("jkr",), ratios=(1.4, 1.2), nmax=3)
    order = sweep.pairs_taking_turns(grid.points())
    first, other = (point_path(folder, p) for p in order)
    build = sweep.build_point

    def build_while_another_command_writes(task):
        data = build(task)
        if point_path(folder, task.potential) == first:
            open(first, "w").write("another command's file")
        return data

    monkeypatch.setattr(sweep, "build_point", build_while_another_command_writes)
    with pytest.raises(Conflict, match=r"1 point file\(s\).*kept beside them.*the other 1 built point"):
        sweep.run_sweep(grid, folder, workers=1)
    assert open(first).read() == "another command's file"
    side = [n for n in os.listdir(folder) if ".unmerged-" in n]
    assert len(side) == 1 and (3, 0) in read_catalog(os.path.join(folder, side[0])).entries
    # the point after the conflicting one is built and written all the same
    assert read_catalog(other).potential.ratio == order[1].ratio != order[0].ratio


def test_a_dask_scheduler_with_two_workers_gives_the_local_sweep(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    from landscape.parallel import use_scheduler
    argv = ["sweep", "--potentials", "12,6", "--mixing", "jkr,cubic", "--ratios", "1.2,1.6", "--nmax", "5",
            "--sample", "quench", "--runs", "300", "--quiet"]
    local, remote = str(tmp_path / "local"), str(tmp_path / "dask")
    assert main(argv + ["--out", local, "--workers", "2"]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        try:
            assert main(argv + ["--out", remote, "--scheduler", cluster.scheduler_address]) == 0
        finally:
            use_scheduler(None)
    capsys.readouterr()
    a, b = (open(os.path.join(f, "sweep.csv")).read() for f in (local, remote))
    assert a == b and "spearman_rho" in a
    png = str(tmp_path / "rho.png")
    assert main(["plot", local, "--kind", "sweep-correlation", "--out", png]) == 0
    rows = a.splitlines()
    assert len(rows) == 1 + 4 * 18           # 4 points x the 18 compositions of N <= 5
    for name in sorted(os.listdir(local)):
        if name.endswith(".h5"):
            ea, eb = read_catalog(os.path.join(local, name)), read_catalog(os.path.join(remote, name))
            for key in ea.entries:
                assert [c.certificate for c in ea.entries[key].clusters] == \
                       [c.certificate for c in eb.entries[key].clusters]
                for s in ea.entries[key].samples:
                    assert np.array_equal(ea.entries[key].samples[s].counts, eb.entries[key].samples[s].counts)
