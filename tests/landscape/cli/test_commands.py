"""The clusters command line: happy paths and one-line errors with exit status 2."""
import json
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from landscape.cli import main
from landscape.settings import SurveySettings

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SHIPPED_12_6 = os.path.join(ROOT, "catalogs", "lj12-6_jkr.h5")
SHIPPED_30_50 = os.path.join(ROOT, "catalogs", "lj30-50_jkr.h5")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def counts_rows(text):
    rows = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 14 and parts[0].isdigit():
            rows[parts[1]] = [int(v) for v in parts[2:]]
    return rows


def test_counts_show_paper_numbers(capsys):
    code, out, _ = run(capsys, "counts", SHIPPED_12_6)
    rows = counts_rows(out)
    assert code == 0
    assert [rows[c][0] for c in ("3S1L", "2S2L", "1S3L")] == [2, 3, 2]
    assert rows["3S2L"][0] + rows["2S3L"][0] == 12
    assert rows["3S3L"][:4] == [24, 22, 2, 0]
    code, out, _ = run(capsys, "counts", SHIPPED_30_50)
    assert counts_rows(out)["3S3L"][0] == 28


def test_counts_say_which_search_found_what_growth_missed(capsys):
    from landscape.storage.hdf5 import read_catalog
    from landscape.model.records import FOUND_BY
    _, out, _ = run(capsys, "counts", SHIPPED_12_6)
    rows = counts_rows(out)
    entries = read_catalog(SHIPPED_12_6).at(8)
    for e in entries:
        found_by = [m.found_by for m in e.all_minima()]
        assert rows[e.name][6:] == [found_by.count(k) for _, k in FOUND_BY]
        # every minimum is growth's or one of the searches'
        assert rows[e.name][0] + rows[e.name][4] == found_by.count("growth") + sum(rows[e.name][6:])
    assert sum(rows[e.name][6] for e in entries) > 0      # N = 8 holds minima growth missed


def test_counts_and_query_show_the_clusters_the_ms_test_flags_ambiguous(capsys):
    import json
    from landscape.storage.hdf5 import read_catalog, shipped_catalogs
    flagged = 0
    for name, path in shipped_catalogs().items():
        catalog = read_catalog(path)
        _, out, _ = run(capsys, "counts", path)
        rows = counts_rows(out)
        for e in catalog.entries.values():
            assert rows[e.name][5] == sum(c.ambiguous for c in e.clusters), (name, e.name)
            flagged += rows[e.name][5]
        _, out, _ = run(capsys, "query", path, "--n", "8", "--format", "json")
        shown = {(r["composition"], r["index"]) for r in json.loads(out) if r["ambiguous"]}
        assert shown == {(e.name, c.index) for e in catalog.at(8) for c in e.clusters if c.ambiguous}, name
    assert flagged > 0                                   # the shipped files do hold flagged clusters


def test_counts_show_the_stored_checks(capsys, tmp_path):
    from enumerate.check_record import shown_curves, tail_of_curve
    from landscape.storage.hdf5 import read_catalog
    code, out, _ = run(capsys, "counts", SHIPPED_12_6, "--checks")
    assert code == 0
    rows = {}
    for line in out.split("# the strongest completeness check")[1].splitlines():
        parts = line.split()
        if len(parts) == 14 and parts[0].isdigit():
            rows[parts[1]] = parts
    catalog = read_catalog(SHIPPED_12_6)
    checked = {e.name: shown_curves(e) for e in catalog.entries.values() if shown_curves(e)}
    assert checked and set(rows) == set(checked)
    for name, record in checked.items():
        assert int(rows[name][2]) == record["minima_before"]
        assert rows[name][8] == str(record.get("added_by_neighbourhood_only", "-"))
        assert rows[name][9] == f"{record['last_new_step']}/{record['bh_steps']}"
        survey_curve = record.get("saturation_nbhd_copies")
        assert rows[name][13] == (str(tail_of_curve(survey_curve, record["saturation_nbhd_minima"]))
                                  if survey_curve else "-")
    # a catalogue without checks says so
    small = tmp_path / "small.h5"
    run(capsys, "build", "--nmax", "3", "--out", str(small), "--workers", "1", "--quiet")
    code, out, _ = run(capsys, "counts", str(small), "--checks")
    assert code == 0 and "no completeness check with saturation curves stored" in out
    # the shipped N <= 7 checks (basin hopping alone, before curves were stored) are named only
    older = {e.name for e in catalog.entries.values() if e.completeness and not shown_curves(e)}
    _, out, _ = run(capsys, "counts", SHIPPED_12_6, "--checks")
    assert older and set(out.split("not shown:")[1].splitlines()[0].split()) == older


