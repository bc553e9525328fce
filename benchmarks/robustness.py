"""Rerun the hostile cases of the robustness report and print what happened.

    python benchmarks/robustness.py [--repeat 3]

Each case works on a fresh N <= 4 (12,6) catalogue in a temporary folder: concurrent writers,
signals to a parallel command (a sweep among them, then the sweep again) and during the
catalogue write, the file swapped for another
potential's catalogue under a running command, read-only files, symbolic and hard links, nine
kinds of damaged dataset read by six commands, oversized input and --workers beyond the cores,
and the debris a SIGKILLed writer leaves for the next write.  For each it counts

    one-line    refusals in one line "clusters: error: ..." (exit 1 or 2), where one is promised
    tracebacks  runs whose stderr holds a Python traceback or "Exception ignored"
    silent      bad input accepted (exit 0), or a signal answered with exit 0
    lost        results a command reported as stored that the right file lacks, results stored
                in the wrong file, or an old file changed by an interrupted command
    orphans     worker processes alive after their parent ended
    debris      temporary files or folders left after the command (and, for the debris cases,
                after the next write)

Linux only (/proc, signals).
"""
from __future__ import annotations

import argparse
import hashlib
import itertools
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

from landscape.storage.hdf5 import read_catalog

CLI = [sys.executable, "-m", "landscape.cli"]


def sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except OSError:
        return []


def workers_of(pid):
    """The worker processes of `pid` (forks that carry its command line, not helpers it runs)."""
    def cmdline(c):
        try:
            with open(f"/proc/{c}/cmdline") as f:
                return f.read()
        except OSError:
            return ""
    return [c for c in children(pid) if "landscape.cli" in cmdline(c)]


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return False


FIELDS = ("one-line", "tracebacks", "silent", "lost", "orphans", "debris")
_MOMENTS = itertools.count()     # seeds of the random moments at which cases kill: each run its own


def outcome(**counts):
    return {f: counts.get(f.replace("-", "_"), 0) for f in FIELDS}


