"""Bad input answers in one line with exit status 2 and leaves files alone; signals leave no
orphaned worker, no temporary file and the old catalogue intact."""
import hashlib
import math
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from enumerate.grow import grow
from landscape.catalog import write_catalog
from landscape.cli import main
from landscape.potential import Potential

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("robust") / "c.h5")
    write_catalog(grow(Potential(12, 6), nmax=4, workers=1), path)
    return path


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def refused(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (argv, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("clusters: error:") and "Traceback" not in err, (argv, err)
    return lines[0]


BAD_FLOATS = st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, -1.0, 0.0]) | \
    st.floats(allow_nan=True, allow_infinity=True).filter(lambda v: not math.isfinite(v) or abs(v) > 1e3)

# option -> (command prefix, whether 0 and -1 are bad too)
NUMERIC = {
    "sample": ["--packing", "--pull", "--rate", "--t0", "--dt", "--gamma", "--min-classified"],
    "complete": ["--step-size", "--temperature", "--swap", "--pull"],
}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(command=st.sampled_from(sorted(NUMERIC)), data=st.data(), value=BAD_FLOATS)
def test_numeric_options_refuse_nan_infinity_and_out_of_range(capsys, small, command, data, value):
    option = data.draw(st.sampled_from(NUMERIC[command]))
    if value in (0.0, -1.0) and option in ("--pull", "--gamma", "--swap", "--min-classified"):
        value = -1.0 if value == 0.0 else value       # 0 is a valid pull, friction, swap or fraction
    if value == 0.0 and option == "--temperature":
        value = -1.0
    before = digest(small)
    argv = [command, small, "--composition", "2S2L"] + (["--protocol", "cooling" if option in
                                                          ("--rate", "--t0", "--dt", "--gamma") else "quench"]
                                                         if command == "sample" else [])
    refused(capsys, argv + [option, repr(value)])
    assert digest(small) == before


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(max_value=-1) | st.integers(min_value=2**63), command=st.sampled_from(["sample", "complete"]))
def test_seeds_outside_numpys_range(capsys, small, seed, command):
    extra = ["--protocol", "quench", "--composition", "2S2L"] if command == "sample" else []
    refused(capsys, [command, small] + extra + ["--seed", str(seed)])


@pytest.mark.parametrize("argv,message", [
    (["sample", "{c}", "--protocol", "quench", "--composition", "3S3L,4S2L"], "one composition"),
    (["sample", "{c}", "--protocol", "quench", "--composition", "2S2L", "--name", "."], "not allowed"),
    (["sample", "{c}", "--protocol", "quench", "--composition", "2S2L", "--runs", str(10**12)], "--runs"),
    (["sample", "{c}", "--protocol", "cooling", "--composition", "2S2L", "--dt", "0.2"], "--dt"),
    (["sample", "{c}", "--protocol", "basin-hopping", "--composition", "2S2L", "--runs", str(10**12)], "--runs"),
    (["complete", "{c}", "--steps", str(10**12)], "steps"),
    (["build", "--potential", "1e9,6", "--out", "{d}/x.h5"], "exponent"),
    (["build", "--potential", "1000,999", "--out", "{d}/x.h5"], "exponent"),
    (["build", "--ratio", "nan", "--out", "{d}/x.h5"], "ratio"),
    (["gap", "--composition", "9S9L"], "N = 18"),
    (["export", "{c}", "--format", "json", "--out", "{d}"], "directory"),
    (["plot", "{c}", "--kind", "counts", "--out", "{d}/x.txt"], ".png"),
    (["plot", "{c}", "--kind", "counts", "--out", "{d}/missing/x.png"], "no such folder"),
    (["distance", "{c}:2S2L", "{c}:2S2L:1"], "CATALOG:COMPOSITION:INDEX"),
    (["compare", "{c}", "{c}", "--threshold", "nan"], "threshold"),
])
def test_bad_input_one_line(capsys, small, argv, message):
    d = os.path.dirname(small)
    before = digest(small)
    line = refused(capsys, [a.format(c=small, d=d) for a in argv])
    assert message in line
    assert digest(small) == before


@pytest.mark.parametrize("content,message", [
    (b"species,x,y\nS,0,0\nL,\xff\xfe,1\n", "UTF-8"),
    (b"S,0,0\nL,nan,1\n", "finite"),
    (b"S,0,0\nL,inf,1\n", "finite"),
    (b"S,0,0\nL,1e400,1\n", "finite"),
])
def test_bad_coordinate_files(capsys, small, tmp_path, content, message):
    path = tmp_path / "m.csv"
    path.write_bytes(content)
    assert message in refused(capsys, ["compare", small, "--closest-to", str(path)])
    assert message in refused(capsys, ["distance", str(path), str(path)])