def test_query_json(capsys):
    code, out, _ = run(capsys, "query", SHIPPED_12_6, "--composition", "3S3L", "--format", "json")
    records = json.loads(out)
    assert code == 0 and len(records) == 24
    first = records[0]
    assert set(first) == {"n", "composition", "index", "energy_per_bubble", "n_contacts", "class",
                          "ambiguous", "certificate", "positions", "species", "found_by"}
    assert first["species"] == ["S", "S", "S", "L", "L", "L"] and len(first["positions"]) == 6
    assert [r["index"] for r in records] == list(range(1, 25))


def test_query_filters_table_and_csv(capsys):
    code, out, _ = run(capsys, "query", SHIPPED_12_6, "--n", "6", "--class", "hyperstatic")
    assert code == 0 and out.count("hyperstatic") == 2 + 1 + 1 + 2   # 4S2L, 3S3L, 2S4L, 1S5L
    code, out, _ = run(capsys, "query", SHIPPED_12_6, "--composition", "3S1L", "--format", "csv")
    lines = out.strip().splitlines()
    assert lines[0].startswith("n,composition,index") and len(lines) == 3


def test_build_small_catalogue_and_extend(capsys, tmp_path):
    out_path = tmp_path / "c.h5"
    code, out, _ = run(capsys, "build", "--nmax", "4", "--out", str(out_path), "--workers", "1", "--quiet")
    assert code == 0 and out_path.exists() and "2S2L" in out
    code, out, _ = run(capsys, "build", "--nmax", "5", "--out", str(out_path), "--workers", "1", "--quiet")
    assert code == 0 and "reused 12 compositions" in out
    assert counts_rows(out)["3S2L"][0] == 6


BAD = [
    (["build", "--potential", "6,6"], "exponents must differ"),
    (["build", "--potential=-12,6"], "positive"),
    (["build", "--potential", "12"], "m,n"),
    (["build", "--ratio", "0"], "ratio"),
    (["build", "--ratio", "-1.4"], "ratio"),
    (["build", "--mixing", "magic"], "unknown mixing rule"),
    (["build", "--compositions", "3X3L"], "malformed composition"),
    (["build", "--nmax", "1"], "--nmax"),
    (["build", "--nmax", "40"], "--nmax"),
    (["build", "--nmax", "12"], "between 2 and 11"),
    (["build", "--compositions", "4S4L", "--nmax", "6"], "N = 8 > --nmax 6"),
    (["build", "--cutoff", "abc"], "cutoff"),
    (["build", "--workers", "0"], "--workers"),
    (["build", "--mode-amplitudes", "0.6,abc"], "--mode-amplitudes"),
    (["build", "--mode-amplitudes", "nan"], "--mode-amplitudes"),
    (["build", "--mode-amplitudes", "0.6,-1"], "--mode-amplitudes"),
    (["build", "--mode-amplitudes", "inf"], "--mode-amplitudes"),
    (["query", SHIPPED_12_6, "--n", "12"], "N = 12 is not in"),
    (["query", SHIPPED_12_6, "--composition", "33"], "malformed composition"),
    (["query", SHIPPED_12_6, "--class", "wobbly"], "--class"),
    (["counts", "/nonexistent/file.h5"], "no such catalogue"),
    (["certify", SHIPPED_12_6, "--n", "9"], "N <= 8"),
    (["certify", SHIPPED_12_6, "--embeddings", "0"], "embeddings"),
    (["certify", SHIPPED_12_6, "--seed", "-1"], "seed"),
    (["frobnicate"], "invalid choice"),
]


