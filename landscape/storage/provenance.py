"""Where a catalogue came from: the package version, the source revision and the command of
every write, kept in the file (root attribute `provenance`, JSON, oldest first).

record() describes the write in progress; describe() says, for `clusters verify`, what
built the file and where the current code would build it differently.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import os
import subprocess
import sys

from landscape import __version__
from landscape.model.records import Catalog
from landscape.settings import GrowthSettings

HISTORY_LIMIT = 100       # the first write and the latest ones are kept
_COMMANDS: list[str] = []  # the command being run, when one says so (the CLI does)


@contextlib.contextmanager
def command(text: str):
    """Record `text` as the command of every write inside the block (instead of this process's
    own command line: `clusters ...` called from Python or a test)."""
    _COMMANDS.append(text)
    try:
        yield
    finally:
        _COMMANDS.pop()


@functools.lru_cache(maxsize=1)
def source_revision() -> str:
    """The git commit of the checkout this package runs from ('' for an installed package),
    with '+modified' when its tracked files differ from that commit."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if not os.path.exists(os.path.join(root, ".git")):
        return ""
    try:
        run = functools.partial(subprocess.run, cwd=root, capture_output=True, text=True, timeout=10)
        rev = run(["git", "rev-parse", "HEAD"]).stdout.strip()
        dirty = run(["git", "status", "--porcelain", "--untracked-files=no"]).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""
    return f"{rev}+modified" if rev and dirty else rev


def command_line() -> str:
    """The command being run (see command()), else this process's as a user typed it:
    `clusters ...` for the console script, `python -m MODULE ...` or `python SCRIPT ...`."""
    if _COMMANDS:
        return _COMMANDS[-1]
    argv = list(getattr(sys, "orig_argv", sys.argv))[1:]
    if argv and os.path.basename(argv[0]) == "clusters":
        return " ".join(["clusters"] + argv[1:])
    return " ".join(["python"] + argv)


def record() -> dict:
    """One history entry for the write in progress."""
    return {"time": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "package_version": __version__, "revision": source_revision(), "command": command_line()}


def extended(history: list) -> list:
    """history with this write appended, at most HISTORY_LIMIT entries (the first kept)."""
    history = list(history) + [record()]
    return history if len(history) <= HISTORY_LIMIT else history[:1] + history[-(HISTORY_LIMIT - 1):]


def _short(revision: str) -> str:
    return revision[:12] + ("+modified" if revision.endswith("+modified") else "")


def describe(catalog: Catalog) -> list[str]:
    """Lines for a report: the file's format and history, and how the current code differs."""
    meta = catalog.meta
    history = meta.get("provenance", [])
    lines = [f"format version {meta.get('format_version', '?')}"
             f"{', checksums on every dataset' if meta.get('checksums') else ', no checksums (rewrite to add them)'}"]
    lines.append(f"created {meta.get('created', '?')}")
    if history:
        first, last = history[0], history[-1]
        lines.append(f"write history from {first['time']}, by {first['package_version']}"
                     f"{' at ' + _short(first['revision']) if first.get('revision') else ''}: {first['command']}")
        if len(history) > 1:
            lines.append(f"last written {last['time']} by {last['package_version']}"
                         f"{' at ' + _short(last['revision']) if last.get('revision') else ''}: {last['command']} "
                         f"({len(history)} writes recorded)")
    else:
        lines.append("no write history (written before the format kept one)")
    written_by = history[-1]["package_version"] if history else meta.get("package_version")
    if written_by and written_by != __version__:
        lines.append(f"written by version {written_by}; this is {__version__}")
    now = GrowthSettings()
    changed = [f"{k} (file {v!r}, now {getattr(now, k)!r})" for k, v in catalog.settings.as_dict().items()
               if getattr(now, k) != v]
    lines.append("the current code would grow it with other settings: " + "; ".join(changed) if changed
                 else "the current code grows it with the same settings")
    return lines
