"""The one record format of every results store, and its read-only reader.

An entry of a store is its data files ``<stem>.<part>`` (``.npz``, ``.json``), then its
record ``<stem>.job.json``, written last, which makes the entry count as finished::

    {...the job's identity: what decides the result...,
     "sha256": {"npz": "<hex>", "json": "<hex>"}}    <- the content checksum of each data file

(an entry of one data file, a learning run, writes ``"sha256": "<hex>"``). A record without
``"sha256"`` (written before checksums existed) is trusted if its data decode. An entry is
damaged when its record is not JSON or names another job, a data file is missing or fails its
checksum, or it cannot be decoded: ``Reader.read`` raises ``files.DamagedFile`` naming the
file; the writer (``store.Store``) moves the entry into ``damaged/`` and computes it again.

This module only reads: no lock, no worker, no sweep, so a panel can read the committed
stores (figures/data/trials) without importing the machine that writes them. ``Kind`` says
how one kind of entry is named, decoded and encoded: ``TRIALS`` (a trial's TrialSummary,
keyed by ``Job.key``) and ``RUN_TRIALS`` (a full TrialResult of ``run --out``, named
``<name>_seed<k>``) live here; learning runs and comparisons define theirs in their study.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .analysis import TrialSummary
from .experiment import SAMPLE_EVERY, Config, TrialResult
from .files import DamagedFile, read_json, sha256_of

__all__ = ["Job", "Entry", "Kind", "Reader", "TRIALS", "RUN_TRIALS", "RECORD", "trial_stem",
           "check_checksums"]

RECORD = ".job.json"  # the record's suffix: ``<stem>.job.json``
_FORMAT = 1  # of a trial's identity; bump when the stored summary changes meaning


@dataclass(frozen=True)
class Job:
    """One trial to run: its config, seed and size (resets x steps_per_reset steps of 0.02 s)."""

    config: Config
    seed: int
    resets: int
    steps_per_reset: int
    sample_every: int = SAMPLE_EVERY

    def identity(self) -> dict:
        """Everything that decides the result (the name is a label, but kept: it names files)."""
        return {"format": _FORMAT, "config": self.config.to_dict(), "seed": self.seed,
                "resets": self.resets, "steps_per_reset": self.steps_per_reset,
                "sample_every": self.sample_every}

    @property
    def key(self) -> str:
        text = json.dumps(self.identity(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Entry:
    """An entry stored under a chosen name (``key``) with its identity (a cache's entries)."""

    key: str
    what: dict

    def identity(self) -> dict:
        return self.what


def trial_stem(name: str, seed: int) -> str:
    """``<name>_seed<k>``: the file name (without suffix) of a trial in ``run --out``."""
    safe = "".join(ch if ch.isalnum() or ch in "=._-" else "_" for ch in name)
    return f"{safe}_seed{seed}"


@dataclass(frozen=True)
class Kind:
    """How one kind of entry is stored.

    what: its name in messages ("stored trial"); parts: the suffixes of its data files;
    load: stem -> the stored object (ValueError, KeyError or TypeError if it cannot be
    decoded); save: (object, stem) -> writes the data files, or returns {part: bytes} for the
    store to write (then the checksum is of the very bytes written); stem: job -> file name
    without suffix (default ``job.key``); one_sum: the record holds one hex checksum (an entry
    of one data file); unrecorded: entries written before records existed (data files, no
    record) are read, trusted if they decode (the caller checks what they hold); replaced: a
    record of another job under the entry's name is an older result the next save replaces
    (a cache of named entries), not damage; describe:
    job -> words for a progress line; steps: job -> its share of the work (a trial's steps;
    None: progress counts entries).
    """

    what: str
    parts: tuple[str, ...]
    load: Callable[[Path], object]
    save: Callable[[object, Path], object]
    stem: Callable[[object], str] = lambda job: job.key
    one_sum: bool = False
    unrecorded: bool = False
    replaced: bool = False
    describe: Callable[[object], str] = lambda job: f"{job.config.name}, seed {job.seed}"
    steps: Callable[[object], int] | None = lambda job: job.resets * job.steps_per_reset


TRIALS = Kind("stored trial", ("npz", "json"), TrialSummary.load, lambda s, stem: s.save(stem))
RUN_TRIALS = Kind("stored trial", ("npz", "json"), TrialResult.load, lambda r, stem: r.save(stem),
                  stem=lambda job: trial_stem(job.config.name, job.seed))


def check_checksums(record: dict, files: dict[str, Path]) -> None:
    """DamagedFile naming the first of ``files`` ({part: path}) whose sha256 is not the one in
    ``record`` (a store's record); nothing to check in a record written before checksums."""
    sums = record.get("sha256") if isinstance(record, dict) else None
    if sums is None:
        return
    if isinstance(sums, str) and len(files) == 1:
        sums = {next(iter(files)): sums}
    for part, path in files.items():
        if not isinstance(sums, dict) or sha256_of(path) != sums.get(part):
            raise DamagedFile(path, "its sha256 differs from the one in the job record")


class Reader:
    """The entries of ``kind`` in ``folder``, read only: nothing is moved, locked or written."""

    def __init__(self, folder: "str | Path", kind: Kind = TRIALS):
        self.folder, self.kind = Path(folder), kind

    def files(self, job) -> tuple[Path, ...]:
        """The entry's record, then its data files (in ``kind.parts`` order)."""
        stem = self.kind.stem(job)
        return (self.folder / f"{stem}{RECORD}", *(self.folder / f"{stem}.{p}" for p in self.kind.parts))

    def read(self, job):
        """The stored object of ``job``, or None if it is not stored (no record; for an
        ``unrecorded`` kind, no data files either); DamagedFile naming the file if damaged
        (module docstring). OSError (permissions) passes."""
        record_path, *data = self.files(job)
        stem = self.folder / self.kind.stem(job)
        if not record_path.exists():
            if not (self.kind.unrecorded and all(p.exists() for p in data)):
                return None  # not stored, or interrupted before its record: it will be rewritten
            return self._decoded(stem, data[0])
        record = read_json(record_path)
        identity = {k: v for k, v in record.items() if k != "sha256"} if isinstance(record, dict) else record
        if identity != json.loads(json.dumps(job.identity())):
            if self.kind.replaced:
                return None  # an older result under this name: computed again, then replaced
            raise DamagedFile(record_path, "the record does not describe the job of its key")
        for path in data:
            if not path.is_file():
                raise DamagedFile(path, "missing" if not path.exists() else "a folder where a file belongs")
        check_checksums(record, dict(zip(self.kind.parts, data)))
        return self._decoded(stem, data[0])

    def _decoded(self, stem: Path, first: Path):
        try:
            return self.kind.load(stem)
        except DamagedFile:
            raise
        except (ValueError, KeyError, TypeError) as error:
            raise DamagedFile(first, f"{type(error).__name__}: {error}") from None

    def load(self, job):
        """The stored object of ``job``, or None if it is absent, damaged or unreadable."""
        try:
            return self.read(job)
        except (ValueError, OSError):
            return None

    def load_all(self, jobs: Iterable, hint: str = "") -> list:
        """The stored object of every job, in order; FileNotFoundError naming the first one
        missing (and ``hint``: the command that would run it)."""
        out = []
        for job in jobs:
            stored = self.load(job)
            if stored is None:
                config = getattr(job, "config", None)
                name = f"trial {config.name!r} seed {job.seed}" if config is not None else f"entry {job.key}"
                raise FileNotFoundError(f"{name} is not stored in {self.folder}{': ' + hint if hint else ''}")
            out.append(stored)
        return out

    def __contains__(self, job) -> bool:
        return self.load(job) is not None