def _as_from_a_terminal():
    """Background jobs of a shell start with SIGINT ignored; the cases send SIGINT as Ctrl-C would."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(argv, **kw):
    return subprocess.Popen(CLI + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_as_from_a_terminal, **kw)


def run(argv):
    p = subprocess.run(CLI + argv, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def traceback(err):
    return int("Traceback" in err or "Exception ignored" in err)


def one_line(code, err):
    lines = err.strip().splitlines()
    return int(code in (1, 2) and len(lines) == 1 and lines[0].startswith("clusters: error:"))


_BUILT = {}


def fresh_catalog(folder, nmax=4, name="c.h5", potential="12,6"):
    """A copy of a catalogue built once per run of this script (N <= nmax)."""
    key = (nmax, potential)
    if key not in _BUILT:
        _BUILT[key] = os.path.join(tempfile.mkdtemp(prefix="robustness-"), f"{nmax}-{potential}.h5")
        subprocess.run(CLI + ["build", "--nmax", str(nmax), "--potential", potential, "--out", _BUILT[key],
                              "--quiet", "--workers", "1"], check=True, stdout=subprocess.DEVNULL)
    path = os.path.join(folder, name)
    shutil.copyfile(_BUILT[key], path)
    return path


def debris(folder):
    """Temporary files and folders a writer left (its own names, and the old tempfile ones)."""
    return [n for n in os.listdir(folder) if ".tmp~" in n or ".old~" in n or n.endswith(".tmp")
            or n.startswith(".site-") or ".old-" in n]


def sample_job(path, name, runs=3000, composition="2S2L"):
    return ["sample", path, "--protocol", "quench", "--composition", composition, "--runs", str(runs),
            "--name", name, "--workers", "1"]


def samples_of(path, key=(2, 2)):
    return read_catalog(path).entries[key].samples


def concurrent(folder, jobs, check):
    """Start every job at once; check(results) -> number of lost updates."""
    running = [start(j) for j in jobs]
    results = [(p.wait(timeout=600), p.stdout.read(), p.stderr.read()) for p in running]
    return outcome(lost=check(results), debris=len(debris(folder)),
                   tracebacks=sum(traceback(err) for _, _, err in results))


def case_two_samplers(folder):
    path = fresh_catalog(folder)
    def check(results):
        have = samples_of(path)
        return sum(code == 0 and name not in have for (code, _, _), name in zip(results, ("a", "b")))
    return concurrent(folder, [sample_job(path, "a"), sample_job(path, "b")], check)


def case_same_name(folder):
    path = fresh_catalog(folder)
    def check(results):
        stored = sum(code == 0 for code, _, _ in results)
        kept = sum("kept in" in err or "already has a sample" in err for _, _, err in results)
        return 0 if stored == 1 and kept == 1 else 1
    return concurrent(folder, [sample_job(path, "a"), sample_job(path, "a")], check)


def case_sample_beside_complete(folder):
    path = fresh_catalog(folder)
    def check(results):
        c = read_catalog(path)
        lost = int(results[0][0] == 0 and "a" not in c.entries[(2, 2)].samples)
        return lost + int(results[1][0] == 0 and not c.entries[(2, 2)].completeness)
    return concurrent(folder, [sample_job(path, "a"), ["complete", path, "--n", "4", "--steps", "300",
                                                         "--workers", "1"]], check)


def case_sample_beside_build(folder):
    path = fresh_catalog(folder, nmax=3)
    def check(results):
        c = read_catalog(path)
        return int(results[0][0] == 0 and "a" not in c.entries[(1, 1)].samples) + \
            int(results[1][0] == 0 and (3, 2) not in c.entries)
    return concurrent(folder, [sample_job(path, "a", composition="1S1L"),
                               ["build", "--nmax", "5", "--out", path, "--quiet", "--workers", "1"]], check)


def case_two_builds_one_out(folder):
    path = os.path.join(folder, "d.h5")
    def check(results):
        c = read_catalog(path)
        wrote = [code == 0 and "wrote" in out for code, out, _ in results]
        said_conflict = sum("kept in" in err or "other parameters" in err for _, _, err in results)
        return 0 if sum(wrote) == 1 and said_conflict == 1 and c.potential.m in (12, 30) else 1
    return concurrent(folder, [["build", "--nmax", "5", "--out", path, "--quiet", "--workers", "1"],
                               ["build", "--nmax", "5", "--potential", "30,50", "--out", path, "--quiet",
                                "--workers", "1"]], check)


def case_link_and_target(folder):
    """Two samplers, one through a symbolic link and one on its target: both land in the target."""
    path = fresh_catalog(folder)
    link = os.path.join(folder, "link.h5")
    os.symlink(path, link)
    def check(results):
        have = samples_of(path)
        return sum(code == 0 and name not in have for (code, _, _), name in zip(results, ("a", "b"))) + \
            int(not os.path.islink(link))
    return concurrent(folder, [sample_job(link, "a"), sample_job(path, "b")], check)


def signal_parallel(argv, how, delay=0.0):
    """Start a parallel command, send `how` `delay` s after both its workers are up, and reap:
    (the process, its stderr, how many workers were still alive a second after it ended)."""
    p = start(argv)
    deadline = time.time() + 60
    while time.time() < deadline and len(workers_of(p.pid)) < 2:
        time.sleep(0.02)
    workers = workers_of(p.pid)
    time.sleep(delay)
    os.kill(p.pid, how)
    p.wait(timeout=60)
    err = p.stderr.read()
    time.sleep(1.0)
    orphans = sum(alive(w) for w in workers)
    for w in workers:
        if alive(w):
            os.kill(w, signal.SIGKILL)
    return p, err, orphans


def case_signal(folder, command, how):
    path = fresh_catalog(folder)
    before = sha(path)
    argv = {"build": ["build", "--nmax", "7", "--out", path, "--quiet", "--workers", "2"],
            "complete": ["complete", path, "--steps", "20000", "--chains", "4", "--workers", "2"],
            "sample": ["sample", path, "--protocol", "quench", "--composition", "2S2L", "--runs", "200000",
                       "--name", "s", "--workers", "2"]}[command]
    p, err, orphans = signal_parallel(argv, how)
    return outcome(lost=int(sha(path) != before), orphans=orphans, debris=len(debris(folder)),
                   tracebacks=traceback(err), silent=int(p.returncode == 0))


def case_signal_sweep(folder, how):
    """`how` to a parallel sweep at a random moment (seeded), then the same sweep again: every
    point file the first left is a readable catalogue of its point, the rerun completes the grid
    (keeping those), and neither leaves debris once the rerun is done."""
    out = os.path.join(folder, "sweep")
    argv = ["sweep", "--out", out, "--potentials", "12,6", "--mixing", "jkr,cubic", "--ratios", "1.2,1.3,1.4,1.5",
            "--nmax", "7", "--workers", "2", "--quiet"]          # 8 points, about 14 s warm on 2 cores
    p, err, orphans = signal_parallel(argv, how, np.random.default_rng(next(_MOMENTS)).uniform(0.5, 8.0))
    left = [n for n in os.listdir(out) if n.endswith(".h5") and not n.startswith(".")] if os.path.isdir(out) else []
    unreadable = 0
    for n in left:
        try:
            read_catalog(os.path.join(out, n))
        except Exception:
            unreadable += 1
    code, _, err2 = run(argv)
    points = [n for n in os.listdir(out) if n.endswith(".h5") and not n.startswith(".")]
    return outcome(lost=unreadable + int(code != 0 or len(points) != 8), orphans=orphans,
                   debris=len(debris(out)), tracebacks=traceback(err) + traceback(err2),
                   silent=int(p.returncode == 0))


def signal_at_the_write(path, how, name):
    """Start a sample and send `how` the moment its temporary catalogue appears; returns the
    process's exit status and stderr, and whether the signal was sent during the write."""
    p = start(sample_job(path, name, runs=200))
    folder, base = os.path.split(path)
    deadline = time.time() + 120
    while p.poll() is None and time.time() < deadline and not any(
            n.startswith(f".{base}.tmp~") for n in os.listdir(folder)):
        time.sleep(0.0005)
    sent = p.poll() is None
    if sent:
        p.send_signal(how)
    _, err = p.communicate(timeout=60)
    return p.returncode, err, sent


