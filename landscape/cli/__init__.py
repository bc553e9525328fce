"""The `clusters` command line: one module per command, each with add_arguments(parser) and run(args).

A command module parses, calls the library and prints; it holds no physics and
no bookkeeping.  Modules are imported only when their command runs, so
`clusters counts` neither imports matplotlib nor compiles a kernel.

Bad input: one line on stderr naming the problem, exit status 2 (never a
traceback); Ctrl-C exits 130 and SIGTERM 143, each with one line, leaving
every catalogue as it was; a closed output pipe (`| head`) ends quietly.
"""
from __future__ import annotations

import argparse
import gc
import importlib
import os
import shlex
import signal
import sys
from concurrent.futures.process import BrokenProcessPool

from landscape import __version__
from landscape.errors import InputError

# command -> (module under landscape.cli, one-line help); the order is the help's
COMMANDS = {
    "build": ("build", "grow every MS cluster up to N = nmax and write the catalogue"),
    "counts": ("counts", "table of cluster counts per N and composition"),
    "query": ("query", "one row per cluster (table, JSON or CSV)"),
    "complete": ("complete", "completeness check (basin hopping, random quenches, the neighbourhood survey); adds what growth missed"),
    "certify": ("certify", "completeness from the graph side: every candidate contact graph realised and looked up (N <= 8)"),
    "sample": ("sample", "cluster probabilities from a sampling protocol, stored as a named sample"),
    "fit-orders": ("fit_orders", "weights of insertion orders that best reproduce a target"),
    "plot": ("plot", "figures: gallery, potential, counts, energy-probability, probabilities, disconnectivity, thermo, explain, saturation"),
    "distance": ("distance", "configuration-space distance Delta R between two clusters"),
    "compare": ("compare", "match clusters across two catalogues, or rank them against a measured one"),
    "gap": ("gap", "peripheral gap of the (12,6)-hyperstatic cluster against well width"),
    "export": ("export", "write clusters as extxyz, json or csv"),
    "identify": ("identify", "which catalogued cluster is a measured or simulated configuration"),
    "html": ("html", "write the catalogue as a browsable static HTML site"),
    "connect": ("connect", "find every transition state between the catalogued minima and store the network"),
    "paths": ("paths", "the lowest-barrier path between two clusters, through stored transition states"),
    "thermo": ("thermo", "harmonic-superposition occupation probabilities and heat capacity against T"),
    "kinetics": ("kinetics", "master equation on the transition-state network, cooled from T0 to 0"),
    "explain": ("explain", "measured probabilities beside the equilibrium, basin-volume and kinetic predictions"),
    "rates": ("rates", "first-passage times and rate constants between clusters, by graph transformation"),
    "sweep": ("sweep", "one catalogue per potential, mixing rule and size ratio, and the table of them (local or Dask)"),
    "verify": ("verify", "recompute every stored number of a catalogue from its positions and report what does not hold"),
}


