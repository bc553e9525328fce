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
from landscape.storage.hdf5 import write_catalog
from landscape.cli import main
from landscape.potentials.pair import Potential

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
    (["sample", "{c}", "--protocol", "cooling", "--composition", "2S2L", "--runs", str(10**8)], "MD protocol"),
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


def _as_from_a_terminal():
    """A shell starts background jobs with SIGINT ignored, and a command keeps an ignored SIGINT;
    these tests send it one, so it starts with the default disposition, as from a terminal."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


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
                          "--workers", "2", "--out", path, "--quiet"], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=_as_from_a_terminal)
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


# ---------------------------------------------------------------- first-contact and hostile cases

@pytest.fixture(scope="module")
def rich(small, tmp_path_factory):
    """`small` with transition states and a quench sample (N = 4, 2S2L)."""
    path = str(tmp_path_factory.mktemp("rich") / "r.h5")
    open(path, "wb").write(open(small, "rb").read())
    assert main(["connect", path, "--n", "4", "--workers", "1"]) == 0
    assert main(["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "500",
                 "--name", "q", "--workers", "1"]) == 0
    return path


def _set(f, name, index, value):
    data = f[name][()]
    data[index] = value
    del f[name]
    f[name] = data


def _cut(f, name, keep):
    data = f[name][()][:keep]
    del f[name]
    f[name] = data


G = "N4/2S2L"
DAMAGED = {
    "TS end index out of range": (lambda f: _set(f, f"{G}/transition_states/end0_index", 0, 999), "end0_index"),
    "NaN TS energy": (lambda f: _set(f, f"{G}/transition_states/energy", 0, np.nan), "transition_states/energy"),
    "NaN TS eigenvalue": (lambda f: _set(f, f"{G}/transition_states/hessian_eigenvalues", (0, 0), np.nan),
                          "hessian_eigenvalues"),
    "sample counts cut short": (lambda f: _cut(f, f"{G}/samples/q/count", 1), "samples/q/count"),
    "negative sample count": (lambda f: _set(f, f"{G}/samples/q/count", 0, -7), "samples/q/count"),
    "unknown class": (lambda f: _set(f, f"{G}/class", 0, b"bogus"), "class"),
    "NaN Hessian eigenvalue": (lambda f: _set(f, f"{G}/hessian_eigenvalues", (0, 0), np.nan), "hessian_eigenvalues"),
    "duplicate index": (lambda f: _set(f, f"{G}/index", 1, 1), "index"),
    "duplicate certificate": (lambda f: _set(f, f"{G}/certificate", 1, f[f"{G}/certificate"][0]), "certificate"),
}


@pytest.mark.parametrize("case", sorted(DAMAGED))
def test_damaged_datasets_are_refused_by_every_reader(capsys, rich, tmp_path, case):
    damage, dataset = DAMAGED[case]
    bad = tmp_path / "bad.h5"
    bad.write_bytes(open(rich, "rb").read())
    with h5py.File(bad, "r+") as f:
        damage(f)
    for argv in (["counts", str(bad)], ["query", str(bad), "--composition", "2S2L", "--sample", "q"],
                 ["paths", str(bad), "--composition", "2S2L", "--barriers"],
                 ["kinetics", str(bad), "--composition", "2S2L"], ["thermo", str(bad), "--composition", "2S2L"],
                 ["html", str(bad), "--out", str(tmp_path / "site")]):
        line = refused(capsys, argv)
        assert dataset in line and "N4/2S2L" in line, (case, argv, line)


def test_a_write_follows_a_symbolic_link_and_keeps_the_permissions(capsys, small, tmp_path):
    target = tmp_path / "real.h5"
    target.write_bytes(open(small, "rb").read())
    os.chmod(target, 0o640)
    link = tmp_path / "link.h5"
    link.symlink_to(target)
    assert main(["sample", str(link), "--protocol", "quench", "--composition", "2S2L", "--runs", "50",
                 "--name", "via-link", "--workers", "1"]) == 0
    capsys.readouterr()
    assert link.is_symlink() and os.readlink(link) == str(target)
    from landscape.storage.hdf5 import read_catalog
    assert "via-link" in read_catalog(str(target)).entries[(2, 2)].samples
    assert oct(os.stat(target).st_mode & 0o777) == oct(0o640)
    assert sorted(os.listdir(tmp_path)) == [".real.h5.lock", "link.h5", "real.h5"]


@pytest.mark.parametrize("how", ["read-only", "hard link"])
def test_a_file_a_rewrite_would_damage_is_refused_before_the_work(capsys, small, tmp_path, how):
    target = tmp_path / "c.h5"
    target.write_bytes(open(small, "rb").read())
    if how == "read-only":
        os.chmod(target, 0o444)
    else:
        os.link(target, tmp_path / "twin.h5")
    before, mode = digest(str(target)), os.stat(target).st_mode
    for argv in (["sample", str(target), "--protocol", "quench", "--composition", "2S2L", "--runs", "50"],
                 ["complete", str(target), "--n", "3"], ["connect", str(target), "--n", "3"]):
        line = refused(capsys, argv)
        assert how in line, line
    assert digest(str(target)) == before and os.stat(target).st_mode == mode


def test_first_contact_input(capsys, small, tmp_path):
    assert main(["thermo", small, "--composition", "2S2L", "--temperatures", "0.2"]) == 0
    assert len([l for l in capsys.readouterr().out.splitlines() if l.startswith("0.2")]) == 1
    assert main(["thermo", small, "--composition", "2S2L", "--temperatures", "0.1,0.2,0.3", "--format", "json"]) == 0
    import json
    assert json.loads(capsys.readouterr().out)["temperatures"] == [0.1, 0.2, 0.3]
    assert "--temperatures" in refused(capsys, ["thermo", small, "--composition", "2S2L", "--temperatures", "0,0.1"])
    assert "--scale" in refused(capsys, ["distance", f"{small}:2S2L:1", f"{small}:2S2L:2", "--scale", "0"])
    for comp in ("\u0662S2L", "\uff12S\uff12L"):                 # Arabic-Indic and fullwidth digits
        assert "malformed composition" in refused(capsys, ["query", small, "--composition", comp])
    assert "sample name" in refused(capsys, ["sample", small, "--protocol", "quench", "--composition", "2S2L",
                                             "--name", ""])
    from landscape.storage.addresses import parse_compositions
    assert parse_compositions("2S2L,3S1L,2S2L") == [(2, 2), (3, 1)]


def test_coordinate_files_with_a_byte_order_mark_bad_properties_or_too_many_bubbles(capsys, small, tmp_path):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbfS,0,0\nS,0.72,0\nL,0,0.9\nL,0.8,0.8\n")
    assert main(["identify", small, str(bom)]) == 0
    capsys.readouterr()
    bad = tmp_path / "bad.xyz"
    bad.write_text("2\nProperties=species:S:1:pos:R:x\nS 0 0 0\nS 1 0 0\n")
    assert "Properties" in refused(capsys, ["identify", small, str(bad)])
    big = tmp_path / "big.csv"
    big.write_text("".join(f"S,{k},0\n" for k in range(10000)))
    assert "at most" in refused(capsys, ["identify", small, str(big)])


def test_a_catalogue_swapped_for_another_under_a_running_command_gets_nothing(capsys, small, tmp_path):
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import Conflict, merge_samples, update_catalog
    from landscape.sampling.quench import sample_quench
    path = str(tmp_path / "s.h5")
    open(path, "wb").write(open(small, "rb").read())
    computed = read_catalog(path)
    entry = computed.entries[(2, 2)]
    s = sample_quench(entry, computed.potential, computed.settings, 50, 0, "mine", workers=1)
    other = grow(Potential(15, 8), nmax=4, workers=1)
    write_catalog(other, path)                               # the file is replaced meanwhile
    before = digest(path)
    with pytest.raises(Conflict, match="other parameters"):
        update_catalog(path, merge_samples(path, (2, 2), {"mine": s}, [c.certificate for c in entry.clusters]),
                       computed=computed)
    assert digest(path) == before
    side = [n for n in os.listdir(tmp_path) if ".unmerged-" in n]
    assert len(side) == 1 and read_catalog(str(tmp_path / side[0])).potential == computed.potential


def test_a_waiting_writer_says_whom_it_waits_for(small, tmp_path):
    from landscape.storage.updates import locked
    path = str(tmp_path / "w.h5")
    open(path, "wb").write(open(small, "rb").read())
    with locked(path):
        p = subprocess.Popen([sys.executable, "-m", "landscape.cli", "sample", path, "--protocol", "quench",
                              "--composition", "2S2L", "--runs", "50", "--workers", "1"], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = p.stderr.readline()
        assert line.startswith("waiting for pid ") and f"pid {os.getpid()}" in line and path in line
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err


def test_a_second_identical_identify_add_adds_nothing(capsys, small, tmp_path):
    from landscape.storage.hdf5 import read_catalog
    path = str(tmp_path / "i.h5")
    open(path, "wb").write(open(small, "rb").read())
    # an MS cluster the catalogue lacks: the last of 2S2L, dropped from the copy
    cat = read_catalog(path)
    c = cat.entries[(2, 2)].clusters[-1]
    m = tmp_path / "m.csv"
    m.write_text("".join(f"{'SL'[s]},{x},{y}\n" for s, (x, y) in zip(c.species, c.positions)))
    with h5py.File(path, "r+") as f:
        g = f[G]
        for name in list(g):
            if isinstance(g[name], h5py.Dataset):
                data = g[name][()][:-1]
                del g[name]
                g[name] = data
    assert main(["identify", path, str(m), "--add"]) == 0
    assert "added 1 MS clusters" in capsys.readouterr().out
    assert main(["identify", path, str(m), "--add"]) == 0
    assert "added" not in capsys.readouterr().out


def _signal_during_the_write(path, sig, name):
    p = subprocess.Popen([sys.executable, "-m", "landscape.cli", "sample", path, "--protocol", "quench",
                          "--composition", "2S2L", "--runs", "200", "--workers", "1", "--name", name], cwd=ROOT,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, preexec_fn=_as_from_a_terminal)
    folder, base = os.path.split(path)
    deadline = time.time() + 120
    while p.poll() is None and time.time() < deadline and not any(
            n.startswith(f".{base}.tmp~") for n in os.listdir(folder)):
        time.sleep(0.001)
    sent = p.poll() is None
    if sent:
        p.send_signal(sig)
    return p, p.communicate(timeout=60)[1], sent


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_during_the_write_is_answered_and_the_write_completes(small, tmp_path, sig):
    from landscape.storage.hdf5 import read_catalog
    path = str(tmp_path / "g.h5")
    open(path, "wb").write(open(small, "rb").read())
    for k in range(3):
        p, err, sent = _signal_during_the_write(path, sig, f"s{k}")
        assert "Traceback" not in err and "Exception ignored" not in err, err
        assert p.returncode == (130 if sig == signal.SIGINT else 143) if sent else p.returncode == 0, err
        # the write the signal arrived in completes: the file is whole and holds the sample
        assert f"s{k}" in read_catalog(path).entries[(2, 2)].samples
    assert not [n for n in os.listdir(tmp_path) if ".tmp~" in n]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
def test_a_worker_killed_by_sigkill_is_reported_in_one_line(small, tmp_path):
    path = str(tmp_path / "k.h5")
    open(path, "wb").write(open(small, "rb").read())
    p, workers = _start_parallel_build(path)
    os.kill(workers[0], signal.SIGKILL)
    out, err = p.communicate(timeout=120)
    lines = [line for line in err.strip().splitlines() if not line.startswith("resuming:")]
    assert p.returncode == 1 and lines == [
        "clusters: error: a worker process died (killed by a signal, or out of memory); "
        "every catalogue holds only completed writes"], err


def test_more_workers_than_cores_are_capped_with_a_note(capsys, small, tmp_path):
    from landscape.parallel import default_workers
    path = str(tmp_path / "c.h5")
    open(path, "wb").write(open(small, "rb").read())
    assert main(["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "50",
                 "--workers", "1000"]) == 0
    assert f"using {default_workers()}" in capsys.readouterr().err
