"""The one parallel seam: every parallel loop of the package goes through `Pool.map`.

A task is a small frozen dataclass and the function that runs it a plain
module-level function; results come back in task order, so whatever merges
them sees the same sequence for any number of workers.  Randomness lives in
the tasks (each carries its own seed), never in the worker, so results never
depend on the worker count or on the scheduler.

Local processes are forked (the parent's compiled numba kernels come along).  With a Dask
scheduler (`use_scheduler`, the commands' --scheduler, or DASK_SCHEDULER_ADDRESS) the same
tasks go to an existing dask.distributed cluster instead, and come back in the same order:
the results are identical.
Workers never outlive their parent: on Linux each asks the kernel for SIGKILL
when its parent dies (PR_SET_PDEATHSIG), and each ignores SIGINT so that a
Ctrl-C is handled once, by the parent, which then stops the workers.
"""
from __future__ import annotations

import collections
import contextlib
import ctypes
import itertools
import multiprocessing
import os
import signal
import threading
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterable, Iterator, Sequence

_PR_SET_PDEATHSIG = 1
_scheduler: str | None = None
_OPEN: list = []     # the Pools open (entered) in this process, innermost last


def use_scheduler(address: str | None) -> None:
    """Send every later Pool.map to the Dask scheduler at address (tcp://HOST:PORT); None: local."""
    global _scheduler
    if address is not None and not (address.startswith(("tcp://", "tls://", "inproc://")) and ":" in address[6:]):
        from landscape.errors import InputError
        raise InputError(f"--scheduler must look like tcp://HOST:PORT, got {address!r}")
    _scheduler = address


def scheduler_address() -> str | None:
    """The scheduler in use: use_scheduler's, else $DASK_SCHEDULER_ADDRESS, else None (local);
    always None inside local_only()."""
    if _local_depth:
        return None
    return _scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None


_local_depth = 0


@contextlib.contextmanager
def local_only():
    """Within the block every Pool runs locally whatever the scheduler settings: a task that is
    itself one of a scheduler's tasks (a sweep's grid point) must not send work back to it."""
    global _local_depth
    _local_depth += 1
    try:
        yield
    finally:
        _local_depth -= 1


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


def _run_chunk(fn: Callable, chunk: list) -> list:
    return [fn(t) for t in chunk]