class Parser(argparse.ArgumentParser):
    """argparse that raises InputError (one line, exit 2) instead of printing usage and exiting."""

    def error(self, message):
        raise InputError(message)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that cleanup runs as for Ctrl-C."""


# every SIGINT / SIGTERM the command received: one raised inside a library's cleanup callback
# (a weakref finaliser of h5py, say) is printed as 'Exception ignored' and swallowed, and the
# command would finish as if it had not come; main() still answers it
_received: list[int] = []


def _terminate(signum, frame):
    _received.append(signum)
    raise Terminated()


def _interrupt(signum, frame):
    _received.append(signum)
    raise KeyboardInterrupt()


_INTERRUPTED = ("clusters: interrupted; every catalogue holds only completed writes "
                "(a build keeps its checkpoints)")
_TERMINATED = ("clusters: terminated; every catalogue holds only completed writes "
               "(a build keeps its checkpoints)")


def command_module(name: str):
    return importlib.import_module(f"landscape.cli.{COMMANDS[name][0]}")


def build_parser(commands=None) -> Parser:
    """The parser; the options of `commands` (default: all) are added, the others list only their help."""
    parser = Parser(prog="clusters", description="Exact catalogues of mechanically stable 2D bubble clusters.",
                    epilog="clusters COMMAND --help shows a command's options.")
    parser.add_argument("--version", action="version", version=f"clusters {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name, (_, text) in COMMANDS.items():
        p = sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".")
        if commands is None or name in commands:
            module = command_module(name)
            module.add_arguments(p)
            p.set_defaults(run=module.run)
    return parser


_announcing = {"registered": False, "active": False, "said": None}
# the commands whose first run on a machine compiles the kernels (light ones never import numba)
_COMPILING = {"build", "complete", "certify", "connect", "sample", "identify", "gap", "verify", "rates", "sweep"}


def _announce_compiling() -> None:
    """While a command runs (_announcing["active"]), the first time numba starts compiling one of the
    package's kernels (the first run on a machine, or after an upgrade: the cache is cold), say so
    on stderr, once, so that the pause that follows is explained.  Once per command, in whichever
    of its processes compiles first: a first run compiles in the workers (compile_ahead), which
    inherit the listener and the shared flag `said` when they fork."""
    if _announcing["registered"]:
        return
    import importlib
    import multiprocessing
    try:
        # by name: this module holds no kernels, and a numba import statement would make every edit of
        # it change the kernel cache folder (landscape.kernel_sources)
        event = importlib.import_module("numba.core.event")
    except ImportError:
        return
    _announcing["registered"] = True
    said = _announcing["said"] = multiprocessing.get_context("fork").Value("b", 0)

    class FirstCompile(event.Listener):
        def on_start(self, ev):
            if said.value or not _announcing["active"]:
                return
            module = getattr(getattr(ev.data.get("dispatcher"), "py_func", None), "__module__", "") or ""
            if module.startswith(("landscape.", "enumerate.")):
                with said.get_lock():
                    if said.value:
                        return
                    said.value = 1
                print("compiling numba kernels: once per machine and potential exponents (seconds to a minute), cached "
                      "for every later run", file=sys.stderr, flush=True)

        def on_end(self, ev):
            pass

    event.register("numba:compile", FirstCompile())


def main(argv: list[str] | None = None, restore_signals: bool = True) -> int:
    """Run one command; returns the exit status.  restore_signals=False leaves this module's
    SIGINT and SIGTERM handlers in place (console_main blocks both before it exits)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    previous = {}
    if _main_thread():
        _received.clear()
        previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate)}
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            previous[signal.SIGINT] = signal.signal(signal.SIGINT, _interrupt)
    try:
        command = next((a for a in argv if not a.startswith("-")), None)
        parser = build_parser([command] if command in COMMANDS else [])
        if not argv:
            parser.print_help()
            return 0
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 0
        _resolve_catalogs(args)
        if args.command in _COMPILING and not getattr(args, "quiet", False):
            _announce_compiling()
        from landscape.storage.provenance import command
        _announcing["active"] = args.command in _COMPILING and not getattr(args, "quiet", False)
        try:
            with command("clusters " + shlex.join(argv)):      # what every write of this command records
                code = args.run(args)
        finally:
            _announcing["active"] = False
        if _received:      # a signal some library swallowed: the work is done, but it was asked to stop
            return _answer_signal(_received[-1])
        return code
    except InputError as exc:
        print(f"clusters: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(_INTERRUPTED, file=sys.stderr)
        return 130
    except Terminated:
        print(_TERMINATED, file=sys.stderr)
        return 143
    except BrokenPipeError:
        # the reader went away (| head): stop quietly, and keep Python from complaining at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except OSError as exc:
        where = f": {exc.filename}" if exc.filename else ""
        print(f"clusters: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2
    except Exception as exc:
        if _caused_by(exc, KeyboardInterrupt) or _caused_by(exc, Terminated):
            # a signal inside a library that wraps what it catches (numba's compiler, h5py's callbacks)
            return _answer_signal(signal.SIGTERM if _caused_by(exc, Terminated) else signal.SIGINT)
        if _caused_by(exc, BrokenProcessPool):
            print("clusters: error: a worker process died (killed by a signal, or out of memory); "
                  "every catalogue holds only completed writes", file=sys.stderr)
            return 1
        # a bug, not bad input: one line, and the full traceback with CLUSTERS_DEBUG=1
        if os.environ.get("CLUSTERS_DEBUG"):
            raise
        print(f"clusters: internal error (please report; CLUSTERS_DEBUG=1 shows where): "
              f"{type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    finally:
        if restore_signals:
            for s, handler in previous.items():
                signal.signal(s, handler)


def _answer_signal(signum: int) -> int:
    print(_TERMINATED if signum == signal.SIGTERM else _INTERRUPTED, file=sys.stderr)
    return 143 if signum == signal.SIGTERM else 130


# commands that write into the catalogue they are given (identify only with --add)
WRITERS = {"complete", "sample", "connect"}


def _resolve_catalogs(args) -> None:
    """Catalogue arguments naming a shipped catalogue (clusters counts lj12-6_jkr) become its file."""
    from landscape.storage.hdf5 import resolve_catalog
    from landscape.storage.updates import check_writable

    write = args.command in WRITERS or getattr(args, "add", False) is True
    for attr in ("catalog", "catalog_a", "catalog_b"):
        value = getattr(args, attr, None)
        if isinstance(value, str) and value and not os.path.isdir(value):    # a folder: a sweep's (plot)
            setattr(args, attr, resolve_catalog(value, write=write))
            if write:
                check_writable(value)   # before the work, not after it


def _caused_by(exc: BaseException, kind: type) -> bool:
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, kind):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def console_main() -> None:
    """The `clusters` executable: main(), then exit with its status.  Once main() has returned,
    SIGINT and SIGTERM are blocked, so that a signal arriving while the process leaves can neither
    kill it without a word nor change its status; after Ctrl-C or SIGTERM the process leaves at
    once (the workers are stopped and every write completed), as the interpreter's own shutdown
    could otherwise turn the handled interrupt into a death by SIGINT."""
    try:
        code = main(restore_signals=False)
    except (KeyboardInterrupt, Terminated) as exc:   # arrived between main's return and the block
        code = _answer_signal(signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if code in (130, 143):
        os._exit(code)
    # the interpreter's last garbage collections walk every object numba and the catalogue left
    # (about 0.3 s on a build); everything is written and closed by now, so exempt them
    gc.freeze()
    sys.exit(code)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()
