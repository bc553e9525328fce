"""compile_ahead: the warm-up groups compile the specialisations the commands then use, and
only the groups numba's cache lacks run."""
import os
import subprocess
import time
import sys

import pytest
from numba import njit

from landscape.optimisation import warmup
from landscape.parallel import Pool
from landscape.potentials.pair import Potential

# In a fresh process with an empty numba cache: compile_ahead (the groups in two workers and this
# process, with the command's compiling line on), then a small build, connect, quench sample,
# completeness check and graph-side certificate with one worker, in this process.  The work must compile nothing more (else the warm-up compiled
# other specialisations than the commands use, and a first run would compile again, kernel after
# kernel).
_CHECK = """
from numba.core import event
from landscape.optimisation.warmup import MINIMISER, QUENCH_SAMPLE, compile_ahead
from landscape.parallel import Pool
from landscape.transitions.search import CONNECT
from landscape.potentials.pair import Potential
from landscape.settings import ConnectSettings
from enumerate.grow import grow
from landscape.transitions.connect import connect
from landscape.sampling.quench import sample_quench
from enumerate.completeness import CHECK, run_completeness
from enumerate.certify import CERTIFY, certify
from landscape.settings import HoppingSettings, SurveySettings

compiled = []
class Record(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        if f.__module__.startswith(("landscape.", "enumerate.")):
            compiled.append(f.__module__ + "." + f.__qualname__)
    def on_end(self, ev):
        pass

import landscape.cli as cli
cli._announce_compiling()               # as a computing command does
cli._announcing["active"] = True
potential = Potential(12, 6)
with Pool(2) as pool:                   # as a first run does: each group in a worker
    compile_ahead(pool, potential, MINIMISER + CONNECT + QUENCH_SAMPLE + CHECK + CERTIFY)
cli._announcing["active"] = False
event.register("numba:compile", Record())
catalog = grow(potential, nmax=4, workers=1)
connect(catalog, [catalog.entries[(2, 2)], catalog.entries[(1, 3)]], ConnectSettings(), workers=1)
sample_quench(catalog.entries[(2, 2)], potential, catalog.settings, 40, 1, "first", workers=1)
run_completeness(catalog, [catalog.entries[(2, 2)]], HoppingSettings(steps=5, chains=1), workers=1,
                 survey=SurveySettings(steps=5, quenches=20, perturbations=2))
certify(catalog, [catalog.entries[(2, 2)]], workers=1)
print(sorted(set(compiled)))
"""