def case_signal_at_the_write(folder, how):
    """A signal while the catalogue is written: the write completes, then the command ends
    with 128 + signal; the file is whole and holds the sample."""
    path = fresh_catalog(folder)
    code, err, sent = signal_at_the_write(path, how, "s")
    lost = int("s" not in samples_of(path))
    return outcome(tracebacks=traceback(err), silent=int(sent and code == 0), lost=lost,
                   debris=len(debris(folder)))


def case_kill_at_the_write(folder):
    """SIGKILL while the catalogue is written leaves its temporary file; the next write removes it."""
    path = fresh_catalog(folder)
    p = start(sample_job(path, "s", runs=200))
    deadline = time.time() + 120
    while p.poll() is None and time.time() < deadline and not debris(folder):
        time.sleep(0.0005)
    p.kill()
    p.communicate(timeout=60)
    code, _, err = run(sample_job(path, "t", runs=50))
    return outcome(tracebacks=traceback(err), lost=int(code != 0 or "t" not in samples_of(path)),
                   debris=len(debris(folder)))


def case_kill_html(folder):
    """SIGKILL of html at a random moment; the next html cleans what it left."""
    path = fresh_catalog(folder)
    site = os.path.join(folder, "site")
    assert run(["html", path, "--out", site])[0] == 0
    p = start(["html", path, "--out", site])
    time.sleep(np.random.default_rng(next(_MOMENTS)).uniform(0.3, 2.0))
    p.kill()
    p.communicate(timeout=60)
    code, _, err = run(["html", path, "--out", site])
    return outcome(tracebacks=traceback(err), lost=int(code != 0 or not os.path.isfile(f"{site}/index.html")),
                   debris=len(debris(folder)))