def test_scale_zero_or_nan(capsys, small, tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("S,0,0\nS,1,0\nL,0,1\nL,1,1\n")
    for scale in ("0", "nan", "-1"):
        assert "--scale" in refused(capsys, ["distance", str(path), str(path), "--scale", scale])


@pytest.mark.parametrize("damage,message", [
    (lambda f: f.create_dataset("junk", data=1), "size group"),
    (lambda f: f["N4/2S2L/species"].__setitem__((0, 0), 7), "species"),
    (lambda f: f["N4/2S2L/positions"].__setitem__((0, 0, 0), np.nan), "finite"),
    (lambda f: (f["N4/2S2L"].__delitem__("positions"), f["N4/2S2L"].create_dataset("positions", data=np.zeros((3, 4)))),
     "shape"),
    (lambda f: f["N4/2S2L"].__delitem__("energy"), "energy"),
    (lambda f: f.attrs.__setitem__("format_version", 99), "format version"),
])
def test_malformed_catalogues_are_refused_in_one_line(capsys, small, tmp_path, damage, message):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(open(small, "rb").read())
    with h5py.File(bad, "r+") as f:
        damage(f)
    before = digest(str(bad))
    for argv in (["counts", str(bad)], ["query", str(bad), "--format", "json"],
                 ["sample", str(bad), "--protocol", "quench", "--composition", "2S2L"]):
        assert message in refused(capsys, argv)
    assert digest(str(bad)) == before


def test_broken_pipe_ends_quietly(small):
    p = subprocess.run(f"{sys.executable} -m landscape.cli query {small} --format json | head -c 10",
                       shell=True, cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0 and "Traceback" not in p.stderr and "Exception ignored" not in p.stderr


def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except OSError:
        return []


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return False


def _start_parallel_build(path):
    """A 2-worker build that extends the file to N = 8 (growth only: several seconds, so that it is
    still growing when the test's signal arrives even on a loaded machine: to N = 7, in one full-suite
    run, it had reached its final write before the signal): workers appear with the first size grown."""
    p = subprocess.Popen([sys.executable, "-m", "landscape.cli", "build", "--nmax", "8", "--no-complete",
                          "--workers", "2", "--out", path, "--quiet"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.time() + 60
    while time.time() < deadline and len(_children(p.pid)) < 2:
        time.sleep(0.05)
    workers = _children(p.pid)
    assert len(workers) >= 2, "the build never started its workers"
    return p, workers


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and PR_SET_PDEATHSIG (Linux)")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_killed_build_leaves_no_worker_no_debris_and_the_old_file(small, tmp_path, how):
    path = str(tmp_path / "k.h5")
    path_bytes = open(small, "rb").read()
    open(path, "wb").write(path_bytes)
    p, workers = _start_parallel_build(path)
    os.kill(p.pid, how)
    out, err = p.communicate(timeout=60)
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers), "a worker outlived its parent"
    # within the first 10 s of growth no checkpoint is due: the old file is untouched
    assert open(path, "rb").read() == path_bytes
    assert sorted(os.listdir(tmp_path)) == ["k.h5"] or all(n.startswith(".k.h5.lock") or n == "k.h5"
                                                           for n in os.listdir(tmp_path))
    if how == signal.SIGTERM:
        lines = [line for line in err.strip().splitlines() if not line.startswith("resuming:")]
        assert p.returncode == 143 and lines == [
            "clusters: terminated; every catalogue holds only completed writes (a build keeps its checkpoints)"]
    if how == signal.SIGINT:
        assert p.returncode == 130 and "Traceback" not in err and "Exception ignored" not in err


@pytest.fixture
def tiny_mount(tmp_path):
    """A 240 KiB tmpfs (needs root and mount(2)): room for the 180 KiB test catalogue, not for a
    rewritten copy beside it.  Yields its folder, unmounts after."""
    folder = tmp_path / "mnt"
    folder.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=240k", "tmpfs", str(folder)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root): no full or read-only file system to test on")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def test_full_disk(capsys, small, tiny_mount):
    target = tiny_mount / "c.h5"
    target.write_bytes(open(small, "rb").read())
    before = digest(str(target))
    line = refused(capsys, ["sample", str(target), "--protocol", "quench", "--composition", "2S2L", "--runs", "50"])
    assert "space" in line.lower()
    assert digest(str(target)) == before
    assert sorted(os.listdir(tiny_mount)) == [".c.h5.lock", "c.h5"]


def test_read_only_file_system(capsys, small, tiny_mount):
    target = tiny_mount / "c.h5"
    target.write_bytes(open(small, "rb").read())
    if subprocess.run(["mount", "-o", "remount,ro", str(tiny_mount)], capture_output=True).returncode != 0:
        pytest.skip("cannot remount read-only here")
    line = refused(capsys, ["sample", str(target), "--protocol", "quench", "--composition", "2S2L", "--runs", "50"])
    assert "read-only" in line.lower()
    assert digest(str(target)) == digest(small)