def test_the_groups_compile_what_growth_connect_and_a_sample_use(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    done = subprocess.run([sys.executable, "-c", _CHECK], env=env, capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", done.stdout
    # the workers compiled, and one of them said so, once
    assert done.stderr.count("compiling numba kernels: once per machine") == 1, done.stderr


def test_only_the_groups_the_cache_lacks_run(monkeypatch):
    potential = Potential(12, 6)
    for name in ("lbfgs", "newton"):
        warmup.GROUPS[name](potential)           # compiled (or loaded): in the cache from now on
    ran = []
    monkeypatch.setitem(warmup.GROUPS, "stub", lambda p: ran.append(p))
    monkeypatch.setitem(warmup.PROBES, "stub", (f"{__name__}:_never_compiled",))
    with Pool(2) as pool:
        warmup.compile_ahead(pool, potential, (("lbfgs", "newton"), ("stub",)))
    assert ran == [potential]                    # the one group lacking: run here, not in a worker
    assert warmup.cached(warmup._kernel("landscape.optimisation.minimize:lbfgs"), potential)
    assert not warmup.cached(_never_compiled, potential)
    assert not warmup.cached(warmup._kernel("landscape.optimisation.minimize:lbfgs"), Potential(13, 7))


def test_a_lane_runs_its_groups_in_turn_and_skips_the_cached(monkeypatch):
    potential = Potential(12, 6)
    warmup.GROUPS["lbfgs"](potential)
    ran = []
    for name in ("first", "second"):
        monkeypatch.setitem(warmup.GROUPS, name, lambda p, name=name: ran.append(name))
        monkeypatch.setitem(warmup.PROBES, name, (f"{__name__}:_never_compiled",))
    monkeypatch.setitem(warmup.GROUPS, "lbfgs", lambda p: ran.append("lbfgs"))
    with Pool(2) as pool:
        warmup.compile_ahead(pool, potential, ((("second", "lbfgs", "first"),),))
    assert ran == ["second", "first"]            # one lane, the last entry of its stage: here


def _write_pid(folder):
    def group(potential):
        (folder / str(os.getpid())).touch()
    return group


def test_two_entries_run_side_by_side_one_in_a_worker(monkeypatch, tmp_path):
    # the last entry of a stage runs here, the others in workers, started before it
    for name in ("elsewhere", "here"):
        (tmp_path / name).mkdir()
        monkeypatch.setitem(warmup.GROUPS, name, _write_pid(tmp_path / name))
        monkeypatch.setitem(warmup.PROBES, name, (f"{__name__}:_never_compiled",))
    with Pool(2) as pool:
        warmup.compile_ahead(pool, Potential(12, 6), (("elsewhere", "here"),))
    assert [p.name for p in (tmp_path / "here").iterdir()] == [str(os.getpid())]
    elsewhere = [p.name for p in (tmp_path / "elsewhere").iterdir()]
    assert len(elsewhere) == 1 and elsewhere[0] != str(os.getpid())


def test_one_worker_compiles_nothing_ahead(monkeypatch):
    monkeypatch.setitem(warmup.GROUPS, "lbfgs", lambda p: pytest.fail("ran with one worker"))
    with Pool(1) as pool:
        warmup.compile_ahead(pool, Potential(12, 6))


@njit(cache=True)
def _never_compiled(x):
    return x


def _provided():
    """Stands for a kernel another lane compiles (test_a_group_waits_for_what_it_needs)."""


def test_a_group_waits_for_what_it_needs(monkeypatch, tmp_path):
    # 'needer' runs here and needs _provided, which the worker's lane puts in the "cache" (a file,
    # in place of numba's) only after a while: needer must start after it, not at once
    monkeypatch.setattr(warmup, "cached", lambda kernel, potential: (tmp_path / kernel.__name__).exists())

    def provider(potential):
        time.sleep(0.5)
        (tmp_path / "_provided").touch()

    seen = []
    monkeypatch.setitem(warmup.GROUPS, "provider", provider)
    monkeypatch.setitem(warmup.GROUPS, "needer", lambda p: seen.append((tmp_path / "_provided").exists()))
    monkeypatch.setitem(warmup.PROBES, "provider", (f"{__name__}:_provided",))
    monkeypatch.setitem(warmup.PROBES, "needer", (f"{__name__}:_never_compiled",))
    monkeypatch.setitem(warmup.NEEDS, "needer", (f"{__name__}:_provided",))
    with Pool(2) as pool:
        warmup.compile_ahead(pool, Potential(12, 6), (("provider", "needer"),))
    assert seen == [True]


def test_a_group_does_not_wait_for_a_need_its_stage_does_not_compile(monkeypatch):
    # the quench sample's stage compiles the two-lane energy that batch-lbfgs needs; the
    # completeness check's stage runs batch-lbfgs without it: there it must compile it, not wait
    waited = []
    monkeypatch.setattr(warmup, "_await", lambda needs, potential, others_done=None: waited.append(needs))
    for name in ("other", "needer"):
        monkeypatch.setitem(warmup.GROUPS, name, lambda p: None)
        monkeypatch.setitem(warmup.PROBES, name, (f"{__name__}:_never_compiled",))
    monkeypatch.setitem(warmup.NEEDS, "needer", (f"{__name__}:_provided", f"{__name__}:_never_compiled"))
    with Pool(2) as pool:
        warmup.compile_ahead(pool, Potential(12, 6), (("other", "needer"),))
    assert waited == [(f"{__name__}:_never_compiled",)]      # needer, here: only what its stage probes for


def test_the_commands_stages_compile_every_need_they_wait_for():
    from enumerate.certify import CERTIFY
    from enumerate.completeness import CHECK
    from landscape.transitions.search import CONNECT
    for stages in (warmup.MINIMISER, warmup.QUENCH_SAMPLE, CONNECT, CHECK, CERTIFY):
        for stage in stages:
            lanes = [(entry,) if isinstance(entry, str) else entry for entry in stage]
            for lane in lanes:
                for k, name in enumerate(lane):
                    # what the other lanes and the groups before it in its own lane compile
                    before = {p for other in lanes if other is not lane for g in other for p in warmup.PROBES[g]}
                    before |= {p for g in lane[:k] for p in warmup.PROBES[g]}
                    after = {p for g in lane[k + 1:] for p in warmup.PROBES[g]}
                    # a need compiled only later in its own lane would be waited for in vain
                    assert not (set(warmup.NEEDS.get(name, ())) & after - before), (stage, name)


def test_a_need_never_met_stops_the_wait(monkeypatch):
    monkeypatch.setattr(warmup, "NEEDS_WAIT_S", 0.05)
    start = time.monotonic()
    warmup._await((f"{__name__}:_never_compiled",), Potential(12, 6))
    assert time.monotonic() - start < 5.0


def test_a_failed_lane_ends_the_wait_for_what_it_was_to_compile(monkeypatch):
    # the worker's lane fails at once; the lane here, waiting for its kernel, must not sit out the
    # whole NEEDS_WAIT_S before compile_ahead reports the failure
    def provider(potential):
        raise RuntimeError("the lane failed")

    monkeypatch.setattr(warmup, "NEEDS_WAIT_S", 30.0)
    monkeypatch.setitem(warmup.GROUPS, "provider", provider)
    monkeypatch.setitem(warmup.GROUPS, "needer", lambda p: None)
    for name in ("provider", "needer"):
        monkeypatch.setitem(warmup.PROBES, name, (f"{__name__}:_never_compiled",))
    monkeypatch.setitem(warmup.NEEDS, "needer", (f"{__name__}:_never_compiled",))
    start = time.monotonic()
    with Pool(2) as pool:
        with pytest.raises(RuntimeError, match="the lane failed"):
            warmup.compile_ahead(pool, Potential(12, 6), (("provider", "needer"),))
    assert time.monotonic() - start < 15.0