def case_swapped(folder, command):
    """The catalogue is replaced by a (15,8) one while `command` runs on it: the result must go
    to a side file with one line, never into the (15,8) catalogue."""
    path = fresh_catalog(folder, nmax=5)
    other = fresh_catalog(folder, nmax=4, name="other.h5", potential="15,8")
    argv = {"sample": sample_job(path, "s", runs=200000)[:-1] + ["2"],
            "connect": ["connect", path, "--n", "5", "--workers", "2"]}[command]
    p = start(argv)
    deadline = time.time() + 60
    while time.time() < deadline and not workers_of(p.pid):   # they start after it read the file
        time.sleep(0.01)
    os.replace(other, path)                      # cp other s.h5.new; mv s.h5.new s.h5
    before = sha(path)
    code, err = p.wait(timeout=600), p.stderr.read()
    side = [n for n in os.listdir(folder) if ".unmerged-" in n]
    misplaced = int(sha(path) != before)
    return outcome(one_line=one_line(code, err), tracebacks=traceback(err), silent=int(code == 0 and not side),
                   lost=misplaced + int(len(side) != 1), debris=len(debris(folder)))


def case_refused_file(folder, how):
    """A read-only catalogue, or one with a second hard link: refused in one line, untouched."""
    path = fresh_catalog(folder)
    if how == "read-only":
        os.chmod(path, 0o444)
    else:
        os.link(path, os.path.join(folder, "second.h5"))
    before, mode = sha(path), os.stat(path).st_mode
    total = outcome()
    for argv in (sample_job(path, "s", runs=50), ["connect", path, "--n", "4", "--workers", "1"],
                 ["complete", path, "--n", "4", "--steps", "100", "--workers", "1"]):
        code, _, err = run(argv)
        total["one-line"] += one_line(code, err)
        total["tracebacks"] += traceback(err)
        total["silent"] += int(code == 0)
    total["lost"] = int(sha(path) != before or os.stat(path).st_mode != mode)
    total["debris"] = len(debris(folder))
    return total


def case_symlink(folder):
    """A write through a symbolic link updates the target and keeps the link and the mode."""
    path = fresh_catalog(folder)
    os.chmod(path, 0o640)
    link = os.path.join(folder, "link.h5")
    os.symlink(path, link)
    code, _, err = run(sample_job(link, "s", runs=50))
    lost = int(code != 0 or not os.path.islink(link) or "s" not in samples_of(path)
               or stat.S_IMODE(os.stat(path).st_mode) != 0o640)
    return outcome(tracebacks=traceback(err), lost=lost, debris=len(debris(folder)))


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
DAMAGE = {
    "TS end index 999": lambda f: _set(f, f"{G}/transition_states/end0_index", 0, 999),
    "NaN TS energy": lambda f: _set(f, f"{G}/transition_states/energy", 0, np.nan),
    "NaN TS eigenvalue": lambda f: _set(f, f"{G}/transition_states/hessian_eigenvalues", (0, 0), np.nan),
    "sample counts cut short": lambda f: _cut(f, f"{G}/samples/q/count", 1),
    "negative sample count": lambda f: _set(f, f"{G}/samples/q/count", 0, -7),
    "class 'bogus'": lambda f: _set(f, f"{G}/class", 0, b"bogus"),
    "NaN Hessian eigenvalue": lambda f: _set(f, f"{G}/hessian_eigenvalues", (0, 0), np.nan),
    "duplicate index": lambda f: _set(f, f"{G}/index", 1, 1),
    "duplicate certificate": lambda f: _set(f, f"{G}/certificate", 1, f[f"{G}/certificate"][0]),
}
READERS = (["counts"], ["query", "--composition", "2S2L", "--sample", "q"],
           ["paths", "--composition", "2S2L", "--barriers"], ["kinetics", "--composition", "2S2L"],
           ["thermo", "--composition", "2S2L"], ["html", "--out", "site"])
_RICH = {}


def case_damaged(folder, damage):
    """A copy damaged with h5py: every reader refuses it in one line naming the dataset."""
    if "path" not in _RICH:
        _RICH["path"] = fresh_catalog(tempfile.mkdtemp(prefix="robustness-"), name="rich.h5")
        run(["connect", _RICH["path"], "--n", "4", "--workers", "1"])
        run(sample_job(_RICH["path"], "q", runs=500))
    path = os.path.join(folder, "bad.h5")
    shutil.copyfile(_RICH["path"], path)
    with h5py.File(path, "r+") as f:
        DAMAGE[damage](f)
    total = outcome()
    for reader in READERS:
        code, _, err = run([reader[0], path] + reader[1:])
        total["one-line"] += one_line(code, err) and G in err
        total["tracebacks"] += traceback(err)
        total["silent"] += int(code == 0)
    total["debris"] = len(debris(folder))
    return total


