"""The one parallel seam: every parallel loop of the package goes through `Pool.map`.

A task is a small frozen dataclass and the function that runs it a plain
module-level function; results come back in task order, so whatever merges
them sees the same sequence for any number of workers.  Randomness lives in
the tasks (each carries its own seed), never in the worker, so results never
depend on the worker count or on the scheduler.

Local processes are forked (the parent's compiled numba kernels come along).
Workers never outlive their parent: on Linux each asks the kernel for SIGKILL
when its parent dies (PR_SET_PDEATHSIG), and each ignores SIGINT so that a
Ctrl-C is handled once, by the parent, which then stops the workers.
"""
from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterable, Iterator, Sequence

_PR_SET_PDEATHSIG = 1


def _worker_init(parent_pid: int) -> None:
    """Runs in each worker before any task."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    # the parent may have died between fork and prctl: then nobody would signal us
    if os.getppid() != parent_pid:
        os._exit(1)


def default_workers() -> int:
    """All cores of this machine."""
    return os.cpu_count() or 1


class Pool:
    """Local worker processes (workers <= 1: run in this process).

        with Pool(workers) as pool:
            results = list(pool.map(run_task, tasks))
    """

    def __init__(self, workers: int | None = None):
        self.workers = max(1, workers or default_workers())
        self._executor: ProcessPoolExecutor | None = None

    def __enter__(self) -> "Pool":
        return self

    def __exit__(self, kind, value, traceback) -> None:
        self.close(cancel=kind is not None)

    def _pool(self) -> ProcessPoolExecutor:
        if self._executor is None:
            self._executor = ProcessPoolExecutor(max_workers=self.workers,
                                                 mp_context=multiprocessing.get_context("fork"),
                                                 initializer=_worker_init, initargs=(os.getpid(),))
        return self._executor

    def map(self, fn: Callable, tasks: Sequence, chunksize: int | None = None) -> Iterator:
        """fn(task) for every task, in task order.  chunksize: tasks sent to a worker at a
        time (default len(tasks) // 32, at least 1)."""
        tasks = list(tasks)
        if self.workers <= 1 or len(tasks) <= 1:
            return map(fn, tasks)
        if chunksize is None:
            chunksize = max(1, len(tasks) // 32)
        return self._pool().map(fn, tasks, chunksize=chunksize)

    def close(self, cancel: bool = False) -> None:
        """Shut the workers down; with cancel (an error or Ctrl-C in the parent) kill them now."""
        executor, self._executor = self._executor, None
        if executor is None:
            return
        if cancel:
            processes = list(getattr(executor, "_processes", {}).values())
            executor.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                if p.is_alive():
                    p.kill()
            for p in processes:
                p.join(timeout=5)
        else:
            executor.shutdown(wait=True)


def map_tasks(fn: Callable, tasks: Iterable, workers: int | None = None, chunksize: int | None = 1,
              progress: Callable | None = None) -> list:
    """[fn(t) for t in tasks], in task order, on `workers` processes.
    progress(result) is called in the parent as each result arrives, in order."""
    out = []
    with Pool(workers) as pool:
        for result in pool.map(fn, list(tasks), chunksize):
            out.append(result)
            if progress is not None:
                progress(result)
    return out