@pytest.mark.parametrize("argv,message", BAD)
def test_bad_input_one_line_exit_2(capsys, tmp_path, argv, message):
    argv = [a for a in argv]
    if argv[0] == "build":
        argv += ["--out", str(tmp_path / "never.h5"), "--quiet"]
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert "Traceback" not in err
    assert not (tmp_path / "never.h5").exists()


def test_files_that_are_not_catalogues_are_refused_and_left_alone(capsys, tmp_path):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = 1
    before = plain.read_bytes()
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(open(SHIPPED_12_6, "rb").read()[:5000])
    for argv in (["counts", str(plain)], ["query", str(truncated)],
                 ["build", "--nmax", "3", "--out", str(plain), "--quiet"]):
        code, _, err = run(capsys, *argv)
        assert code == 2 and len(err.strip().splitlines()) == 1
    assert plain.read_bytes() == before


def test_console_script_exit_status(tmp_path):
    result = subprocess.run([sys.executable, "-m", "landscape.cli", "build", "--potential", "5,5",
                             "--out", str(tmp_path / "x.h5")], capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.strip() == "clusters: error: exponents must differ (m = n = 5 is not a valid potential)"


def test_complete_sample_query_plot_end_to_end(capsys, tmp_path):
    path = tmp_path / "c.h5"
    assert run(capsys, "build", "--nmax", "5", "--out", str(path), "--workers", "1", "--quiet")[0] == 0
    code, out, _ = run(capsys, "complete", str(path), "--n", "5", "--steps", "200", "--chains", "2", "--workers", "1")
    assert code == 0 and "no minimum outside the catalogue was found" in out
    from landscape.storage.hdf5 import read_catalog
    entry = read_catalog(str(path)).entries[(3, 2)]
    assert entry.completeness["visited_catalogued_clusters"] == 6 and entry.completeness["new_clusters"] == 0
    code, out, _ = run(capsys, "sample", str(path), "--protocol", "quench", "--composition", "3S2L",
                       "--runs", "600", "--seed", "4", "--name", "q", "--workers", "1")
    assert code == 0 and "600 runs" in out
    code, _, err = run(capsys, "sample", str(path), "--protocol", "quench", "--composition", "3S2L",
                       "--runs", "600", "--seed", "4", "--name", "q")
    assert code == 2 and "already has a sample named 'q'" in err
    code, out, _ = run(capsys, "query", str(path), "--composition", "3S2L", "--sample", "q", "--format", "json")
    records = json.loads(out)
    assert abs(sum(r["probability"] for r in records) - 1) < 1e-12
    png = tmp_path / "ep.png"
    code, out, _ = run(capsys, "plot", str(path), "--kind", "energy-probability", "--composition", "3S2L",
                       "--sample", "q", "--out", str(png))
    assert code == 0 and "Spearman" in out and png.read_bytes()[:4] == b"\x89PNG"
    code, _, err = run(capsys, "plot", str(path), "--kind", "energy-probability", "--composition", "2S3L")
    assert code == 2 and "no sample yet" in err


def test_distance_compare_gap_export_commands(capsys, tmp_path):
    code, out, _ = run(capsys, "distance", f"{SHIPPED_12_6}:3S3L:1", f"{SHIPPED_12_6}:3S3L:1")
    assert code == 0 and "Delta R = 0.000000" in out
    code, out, _ = run(capsys, "distance", f"{SHIPPED_12_6}:3S3L:1", f"{SHIPPED_30_50}:3S3L:2")
    assert code == 0 and float(out.split()[3]) > 0
    code, _, err = run(capsys, "distance", f"{SHIPPED_12_6}:3S3L:99", f"{SHIPPED_12_6}:3S3L:1")
    assert code == 2 and "clusters 1..24" in err
    code, out, _ = run(capsys, "compare", SHIPPED_12_6, SHIPPED_30_50, "--composition", "3S3L")
    assert code == 0 and "22 same, 2 changed, 0 only-in-A, 4 only-in-B" in out
    png = tmp_path / "gap.png"
    code, out, _ = run(capsys, "gap", "--potentials", "12,6", "30,50", "--catalogs",
                       os.path.dirname(SHIPPED_12_6), "--out", str(png))
    assert code == 0 and png.exists() and "open" in out
    xyz = tmp_path / "c.extxyz"
    code, out, _ = run(capsys, "export", SHIPPED_12_6, "--format", "extxyz", "--composition", "3S3L", "--out", str(xyz))
    assert code == 0 and "wrote 24 clusters" in out
    gal = tmp_path / "g.svg"
    code, out, _ = run(capsys, "plot", SHIPPED_30_50, "--kind", "gallery", "--composition", "3S3L", "--out", str(gal))
    assert code == 0 and gal.read_text().lstrip().startswith("<?xml")


def test_cooling_insertion_fit_orders_probabilities_commands(capsys, tmp_path):
    path = tmp_path / "c.h5"
    assert run(capsys, "build", "--nmax", "4", "--out", str(path), "--workers", "1", "--quiet")[0] == 0
    code, out, _ = run(capsys, "sample", str(path), "--protocol", "cooling", "--composition", "2S2L", "--runs", "200",
                       "--rate", "0.1", "--boundary", "closed", "--name", "p1", "--workers", "1")
    assert code == 0 and "200 runs" in out
    code, out, _ = run(capsys, "sample", str(path), "--protocol", "insertion", "--composition", "2S2L",
                       "--order", "all", "--runs", "60", "--name", "ins", "--workers", "1")
    assert code == 0 and "6 insertion orders" in out
    target = tmp_path / "target.csv"
    target.write_text("index,probability\n1,0.2\n2,0.5\n3,0.3\n")
    code, out, _ = run(capsys, "fit-orders", str(path), "--composition", "2S2L", "--target", str(target))
    assert code == 0 and "rms deviation from the target" in out
    png = tmp_path / "p.png"
    code, out, _ = run(capsys, "plot", str(path), "--kind", "probabilities", "--composition", "2S2L",
                       "--samples", "p1,ins-LLSS", "--out", str(png))
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    code, _, err = run(capsys, "sample", str(path), "--protocol", "insertion", "--composition", "2S2L",
                       "--order", "LLLS", "--runs", "10")
    assert code == 2 and "does not match composition" in err
    code, _, err = run(capsys, "sample", str(path), "--protocol", "cooling", "--composition", "2S2L",
                       "--rate", "5", "--runs", "10")
    assert code == 2 and "--rate" in err


def test_measured_cluster_csv_distance_and_closest_to(capsys, tmp_path):
    from landscape.storage.hdf5 import read_catalog
    c = read_catalog(SHIPPED_12_6).entries[(3, 3)].clusters[6]
    measured = tmp_path / "measured.csv"
    # a 'measurement' in millimetres (sigma_LL = 2.5 mm), rotated and with the bubbles shuffled
    theta = 0.4
    R = [[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]]
    rows = [("SL"[s], *(2.5 * (np.array(R) @ p))) for p, s in zip(c.positions, c.species)][::-1]
    measured.write_text("species,x,y\n" + "".join(f"{s},{x},{y}\n" for s, x, y in rows))
    code, out, _ = run(capsys, "distance", str(measured), f"{SHIPPED_12_6}:3S3L:7", "--scale", "0.4")
    assert code == 0 and float(out.split()[3]) < 1e-6
    code, out, _ = run(capsys, "compare", SHIPPED_12_6, "--closest-to", str(measured), "--scale", "0.4")
    first = [line.split() for line in out.splitlines() if line.strip().startswith("1 ")][0]
    assert code == 0 and first[1] == "7"


def test_pixel_coordinates_get_a_units_hint(capsys):
    pixels = os.path.join(ROOT, "docs", "px_example.csv")
    code, out, err = run(capsys, "distance", f"{SHIPPED_12_6}:3S3L:19", pixels)
    assert code == 0 and "--scale" in err and "not in sigma_LL units" in err
    code, out, err = run(capsys, "identify", SHIPPED_12_6, pixels, "--scale", "0.00474")
    assert code == 0 and "cluster 19" in out and "hint" not in out


@pytest.mark.parametrize("relax", [[], ["--no-relax"]])
def test_identify_refuses_a_configuration_whose_energy_overflows(capsys, tmp_path, relax):
    # 1e-30 sigma_LL apart: (sigma/r)^12 overflows to an infinite energy, no start for a minimiser
    path = tmp_path / "close.csv"
    path.write_text("species,x,y\nS,0,0\nS,1e-30,0\nL,1,0\nL,0,1\n")
    code, out, err = run(capsys, "identify", SHIPPED_12_6, str(path), *relax)
    assert code == 2 and out == ""
    assert err.strip().count("\n") == 0 and "not finite: bubbles 1 and 2 are 1e-30 sigma_LL apart" in err


def test_build_to_eight_checks_each_size_by_default_and_plots_saturation(capsys, tmp_path):
    from landscape.storage.hdf5 import read_catalog
    path = tmp_path / "s8.h5"
    code, out, err = run(capsys, "build", "--nmax", "8", "--compositions", "8S0L", "--out", str(path), "--workers",
                         "1", "--quiet", "--steps", "60", "--chains", "2", "--quenches", "300")
    assert code == 0 and "N = 8 >= 8" in err and "completeness check:" in out
    catalog = read_catalog(str(path))
    for n in range(2, 9):
        record = catalog.entries[(n, 0)].completeness
        assert record["quench_runs"] == 300 and record["steps_total"] == 120
        assert len(record["saturation_quench_trials"]) == len(record["saturation_quench_minima"]) > 1
        # the third search by default: every catalogued minimum displaced the default number of times
        k = SurveySettings.perturbations
        assert record["nbhd_perturbations"] == k and record["nbhd_trials"] >= k * record["minima_before"]
    png = tmp_path / "sat.png"
    code, out, _ = run(capsys, "plot", str(path), "--kind", "saturation", "--out", str(png))
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    counts = tmp_path / "counts.png"
    code, out, _ = run(capsys, "plot", str(path), "--kind", "counts", "--with", SHIPPED_30_50, "--out", str(counts))
    assert code == 0 and counts.read_bytes()[:4] == b"\x89PNG"
    # a second run has nothing to do; --no-complete is honoured for a fresh file
    code, out, _ = run(capsys, "build", "--nmax", "8", "--compositions", "8S0L", "--out", str(path), "--quiet")
    assert code == 0 and "untouched" in out
    other = tmp_path / "n8.h5"
    code, out, err = run(capsys, "build", "--nmax", "8", "--compositions", "8S0L", "--out", str(other), "--workers",
                         "1", "--quiet", "--no-complete")
    assert code == 0 and "completeness check" not in out
    assert not read_catalog(str(other)).entries[(8, 0)].completeness
    code, _, err = run(capsys, "plot", str(other), "--kind", "saturation")
    assert code == 2 and "no saturation curves" in err


def test_a_build_stopped_during_its_check_resumes_with_the_unchecked(capsys, tmp_path, monkeypatch):
    import enumerate.completeness as completeness
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import Checkpoints
    monkeypatch.setattr(Checkpoints, "SECONDS", 0.0)        # a checkpoint after every composition
    real, calls = completeness.finish_check, []

    def stop_at_the_sixth(*args, **kwargs):
        calls.append(1)
        if len(calls) == 6:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(completeness, "finish_check", stop_at_the_sixth)
    argv = ["build", "--nmax", "4", "--complete", "--workers", "1", "--quiet", "--steps", "20", "--quenches", "50"]
    path, whole = tmp_path / "stopped.h5", tmp_path / "whole.h5"
    assert run(capsys, *argv, "--out", str(path))[0] == 130
    checked = [k for k, e in read_catalog(str(path)).entries.items() if e.completeness]
    assert len(checked) == 5                     # the five checks before the interruption were kept
    monkeypatch.setattr(completeness, "finish_check", real)
    code, _, err = run(capsys, *argv, "--out", str(path))
    assert code == 0 and "not yet checked" in err
    assert run(capsys, *argv, "--out", str(whole))[0] == 0
    a, b = read_catalog(str(path)), read_catalog(str(whole))
    assert sorted(a.entries) == sorted(b.entries)
    for k, e in a.entries.items():
        assert len(e.completeness_history) == 1
        record, other = dict(e.completeness), dict(b.entries[k].completeness)
        record.pop("ran"), other.pop("ran")
        assert record == other


def test_every_command_takes_an_n11_catalogue(capsys, tmp_path):
    """N up to 11 (the limit) for every command: the monodisperse S line to N = 11 (checked from N = 8 on)."""
    from landscape.storage.hdf5 import read_catalog
    path = str(tmp_path / "n11.h5")
    code, out, err = run(capsys, "build", "--nmax", "11", "--compositions", "11S0L", "--out", path, "--workers", "2",
                         "--quiet", "--steps", "100", "--chains", "2", "--quenches", "500")
    assert code == 0, err
    entry = read_catalog(path).entries[(11, 0)]
    assert entry.clusters and entry.completeness["minima_after"] == len(entry.all_minima())
    code, out, _ = run(capsys, "counts", path)
    assert code == 0 and "11S0L" in out
    code, out, _ = run(capsys, "query", path, "--composition", "11S0L", "--format", "json")
    assert code == 0 and len(json.loads(out)) == len(entry.clusters)
    code, out, err = run(capsys, "sample", path, "--composition", "11S0L", "--protocol", "quench", "--runs", "600",
                         "--seed", "1", "--quiet", "--workers", "2")
    assert code == 0, err
    code, out, err = run(capsys, "connect", path, "--composition", "11S0L", "--quiet", "--workers", "2")
    assert code == 0, err
    stored = read_catalog(path).entries[(11, 0)]
    assert stored.transition_states and stored.samples
    for argv in (["plot", path, "--kind", "saturation", "--n", "11"],
                 ["plot", path, "--kind", "disconnectivity", "--composition", "11S0L"],
                 ["plot", path, "--kind", "gallery", "--composition", "11S0L"]):
        png = tmp_path / f"{argv[3]}.png"
        code, _, err = run(capsys, *argv, "--out", str(png))
        assert code == 0 and png.read_bytes()[:4] == b"\x89PNG", err
    xyz = tmp_path / "n11.xyz"
    code, _, err = run(capsys, "export", path, "--composition", "11S0L", "--format", "extxyz", "--out", str(xyz))
    assert code == 0 and xyz.read_text().count("Properties=") == len(stored.clusters), err
    code, out, err = run(capsys, "paths", path, "--composition", "11S0L", "--from", "2", "--to", "1")
    assert code == 0 and "highest transition state" in out, err


def test_explain_predicts_a_protocol2_sample_by_the_assembly_chain(capsys, tmp_path):
    """A protocol-2 sample gets a fourth prediction, the assembly chain with the sample's own
    settings, with the parent each cluster is mostly made from; the plot gets its panel."""
    path = str(tmp_path / "c.h5")
    assert run(capsys, "build", "--nmax", "4", "--out", path, "--quiet")[0] == 0
    assert run(capsys, "connect", path, "--quiet")[0] == 0
    code, _, err = run(capsys, "sample", path, "--protocol", "insertion", "--order", "LSLS", "--composition", "2S2L",
                       "--runs", "300", "--quiet", "--name", "p2")
    assert code == 0, err
    code, out, err = run(capsys, "explain", path, "--composition", "2S2L", "--sample", "p2", "--assembly-runs", "40")
    assert code == 0, err
    assert "assembled_mostly_from" in out and "fragmented" in out
    row = next(line.split() for line in out.splitlines() if line.strip().startswith("assembly "))
    assert 0 <= float(row[1]) <= 1                  # its total variation to the sample
    png = tmp_path / "e.png"
    code, _, err = run(capsys, "plot", path, "--kind", "explain", "--composition", "2S2L", "--sample", "p2",
                       "--out", str(png))
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG", err
    code, _, err = run(capsys, "explain", path, "--composition", "2S2L", "--sample", "p2", "--assembly-runs", "0")
    assert code == 2 and "--assembly-runs" in err


def test_certify_stores_its_record_and_counts_show_it(capsys, tmp_path):
    from landscape.storage.hdf5 import read_catalog
    path = str(tmp_path / "c.h5")
    assert run(capsys, "build", "--nmax", "5", "--out", path, "--workers", "1", "--quiet")[0] == 0
    details = tmp_path / "graphs.csv"
    code, out, err = run(capsys, "certify", path, "--n", "5", "--workers", "2", "--quiet", "--embeddings", "8",
                         "--details", str(details))
    assert code == 0 and "no minimum outside the catalogue was found" in out, err
    entries = read_catalog(path).at(5)
    for e in entries:
        r = e.graph_certificate
        assert r["clusters_among_candidates"] == r["clusters"] == len(e.clusters) and r["settings_embeddings"] == 8
    rows = details.read_text().splitlines()[1:]
    assert len(rows) == sum(e.graph_certificate["graphs_planar"] for e in entries)
    assert sum(row.split(",")[4] == "catalogued" for row in rows) == sum(e.graph_certificate["outcome_catalogued"]
                                                                         for e in entries)
    code, out, _ = run(capsys, "counts", path, "--checks")
    table = out.split("# the graph-side certificate")[1]
    rows = {line.split()[1]: line.split() for line in table.splitlines() if line[:1].isdigit()}
    assert set(rows) == {e.name for e in entries}
    assert all(int(rows[e.name][12]) == len(e.clusters) for e in entries)
    assert counts_rows(out)["3S2L"][10] == 0      # by_graphs: nothing added


def test_explain_finds_the_quench_sample_for_the_basins_by_its_protocol(capsys, tmp_path, monkeypatch):
    """Without a sample named 'quench' (the shipped name), explain takes the largest random-quench
    sample as the basin volumes, and with it basin_anneal; so do its plot and kinetics --start
    basin.  A --basin-sample that is not there is refused in one line, not left out."""
    from landscape.views import plots
    path = str(tmp_path / "c.h5")
    assert run(capsys, "build", "--nmax", "4", "--out", path, "--workers", "1", "--quiet")[0] == 0
    assert run(capsys, "connect", path, "--composition", "2S2L", "--quiet")[0] == 0
    code, _, err = run(capsys, "kinetics", path, "--composition", "2S2L", "--start", "basin")
    assert code == 2 and "needs a random-quench sample" in err and len(err.strip().splitlines()) == 1
    for argv in (["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "500", "--quiet"],
                 ["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "100", "--quiet"],
                 ["sample", path, "--protocol", "cooling", "--composition", "2S2L", "--runs", "200", "--name", "c",
                  "--quiet"]):
        assert run(capsys, *argv)[0] == 0
    code, out, err = run(capsys, "explain", path, "--composition", "2S2L", "--sample", "c")
    assert code == 0, err
    assert "basins of 'quench-seed0-runs500'" in out and "basin_anneal" in out.split("prediction")[1]
    drawn = {}
    monkeypatch.setattr(plots, "explain", lambda catalog, entry, sample, pred, out: drawn.update(pred))
    assert run(capsys, "plot", path, "--kind", "explain", "--composition", "2S2L", "--sample", "c")[0] == 0
    assert "basin" in drawn and "basin_anneal" in drawn
    code, out, err = run(capsys, "kinetics", path, "--composition", "2S2L", "--start", "basin")
    assert code == 0 and "start: basin" in out, err
    code, _, err = run(capsys, "explain", path, "--composition", "2S2L", "--sample", "c", "--basin-sample", "nope")
    assert code == 2 and "no sample 'nope'" in err
