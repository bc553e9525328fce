"""Writing a file or a folder so that nobody sees it half-written and nothing is left behind.

Every output of the package (catalogue, export, figure, HTML site) is written
under a temporary name beside its target and renamed over it when complete, so a
reader sees the old output or the new one, never a part.  The temporary name
carries the writer's host and process id (`.NAME.tmp~HOST~PID~XXXX.EXT`); a
writer killed by SIGKILL cannot remove its own, so each later write beside the
same target removes those whose writer is provably gone (same host, no such
process).  SIGINT and SIGTERM wait while the rename (and a catalogue's whole
write) runs: a signal handled inside a library's cleanup callback can otherwise be
swallowed, and the command would carry on as if nothing had happened.
"""
from __future__ import annotations

import contextlib
import glob
import os
import shutil
import signal
import socket
import stat
import tempfile
import threading

_SEP = "~"


@contextlib.contextmanager
def deferred_signals():
    """Hold SIGINT and SIGTERM until the block ends, then handle them as they would have been.
    Only in the main thread (the only one Python delivers signals to)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, lambda signum, frame: held.append(signum))
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)
        for s in dict.fromkeys(held):
            handler = previous[s]
            if callable(handler):
                handler(s, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(s)


def _host() -> str:
    return socket.gethostname().replace(_SEP, "-") or "host"


def _prefix(path: str, kind: str) -> str:
    return f".{os.path.basename(path)}.{kind}{_SEP}{_host()}{_SEP}{os.getpid()}{_SEP}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(path: str) -> list[str]:
    """Remove the temporary files and folders that dead writers of `path` left beside it (only
    those of this host whose process is gone; an old output set aside for a swap that never
    finished goes back to `path` if nothing is there).  Returns what was removed."""
    folder, name = os.path.split(os.path.abspath(path))
    removed = []
    for kind in ("tmp", "old"):
        for left in glob.glob(os.path.join(glob.escape(folder), f".{glob.escape(name)}.{kind}{_SEP}*")):
            parts = os.path.basename(left)[len(name) + len(kind) + 3:].split(_SEP)
            if len(parts) < 2 or parts[0] != _host() or not parts[1].isdigit() or _alive(int(parts[1])):
                continue
            with contextlib.suppress(OSError):
                if kind == "old" and not os.path.exists(path):
                    os.replace(left, path)   # killed between its two renames: put the old output back
                elif os.path.isdir(left) and not os.path.islink(left):
                    shutil.rmtree(left)
                else:
                    os.remove(left)
                removed.append(left)
    return removed


def _mode_for(path: str) -> int:
    """The permissions the new file gets: those of the file it replaces, else 0666 less the umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def atomic_file(path: str, defer: bool = False):
    """Yield a temporary path beside `path` (same extension, so writers that go by it still work);
    when the block ends without an exception it is renamed over `path`, otherwise removed.
    defer: SIGINT and SIGTERM wait for the whole block, not only the rename (for writes that
    take a fraction of a second, such as a catalogue)."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = None
    try:
        with deferred_signals() if defer else contextlib.nullcontext():
            with deferred_signals():         # a signal never finds the file made but not yet ours to remove
                remove_stale(path)
                fd, tmp = tempfile.mkstemp(dir=folder, prefix=_prefix(path, "tmp"),
                                           suffix=os.path.splitext(path)[1])
                os.close(fd)
            yield tmp
            with deferred_signals():
                os.chmod(tmp, _mode_for(path))
                os.replace(tmp, path)
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)
        raise


@contextlib.contextmanager
def atomic_folder(path: str):
    """Yield a new temporary folder beside `path`; when the block ends without an exception it
    replaces the folder at `path` (the old one is removed), otherwise it is removed."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = None
    try:
        with deferred_signals():
            remove_stale(path)
            tmp = tempfile.mkdtemp(dir=folder, prefix=_prefix(path, "tmp"))
        yield tmp
        os.chmod(tmp, 0o755)
        with deferred_signals():
            if os.path.exists(path):
                old = os.path.join(folder, _prefix(path, "old") + "0")
                os.replace(path, old)
                os.replace(tmp, path)
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.replace(tmp, path)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
