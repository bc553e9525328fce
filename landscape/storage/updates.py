"""Changing a catalogue file without losing anybody's work.

A command computes without holding the file.  To store its result it takes an
exclusive lock (`fcntl.flock` on the hidden lock file `.NAME.lock` beside the
catalogue), re-reads the catalogue as it is now (another command may have
changed it meanwhile), merges its result into that, writes it atomically
(temporary file, then rename, so a reader never sees a partial file) and
releases the lock.  The re-read is lazy and the write copies the file's bytes and stores again
only the compositions the merge touched (storage.hdf5.write_catalog), so a small result costs
a small write whatever the size of the catalogue.  flock works between processes of one machine and, on Linux,
on NFS (where the kernel maps it to a POSIX byte-range lock); on a file system
without working locks (some FUSE mounts) concurrent writers are not safe.

A merge that cannot be done (a sample name taken meanwhile, a catalogue of
other parameters at the path) raises Conflict, and the computed result is first
written to a side file next to the catalogue whose path the message names, so
nothing computed is ever dropped.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import os
import socket
import sys
import time

import numpy as np

from landscape.storage.hdf5 import read_catalog, write_catalog
from landscape.model.records import Catalog, CompositionEntry, Sample, add_minima
from landscape.model.composition import composition_name
from landscape.errors import InputError
from landscape.identity.minima_index import MinimaIndex


class Conflict(InputError):
    """The file changed meanwhile in a way this result cannot be merged into."""


def lock_path(path: str) -> str:
    """The lock file of the catalogue at `path`: beside the real file, so that a command given a
    symbolic link and one given its target take the same lock."""
    folder, name = os.path.split(os.path.realpath(path))
    return os.path.join(folder, f".{name}.lock")


def _holder(fd: int) -> str:
    """Who holds the lock, from what its holder wrote into the lock file ('pid 123 on host')."""
    try:
        text = os.pread(fd, 200, 0).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    return text or "another command"


@contextlib.contextmanager
def locked(path: str, notify=None):
    """Hold the exclusive lock of the catalogue at `path`, waiting for another holder; while it
    waits, notify(message) is called once (default: the message goes to stderr)."""
    real = os.path.realpath(path)
    os.makedirs(os.path.dirname(real), exist_ok=True)
    fd = os.open(lock_path(real), os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            message = f"waiting for {_holder(fd)}, which is writing {path}"
            (notify or (lambda m: print(m, file=sys.stderr, flush=True)))(message)
            fcntl.flock(fd, fcntl.LOCK_EX)
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}".encode(), 0)
        yield
    finally:
        os.close(fd)   # closing releases the lock


def check_writable(path: str) -> None:
    """Refuse, before any work is done, a catalogue that a rewrite would damage: one without
    write permission (even for root: its owner made it read-only), and one with other hard links
    (the rename would split it from them).  A symbolic link is fine: the real file is rewritten."""
    real = os.path.realpath(path)
    try:
        st = os.stat(real)
    except FileNotFoundError:
        return
    if not st.st_mode & 0o222 or not os.access(real, os.W_OK):
        raise InputError(f"{path} is read-only; make it writable (chmod u+w) or copy it first")
    if st.st_nlink > 1:
        raise InputError(f"{path} has {st.st_nlink} hard links; rewriting it would split it from the "
                         f"others; copy it first (cp {path} NEW.h5)")


def side_file(path: str) -> str:
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S")
    stem = path[:-3] if path.endswith(".h5") else path
    return f"{stem}.unmerged-{stamp}-{os.getpid()}.h5"


def update_catalog(path: str, merge, computed: Catalog, check_parameters: bool = True) -> Catalog | None:
    """Under the lock: current = the file now (None if absent); write merge(current) unless it
    returns None (nothing to change; the file is left untouched).  Returns what was written.
    check_parameters: the file must still hold a catalogue of the potential and growth settings
    `computed` has (another file may have been moved there meanwhile).  On Conflict, `computed`
    (the caller's catalogue holding its result) goes to a side file.  A symbolic link is followed:
    the real file is locked and rewritten, and its permissions are kept."""
    real = os.path.realpath(path)
    with locked(real):
        current = read_catalog(real, lazy=True) if os.path.exists(real) else None
        try:
            try:
                check_writable(real)
            except InputError as exc:
                raise Conflict(str(exc)) from None
            if check_parameters and current is not None and (current.potential != computed.potential
                                                             or current.settings != computed.settings):
                raise Conflict(f"{path} holds a catalogue of other parameters ({current.potential}) now; "
                               f"it was replaced while this command ran")
            new = merge(current)
        except Conflict as exc:
            side = side_file(path)
            write_catalog(computed, side)
            raise Conflict(f"{exc}; the computed result is kept in {side}") from None
        if new is not None:
            write_catalog(new, real)
        return new


# ------------------------------------------------------------------ the merges

def _entry(current: Catalog | None, path: str, key: tuple[int, int]) -> CompositionEntry:
    if current is None:
        raise Conflict(f"{path} was removed meanwhile")
    if key not in current.entries:
        raise Conflict(f"{path} no longer holds composition {composition_name(*key)}")
    return current.entries[key]


def _remap_counts(sample: Sample, certificates: list[str], entry: CompositionEntry, path: str) -> Sample:
    """Counts indexed by the clusters the sample was computed against -> indexed by the entry's
    clusters now (the completeness check may have added and renumbered clusters meanwhile)."""
    now = [c.certificate for c in entry.clusters]
    if now == certificates:
        return sample
    where = {cert: k for k, cert in enumerate(now)}
    lost = [c for c in certificates if c not in where]
    if lost:
        raise Conflict(f"{path}: {entry.name} no longer holds cluster {lost[0]} that sample "
                       f"{sample.name!r} counted (was the catalogue rebuilt?)")
    counts = np.zeros(len(now), dtype=np.int64)
    for k, cert in enumerate(certificates):
        counts[where[cert]] += sample.counts[k]
    sample.counts = counts
    sample.parameters = dict(sample.parameters, renumbered_while_sampling=True)
    return sample


def merge_samples(path: str, key: tuple[int, int], samples: dict[str, Sample], certificates: list[str]):
    """A merge adding new samples to one composition; certificates: its clusters' labels, in
    index order, when the samples were computed."""
    def merge(current):
        entry = _entry(current, path, key)
        for name in samples:
            if name in entry.samples:
                raise Conflict(f"{entry.name} of {path} got a sample named {name!r} meanwhile")
        for name, sample in samples.items():
            entry.samples[name] = _remap_counts(sample, certificates, entry, path)
        return current
    return merge


def merge_completeness(path: str, results: list):
    """A merge adding completeness results (enumerate.completeness.CompositionCheck).  Minima
    another writer added meanwhile are not added twice; each record joins its history unless it
    is there already (a build's checkpoint wrote the composition after its check).  None (file
    untouched) when there was nothing to add.  merge.added lists the (key, minimum) pairs the
    last call really added."""
    def merge(current):
        changed = False
        merge.added = []
        for key, record, minima in ((r.key, r.record, r.new_minima) for r in results):
            entry = _entry(current, path, key)
            index = MinimaIndex.of(entry.all_minima(), current.settings)
            fresh = [m for m in minima if index.add(m)[1]]
            if fresh:
                add_minima(current, key, fresh)
                merge.added += [(key, m) for m in fresh]
            if record not in entry.completeness_history:
                entry.record_completeness(record)
            elif not fresh:
                continue
            changed = True
        return current if changed else None
    merge.added = []
    return merge


def merge_certificate(path: str, results: list):
    """A merge adding graph-side certificates (enumerate.certify.CompositionCertificate): each
    result's new minima not in the file by then (the same-minimum rule) are added, and its
    record becomes the composition's graph_certificate.  merge.added lists the (key, minimum)
    pairs the last call really added."""
    def merge(current):
        merge.added = []
        for r in results:
            entry = _entry(current, path, r.key)
            index = MinimaIndex.of(entry.all_minima(), current.settings)
            fresh = [m for m in r.new_minima if index.add(m)[1]]
            if fresh:
                add_minima(current, r.key, fresh)
                merge.added += [(r.key, m) for m in fresh]
            entry.graph_certificate = dict(r.record, new_minima=len(fresh))
        return current
    merge.added = []
    return merge


def merge_minima(path: str, found: list):
    """A merge adding minima found outside any search (`clusters identify --add`): found is a
    list of (key, Cluster).  Those the file holds by then (the same-minimum rule) are skipped;
    None (file untouched) when nothing is new.  merge.added lists the (key, minimum) pairs the
    last call really added."""
    def merge(current):
        merge.added = []
        for key, minimum in found:
            entry = _entry(current, path, key)
            if MinimaIndex.of(entry.all_minima(), current.settings).add(minimum)[1]:
                add_minima(current, key, [minimum])
                merge.added.append((key, minimum))
        return current if merge.added else None
    merge.added = []
    return merge


def merge_transition_states(path: str, results: list):
    """A merge storing the transition states of landscape.transitions.search.connect (replacing
    those the file held for the composition), with the minima the search added.  The file's
    composition must still hold the minima the search started from."""
    def merge(current):
        for r in results:
            entry = _entry(current, path, r.key)
            if [c.certificate for c in entry.all_minima()] != r.searched:
                raise Conflict(f"{entry.name} of {path} changed while its transition states were searched")
            if r.new_minima:
                add_minima(current, r.key, r.new_minima)
            entry.transition_states = r.transition_states
            entry.connect = r.record
        return current
    return merge


def merge_build(path: str, grown: Catalog, fresh: bool = False):
    """A merge adding grown compositions: absent file -> grown; same parameters -> the file's
    compositions plus the new ones (None if there is none: the file stays untouched);
    other parameters -> Conflict.  fresh: grown replaces the file's catalogue."""
    def merge(current):
        if current is None or fresh:
            return grown
        if current.potential != grown.potential or current.settings != grown.settings:
            raise Conflict(f"{path} holds a catalogue with other parameters ({current.potential}) now")
        new_keys = [k for k in grown.entries if k not in current.entries]
        if not new_keys:
            return None
        for k in new_keys:
            current.entries[k] = grown.entries[k]
        return current
    return merge


def chain(*merges):
    """One merge doing each in turn; None (file untouched) only if every one changed nothing."""
    def merge(current):
        changed = False
        for step in merges:
            result = step(current)
            if result is not None:
                current, changed = result, True
        return current if changed else None
    return merge


class Checkpoints:
    """Write the catalogue so far at most every SECONDS of work, so that a killed build loses at
    most that much besides the composition in progress.  checks: the completeness checks done so
    far (their records and minima join the file too; merge_completeness never repeats one)."""

    SECONDS = 10.0

    def __init__(self, out: str, fresh: bool, checks: list | None = None):
        self.out, self.fresh, self.last, self.writes = out, fresh, time.perf_counter(), 0
        self.checks = checks if checks is not None else []

    def __call__(self, catalog):
        if time.perf_counter() - self.last < self.SECONDS:
            return
        merge = chain(merge_build(self.out, catalog, fresh=self.fresh), merge_completeness(self.out, self.checks))
        update_catalog(self.out, merge, computed=catalog, check_parameters=False)
        self.fresh = False           # the file now holds this build's compositions
        self.last = time.perf_counter()
        self.writes += 1