def default_workers() -> int:
    """All cores this process may run on (its CPU affinity, where the system has one)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:
        return os.cpu_count() or 1


class Pool:
    """Local worker processes (workers <= 1: run in this process).

        with Pool(workers) as pool:
            results = list(pool.map(run_task, tasks))
    """

    def __init__(self, workers: int | None = None):
        self.workers = max(1, workers or default_workers())
        self._executor: ProcessPoolExecutor | None = None
        self.scheduler = scheduler_address()
        self._client = None
        self._futures: list = []
        # a Pool opened inside another open one of the same size uses its workers: a build's
        # completeness check runs inside the growth's pool, and new workers per composition
        # would each fork and load the kernels again
        self._outer = next((p for p in reversed(_OPEN) if p.workers == self.workers
                            and p.scheduler is None and self.scheduler is None), None)

    def __enter__(self) -> "Pool":
        _OPEN.append(self)
        return self

    def __exit__(self, kind, value, traceback) -> None:
        _OPEN.remove(self)
        if self._outer is None:      # the outer pool's own exit stops the shared workers
            self.close(cancel=kind is not None)

    def _pool(self) -> ProcessPoolExecutor:
        if self._outer is not None:
            return self._outer._pool()
        if self._executor is None:
            self._executor = ProcessPoolExecutor(max_workers=self.workers,
                                                 mp_context=multiprocessing.get_context("fork"),
                                                 initializer=_worker_init, initargs=(os.getpid(),))
        return self._executor

    def map(self, fn: Callable, tasks: Sequence, chunksize: int | None = None) -> Iterator:
        """fn(task) for every task, in task order.  chunksize: tasks sent to a worker at a
        time (default len(tasks) // 32, at least 1)."""
        tasks = list(tasks)
        if self.scheduler is not None and tasks:
            return self._dask_map(fn, tasks)
        if self.workers <= 1 or len(tasks) <= 1:
            return map(fn, tasks)
        if chunksize is None:
            chunksize = max(1, len(tasks) // 32)
        return self._pool().map(fn, tasks, chunksize=chunksize)

    def submit(self, fn: Callable, task):
        """fn(task) in a local worker, started now (map is lazy for a single task, which it runs in
        this process); the returned future's result() waits for it."""
        return self._pool().submit(fn, task)

    def imap(self, fn: Callable, tasks: Iterable, chunksize: int = 1) -> Iterator:
        """fn(task) for every task, in task order, taking tasks from the iterable only as workers
        free up: at most a few chunks per worker are in flight, so neither the tasks nor the results
        of a long run pile up in memory (a sample of 10^9 quenches costs what one of 10^4 does)."""
        if self.workers <= 1 and self.scheduler is None:
            yield from map(fn, tasks)
            return
        window = 4 * self.workers
        tasks = iter(tasks)
        pending: collections.deque = collections.deque()
        while True:
            while len(pending) < window:
                chunk = list(itertools.islice(tasks, chunksize))
                if not chunk:
                    break
                pending.append(self._submit_chunk(fn, chunk))
            if not pending:
                return
            yield from self._chunk_result(pending.popleft())

    def _submit_chunk(self, fn: Callable, chunk: list):
        if self.scheduler is not None:
            self._dask_client()
            future = self._client.submit(_run_chunk, fn, chunk, pure=False)
            self._futures.append(future)
            return future
        return self._pool().submit(_run_chunk, fn, chunk)

    def _chunk_result(self, future) -> list:
        result = future.result()
        if self.scheduler is not None:
            self._futures.remove(future)
        return result

    def map_groups(self, fn: Callable, groups: Sequence[Sequence], chunksize: int | None = None) -> Iterator[list]:
        """fn over the tasks of every group in one map (no worker waits at the end of a group, nor a
        Dask cluster for a round trip per group): yields each group's results, in task order, as
        soon as its last task is in, so each group can be merged (and checkpointed) then."""
        results = self.map(fn, [t for group in groups for t in group], chunksize)
        return ([next(results) for _ in group] for group in groups)

    def _dask_client(self):
        if self._client is None:
            try:
                from distributed import Client
            except ImportError:
                from landscape.errors import InputError
                raise InputError("a Dask scheduler was given but dask.distributed is not installed "
                                 "(pip install 'bubble-clusters[dask]')") from None
            try:
                self._client = Client(self.scheduler, timeout=30, set_as_default=False)
            except OSError as exc:
                from landscape.errors import InputError
                raise InputError(f"cannot reach the Dask scheduler at {self.scheduler}: {exc}") from None
        return self._client

    def _dask_map(self, fn: Callable, tasks: list) -> Iterator:
        self._dask_client()
        # a few chunks per worker thread: one message per task would cost more than the task
        threads = max(1, sum(self._client.nthreads().values()))
        size = max(1, len(tasks) // (4 * threads))
        chunks = [tasks[k:k + size] for k in range(0, len(tasks), size)]
        futures = self._client.map(_run_chunk, [fn] * len(chunks), chunks, pure=False)
        self._futures = futures
        return (result for f in futures for result in f.result())

    def close(self, cancel: bool = False) -> None:
        """Shut the workers down; with cancel (an error or Ctrl-C in the parent) kill them now."""
        if self._client is not None:
            if cancel and self._futures:
                self._client.cancel(self._futures)
            self._client.close()
            self._client = None
        executor, self._executor = self._executor, None
        if executor is None:
            return
        if cancel:
            # Kill first: a worker that sees the executor's queues close under it (shutdown) can
            # raise there, and multiprocessing prints "Process ForkProcess-N:" as it dies.  The
            # executor's manager thread then finds its workers gone and may raise in turn: what it
            # says is about the workers this close kills, so it is not printed.
            manager = getattr(executor, "_executor_manager_thread", None)
            previous = threading.excepthook
            threading.excepthook = lambda args: None if args.thread is manager else previous(args)
            try:
                processes = list(getattr(executor, "_processes", {}).values())
                for p in processes:
                    if p.is_alive():
                        p.kill()
                for p in processes:
                    p.join(timeout=5)
                executor.shutdown(wait=False, cancel_futures=True)
                if manager is not None:
                    manager.join(timeout=5)
            finally:
                threading.excepthook = previous
        else:
            executor.shutdown(wait=True)


def map_tasks(fn: Callable, tasks: Iterable, workers: int | None = None, chunksize: int | None = 1,
              progress: Callable | None = None) -> list:
    """[fn(t) for t in tasks], in task order, on `workers` processes.
    progress(result) is called in the parent as each result arrives, in order."""
    return list(stream_tasks(fn, tasks, workers, chunksize or 1, progress))


def stream_tasks(fn: Callable, tasks: Iterable, workers: int | None = None, chunksize: int = 1,
                 progress: Callable | None = None) -> Iterator:
    """fn(t) for t in tasks, yielded in task order as they arrive (Pool.imap: memory does not
    grow with the number of tasks); progress(result) is called for each."""
    with Pool(workers) as pool:
        for result in pool.imap(fn, tasks, chunksize):
            if progress is not None:
                progress(result)
            yield result