def case_resources(folder, what):
    """Oversized input refused before it is read; --workers beyond the cores capped with a note."""
    path = fresh_catalog(folder)
    if what == "workers":
        p = start(sample_job(path, "s", runs=200)[:-1] + ["1000"])
        time.sleep(1.0)
        started = len(workers_of(p.pid))
        _, err = p.communicate(timeout=600)
        return outcome(tracebacks=traceback(err), silent=int(p.returncode != 0 or "using" not in err
                                                               or started > os.cpu_count()),
                       lost=int("s" not in samples_of(path)), debris=len(debris(folder)))
    big = os.path.join(folder, "big.csv")
    with open(big, "w") as f:
        if what == "10,000-bubble CSV":
            f.writelines(f"S,{k},0\n" for k in range(10000))
        else:                                    # 70 MB of comment and blank lines
            f.write("#" + "x" * (70 * 2**20) + "\n")
    t = time.perf_counter()
    code, _, err = run(["identify", path, big])
    slow = time.perf_counter() - t > 20
    return outcome(one_line=one_line(code, err), tracebacks=traceback(err), silent=int(code == 0 or slow),
                   debris=len(debris(folder)))


CASES = [("two samplers, different names", case_two_samplers),
         ("two samplers, same name", case_same_name),
         ("sample beside complete", case_sample_beside_complete),
         ("sample beside a build adding N = 4, 5", case_sample_beside_build),
         ("two builds of other potentials, one --out", case_two_builds_one_out),
         ("two samplers, one through a symlink", case_link_and_target)]
CASES += [(f"{sig.name} of a parallel {cmd}", lambda folder, cmd=cmd, sig=sig: case_signal(folder, cmd, sig))
          for cmd in ("build", "complete", "sample") for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGINT)]
CASES += [(f"{sig.name} of a parallel sweep, then the sweep", lambda folder, sig=sig: case_signal_sweep(folder, sig))
          for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGINT)]
CASES += [(f"{sig.name} during the catalogue write", lambda folder, sig=sig: case_signal_at_the_write(folder, sig))
          for sig in (signal.SIGTERM, signal.SIGINT)]
CASES += [("SIGKILL during the write, then a write", case_kill_at_the_write),
          ("SIGKILL of html, then html", case_kill_html)]
CASES += [(f"file swapped under {cmd}", lambda folder, cmd=cmd: case_swapped(folder, cmd))
          for cmd in ("sample", "connect")]
CASES += [(f"{how} catalogue x 3 writers", lambda folder, how=how: case_refused_file(folder, how))
          for how in ("read-only", "hard-linked")]
CASES += [("write through a symlink", case_symlink)]
CASES += [(f"damaged: {d} x 6 readers", lambda folder, d=d: case_damaged(folder, d)) for d in DAMAGE]
CASES += [(f"resources: {w}", lambda folder, w=w: case_resources(folder, w))
          for w in ("10,000-bubble CSV", "70 MB coordinate file", "workers")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default=None, help="run only the cases whose label contains this")
    args = ap.parse_args()
    print(f"# {args.repeat} runs per case; columns as in this script's docstring")
    print(f"{'case':<46} {'runs':>4} " + " ".join(f"{f:>10}" for f in FIELDS))
    grand = dict.fromkeys(FIELDS, 0)
    for label, case in CASES:
        if args.only and args.only not in label:
            continue
        totals = dict.fromkeys(FIELDS, 0)
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as folder:
                for k, v in case(folder).items():
                    totals[k] += int(v)
        for k in FIELDS:
            grand[k] += totals[k]
        print(f"{label:<46} {args.repeat:>4} " + " ".join(f"{totals[f]:>10}" for f in FIELDS), flush=True)
    print(f"{'all':<46} {'':>4} " + " ".join(f"{grand[f]:>10}" for f in FIELDS))


if __name__ == "__main__":
    main()
