"""The one parallel seam: results in task order, independent of the worker count."""
import os

import numpy as np

import pytest

from landscape.parallel import Pool, map_tasks


def square_and_pid(x):
    return x * x, os.getpid()


def fails_on_three(x):
    if x == 3:
        raise ValueError("three")
    return x


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_order_and_values_do_not_depend_on_workers(workers):
    seen = []
    out = map_tasks(square_and_pid, range(20), workers, progress=seen.append)
    assert [v for v, _ in out] == [x * x for x in range(20)]
    assert seen == out
    if workers == 1:
        assert {pid for _, pid in out} == {os.getpid()}


def test_a_failing_task_raises_in_the_parent_and_the_pool_is_gone():
    with pytest.raises(ValueError, match="three"):
        with Pool(2) as pool:
            list(pool.map(fails_on_three, range(8)))
    assert pool._executor is None


def test_a_dask_cluster_builds_the_same_catalogue(tmp_path, capsys):
    """A real scheduler and two worker processes on the loopback interface."""
    distributed = pytest.importorskip("distributed")
    from landscape.storage.hdf5 import read_catalog
    from landscape.cli import main
    from landscape.parallel import use_scheduler

    local, remote = str(tmp_path / "local.h5"), str(tmp_path / "dask.h5")
    assert main(["build", "--nmax", "6", "--workers", "2", "--out", local, "--quiet"]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        try:
            assert main(["build", "--nmax", "6", "--scheduler", cluster.scheduler_address, "--out", remote,
                         "--quiet"]) == 0
        finally:
            use_scheduler(None)
    capsys.readouterr()
    a, b = read_catalog(local), read_catalog(remote)
    assert a.entries.keys() == b.entries.keys()
    for key, ea in a.entries.items():
        eb = b.entries[key]
        assert [c.certificate for c in ea.all_minima()] == [c.certificate for c in eb.all_minima()]
        assert [(c.index, c.variant) for c in ea.all_minima()] == [(c.index, c.variant) for c in eb.all_minima()]
        assert np.allclose([c.energy for c in ea.all_minima()], [c.energy for c in eb.all_minima()], atol=1e-12,
                           rtol=0)
        assert ea.stats == eb.stats


def test_bad_scheduler_address_is_one_line(capsys, tmp_path):
    from landscape.cli import main
    from landscape.parallel import use_scheduler
    try:
        assert main(["build", "--nmax", "3", "--scheduler", "nonsense", "--out", str(tmp_path / "x.h5")]) == 2
        assert "tcp://HOST:PORT" in capsys.readouterr().err
    finally:
        use_scheduler(None)


def test_an_interrupted_build_resumes(tmp_path, capsys, monkeypatch):
    from enumerate import build as build_module
    from landscape.cli import main
    from landscape.storage.hdf5 import read_catalog
    from landscape.storage.updates import Checkpoints

    monkeypatch.setattr(Checkpoints, "SECONDS", 0.0)
    real = build_module.grow
    calls = {"n": 0}

    def dying_grow(*args, checkpoint=None, **kwargs):
        def count(catalog):
            checkpoint(catalog)
            calls["n"] += 1
            if calls["n"] == 12:
                raise KeyboardInterrupt        # the build dies after its 12th new composition
        return real(*args, checkpoint=count, **kwargs)

    monkeypatch.setattr(build_module, "grow", dying_grow)
    out = str(tmp_path / "r.h5")
    assert main(["build", "--nmax", "6", "--workers", "1", "--out", out, "--quiet"]) == 130
    assert len(read_catalog(out).entries) == 12
    monkeypatch.setattr(build_module, "grow", real)
    capsys.readouterr()
    assert main(["build", "--nmax", "6", "--workers", "1", "--out", out, "--quiet"]) == 0
    captured = capsys.readouterr()
    assert "resuming" in captured.err and "12 of the 25" in captured.err
    fresh = str(tmp_path / "f.h5")
    assert main(["build", "--nmax", "6", "--workers", "1", "--out", fresh, "--quiet"]) == 0
    a, b = read_catalog(out), read_catalog(fresh)
    for key, ea in b.entries.items():
        assert [c.certificate for c in ea.clusters] == [c.certificate for c in a.entries[key].clusters]


def _double(x):
    return 2 * x


def test_streaming_takes_tasks_only_as_workers_free_up():
    from landscape.parallel import stream_tasks
    drawn = []

    def tasks():
        k = 0
        while True:            # endless: a list of them could never be made
            drawn.append(k)
            yield k
            k += 1

    out = []
    for r in stream_tasks(_double, tasks(), workers=2):
        out.append(r)
        if len(out) == 50:
            break
    assert out == [2 * k for k in range(50)]
    assert len(drawn) <= 50 + 4 * 2     # no more in flight than the window of 4 chunks per worker
