"""Outputs are renamed into place whole; what a dead writer left is removed by the next write."""
import os
import signal
import subprocess
import sys

import pytest

from landscape.storage.atomic import _prefix, atomic_file, atomic_folder, deferred_signals, remove_stale


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "fig.svg"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_file(str(target)) as tmp:
            open(tmp, "w").write("half")
            raise RuntimeError("disk full")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["fig.svg"]


def test_the_temporary_keeps_the_extension_and_the_mode_is_kept(tmp_path):
    target = tmp_path / "fig.png"
    target.write_text("old")
    os.chmod(target, 0o640)
    with atomic_file(str(target)) as tmp:
        assert tmp.endswith(".png") and os.path.dirname(tmp) == str(tmp_path)
        open(tmp, "w").write("new")
    assert target.read_text() == "new"
    assert oct(os.stat(target).st_mode & 0o777) == oct(0o640)


def test_debris_of_a_dead_writer_is_removed_and_a_live_ones_kept(tmp_path):
    target = str(tmp_path / "c.h5")
    dead = _prefix(target, "tmp").replace(f"~{os.getpid()}~", f"~{_dead_pid()}~") + "abc.h5"
    live = _prefix(target, "tmp") + "xyz.h5"             # this process: alive
    other_host = str(tmp_path / ".c.h5.tmp~elsewhere~1~q.h5")
    for name in (dead, live, other_host):
        open(os.path.join(tmp_path, os.path.basename(name)), "w").close()
    with atomic_file(target) as tmp:
        open(tmp, "w").write("x")
    names = sorted(os.listdir(tmp_path))
    assert os.path.basename(dead) not in names
    assert os.path.basename(live) in names and os.path.basename(other_host) in names


def test_a_site_set_aside_by_a_killed_swap_comes_back(tmp_path):
    target = str(tmp_path / "site")
    old = os.path.join(tmp_path, _prefix(target, "old").replace(f"~{os.getpid()}~", f"~{_dead_pid()}~") + "0")
    os.makedirs(old)
    open(os.path.join(old, "index.html"), "w").write("old site")
    remove_stale(target)
    assert open(os.path.join(target, "index.html")).read() == "old site"
    with atomic_folder(target) as tmp:
        open(os.path.join(tmp, "index.html"), "w").write("new site")
    assert open(os.path.join(target, "index.html")).read() == "new site"
    assert os.listdir(tmp_path) == ["site"]


def test_signals_wait_for_the_block_and_are_then_handled():
    got = []
    previous = signal.signal(signal.SIGTERM, lambda s, f: got.append("handled"))
    try:
        with deferred_signals():
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):     # let the interpreter run its (deferring) handler
                pass
            assert got == []
        assert got == ["handled"]
    finally:
        signal.signal(signal.SIGTERM, previous)
